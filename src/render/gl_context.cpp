#include "render/gl_context.h"

#include <malloc.h>

#include <cstdio>
#include <fstream>
#include <mutex>
#include <sstream>
#include <stdexcept>

namespace bpm2d::gl {
namespace {

// llvmpipe allocates and frees large scene bins every frame; with glibc's default thresholds
// each one is an mmap/munmap pair plus page faults, which makes rendering several times slower.
void tune_malloc_once() {
  static std::once_flag once;
  std::call_once(once, [] {
    mallopt(M_MMAP_THRESHOLD, 64 << 20);
    mallopt(M_TRIM_THRESHOLD, 256 << 20);
  });
}

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read shader " + path.string());
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string trim_log(std::string log) {
  while (!log.empty() && (log.back() == '\n' || log.back() == '\0' || log.back() == ' ')) {
    log.pop_back();
  }
  return log;
}

GLuint compile(GLenum type, const std::filesystem::path& path) {
  const std::string src = read_text(path);
  GLuint shader = glCreateShader(type);
  const char* text = src.c_str();
  glShaderSource(shader, 1, &text, nullptr);
  glCompileShader(shader);
  GLint ok = GL_FALSE;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE) {
    GLint len = 0;
    glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &len);
    std::string log(static_cast<std::size_t>(len > 0 ? len : 1), '\0');
    glGetShaderInfoLog(shader, len, nullptr, log.data());
    glDeleteShader(shader);
    // Mesa's log lines read "0:LINE(COL): error: ..."; prefixing the path makes them clickable.
    throw std::runtime_error("shader compile failed: " + path.string() + ": " + trim_log(log));
  }
  return shader;
}

}  // namespace

void check(const char* where) {
  GLenum err = glGetError();
  if (err != GL_NO_ERROR) {
    char buf[16];
    std::snprintf(buf, sizeof(buf), "0x%04x", err);
    throw std::runtime_error(std::string(where) + ": GL error " + buf);
  }
}

Context::Context(int w, int h) : w_(w), h_(h), owner_(std::this_thread::get_id()) {
  tune_malloc_once();
  const int attribs[] = {OSMESA_FORMAT,
                         OSMESA_RGBA,
                         OSMESA_DEPTH_BITS,
                         0,
                         OSMESA_STENCIL_BITS,
                         0,
                         OSMESA_ACCUM_BITS,
                         0,
                         OSMESA_PROFILE,
                         OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION,
                         3,
                         OSMESA_CONTEXT_MINOR_VERSION,
                         3,
                         0};
  ctx_ = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!ctx_) {
    throw std::runtime_error(
        "OSMesaCreateContextAttribs failed: no OpenGL 3.3 core context (is libOSMesa "
        "llvmpipe-based?)");
  }
  dummy_.assign(4, 0);
  if (!OSMesaMakeCurrent(ctx_, dummy_.data(), GL_UNSIGNED_BYTE, 1, 1)) {
    OSMesaDestroyContext(ctx_);
    throw std::runtime_error("OSMesaMakeCurrent failed");
  }
  const char* v = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  const char* r = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  version_ = std::string(v ? v : "?") + " / " + (r ? r : "?");
  GLint max_rb = 0;
  glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_rb);
  if (w > max_rb || h > max_rb) {
    OSMesaDestroyContext(ctx_);
    throw std::invalid_argument("render size " + std::to_string(w) + "x" + std::to_string(h) +
                                " exceeds GL_MAX_RENDERBUFFER_SIZE " + std::to_string(max_rb));
  }
  glGenFramebuffers(1, &fbo_);
  glGenRenderbuffers(1, &color_);
  glBindRenderbuffer(GL_RENDERBUFFER, color_);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_);
  GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    OSMesaDestroyContext(ctx_);
    throw std::runtime_error("FBO incomplete, status " + std::to_string(status));
  }
  glViewport(0, 0, w, h);
  check("creating the FBO");
}

Context::~Context() {
  if (!ctx_) return;
  if (std::this_thread::get_id() == owner_) {
    make_current();
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glDeleteRenderbuffers(1, &color_);
    glDeleteFramebuffers(1, &fbo_);
    OSMesaMakeCurrent(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0);
  }
  OSMesaDestroyContext(ctx_);
}

void Context::make_current() {
  if (std::this_thread::get_id() != owner_) {
    throw std::logic_error(
        "bpm2d::Renderer used from a thread other than the one that created it (its OSMesa "
        "context is current only there)");
  }
  if (OSMesaGetCurrentContext() != ctx_) {
    if (!OSMesaMakeCurrent(ctx_, dummy_.data(), GL_UNSIGNED_BYTE, 1, 1)) {
      throw std::runtime_error("OSMesaMakeCurrent failed");
    }
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    glViewport(0, 0, w_, h_);
  }
}

void Context::read_rgb(std::vector<std::uint8_t>* out) {
  out->resize(static_cast<std::size_t>(w_) * h_ * 3);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  // Measured: reading GL_RGBA and dropping alpha on the CPU is no faster on llvmpipe.
  glReadPixels(0, 0, w_, h_, GL_RGB, GL_UNSIGNED_BYTE, out->data());
  check("glReadPixels");
}

GLuint load_program(const std::filesystem::path& dir, const std::string& name) {
  const std::filesystem::path vert = dir / (name + ".vert");
  const std::filesystem::path frag = dir / (name + ".frag");
  GLuint vs = compile(GL_VERTEX_SHADER, vert);
  GLuint fs = 0;
  try {
    fs = compile(GL_FRAGMENT_SHADER, frag);
  } catch (...) {
    glDeleteShader(vs);
    throw;
  }
  GLuint prog = glCreateProgram();
  glAttachShader(prog, vs);
  glAttachShader(prog, fs);
  glLinkProgram(prog);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = GL_FALSE;
  glGetProgramiv(prog, GL_LINK_STATUS, &ok);
  if (ok != GL_TRUE) {
    GLint len = 0;
    glGetProgramiv(prog, GL_INFO_LOG_LENGTH, &len);
    std::string log(static_cast<std::size_t>(len > 0 ? len : 1), '\0');
    glGetProgramInfoLog(prog, len, nullptr, log.data());
    glDeleteProgram(prog);
    throw std::runtime_error("shader link failed: " + vert.string() + " + " + frag.string() + ": " +
                             trim_log(log));
  }
  return prog;
}

}  // namespace bpm2d::gl
