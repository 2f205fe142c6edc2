// Dear ImGui 1.86 on our own GL layer (Debian's libimgui.a OpenGL3 backend looks for a GLX
// loader and fails on OSMesa, so this small renderer draws ImDrawData with shaders/imgui.*).
// Also records every named button, for scripted clicks in headless interface tests.
// Internal to bpm2d_render.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "render/gl.h"
#include "render/renderer.h"

struct ImGuiContext;
struct ImDrawList;
struct ImFont;

namespace bpm2d {

class ImGuiLayer {
 public:
  /// Needs a current GL context. font_path empty: ImGui's built-in font.
  ImGuiLayer(const std::filesystem::path& shader_dir, const std::string& font_path, float font_px);
  ~ImGuiLayer();
  ImGuiLayer(const ImGuiLayer&) = delete;
  ImGuiLayer& operator=(const ImGuiLayer&) = delete;

  /// Starts a frame of w x h pixels with the given mouse state.
  void new_frame(int w, int h, float mouse_x, float mouse_y, bool mouse_down);
  /// Ends the frame and draws it into the bound framebuffer.
  void render(int w, int h);
  /// Ends the frame without drawing (ImGui needs one frame to size new windows).
  void end_frame_without_drawing();

  /// ImGui::Button that remembers its rectangle and whether it was clicked. `active` draws it
  /// highlighted (a layer that is on).
  bool button(const std::string& label, bool active);

  ImDrawList* background() const;
  ImFont* font() const { return font_; }
  float font_px() const { return font_px_; }

  bool clicked(std::string_view name) const;
  const WidgetRect* rect(std::string_view name) const;
  std::vector<std::string> names() const;

 private:
  struct Record {
    std::string name;
    WidgetRect rect;
    bool clicked = false;
  };
  const Record* find(std::string_view name) const;
  void make_current() const;

  ImGuiContext* ctx_ = nullptr;
  ImFont* font_ = nullptr;
  float font_px_ = 13;
  GLuint program_ = 0, vao_ = 0, vbo_ = 0, ebo_ = 0, font_tex_ = 0;
  GLint u_viewport_ = -1, u_texture_ = -1;
  std::vector<Record> current_, last_;
};

}  // namespace bpm2d
