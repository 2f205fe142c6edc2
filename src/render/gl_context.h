// OSMesa context, FBO render target and shader loading. Internal to bpm2d_render.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "render/gl.h"

namespace bpm2d::gl {

/// An OpenGL 3.3+ core context on OSMesa (llvmpipe), current on the creating thread, rendering
/// into a w x h RGBA8 FBO. The FBO is the only path used: OSMesa's default framebuffer rounds
/// differently (+/-2 in ~0.8% of pixels), so mixing paths would break byte-identical output.
class Context {
 public:
  Context(int w, int h);
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  /// Makes this context current if it is not (several Renderers may share one thread); throws
  /// std::logic_error when called from a thread other than the creating one.
  void make_current();
  /// Reads the FBO as RGB8. The scene is drawn with y pointing down in GL window coordinates,
  /// so GL's bottom-up rows come out top row first with no flip.
  void read_rgb(std::vector<std::uint8_t>* out);
  int width() const { return w_; }
  int height() const { return h_; }
  std::string version() const { return version_; }

 private:
  OSMesaContext ctx_ = nullptr;
  std::vector<std::uint8_t> dummy_;  // OSMesa needs a default-framebuffer buffer; unused.
  GLuint fbo_ = 0, color_ = 0;
  int w_ = 0, h_ = 0;
  std::thread::id owner_;
  std::string version_;
};

/// Compiles and links `<dir>/<name>.vert` + `<dir>/<name>.frag`. Throws std::runtime_error whose
/// message names the file and carries the GLSL info log.
GLuint load_program(const std::filesystem::path& dir, const std::string& name);

/// Throws std::runtime_error("<where>: GL error 0x...") if glGetError reports one.
void check(const char* where);

}  // namespace bpm2d::gl
