#include "render/imgui_layer.h"

#include <imgui.h>

#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include "render/gl_context.h"

namespace bpm2d {

ImGuiLayer::ImGuiLayer(const std::filesystem::path& shader_dir, const std::string& font_path, float font_px)
    : font_px_(font_px) {
  program_ = gl::load_program(shader_dir, "imgui");
  u_viewport_ = glGetUniformLocation(program_, "u_viewport");
  u_texture_ = glGetUniformLocation(program_, "u_texture");

  ImGuiContext* previous = ImGui::GetCurrentContext();
  ctx_ = ImGui::CreateContext();
  ImGui::SetCurrentContext(ctx_);
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // no imgui.ini in the working directory; layout is code
  io.LogFilename = nullptr;
  io.BackendRendererName = "bpm2d_osmesa";
  io.BackendFlags |= ImGuiBackendFlags_RendererHasVtxOffset;  // big inset curves: > 64k verts
  io.Fonts->Flags |= ImFontAtlasFlags_NoMouseCursors;
  if (!font_path.empty()) {
    // Checked here because ImGui only asserts on a missing file.
    if (!std::filesystem::is_regular_file(font_path)) {
      ImGui::DestroyContext(ctx_);
      ImGui::SetCurrentContext(previous);
      glDeleteProgram(program_);
      throw std::runtime_error("font file not found: " + font_path);
    }
    font_ = io.Fonts->AddFontFromFileTTF(font_path.c_str(), font_px);
  } else {
    ImFontConfig cfg;
    cfg.SizePixels = font_px;
    font_ = io.Fonts->AddFontDefault(&cfg);
  }
  if (!font_) {
    ImGui::DestroyContext(ctx_);
    ImGui::SetCurrentContext(previous);
    glDeleteProgram(program_);
    throw std::runtime_error("cannot load font " + (font_path.empty() ? "(built-in)" : font_path));
  }
  unsigned char* pixels = nullptr;
  int tw = 0, th = 0;
  io.Fonts->GetTexDataAsAlpha8(&pixels, &tw, &th);
  glGenTextures(1, &font_tex_);
  glBindTexture(GL_TEXTURE_2D, font_tex_);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_R8, tw, th, 0, GL_RED, GL_UNSIGNED_BYTE, pixels);
  io.Fonts->SetTexID(reinterpret_cast<ImTextureID>(static_cast<std::uintptr_t>(font_tex_)));
  io.Fonts->ClearTexData();  // the GL texture has it now

  ImGui::StyleColorsLight();
  ImGuiStyle& style = ImGui::GetStyle();
  style.ScaleAllSizes(font_px / 13.0f);
  style.WindowRounding = 0;
  style.Colors[ImGuiCol_WindowBg].w = 0.88f;

  glGenVertexArrays(1, &vao_);
  glGenBuffers(1, &vbo_);
  glGenBuffers(1, &ebo_);
  glBindVertexArray(vao_);
  glBindBuffer(GL_ARRAY_BUFFER, vbo_);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo_);
  glEnableVertexAttribArray(0);
  glEnableVertexAttribArray(1);
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, sizeof(ImDrawVert),
                        reinterpret_cast<void*>(offsetof(ImDrawVert, pos)));
  glVertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, sizeof(ImDrawVert),
                        reinterpret_cast<void*>(offsetof(ImDrawVert, uv)));
  glVertexAttribPointer(2, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(ImDrawVert),
                        reinterpret_cast<void*>(offsetof(ImDrawVert, col)));
  glBindVertexArray(0);
  ImGui::SetCurrentContext(previous);
  gl::check("ImGui layer setup");
}

ImGuiLayer::~ImGuiLayer() {
  glDeleteBuffers(1, &vbo_);
  glDeleteBuffers(1, &ebo_);
  glDeleteVertexArrays(1, &vao_);
  glDeleteTextures(1, &font_tex_);
  glDeleteProgram(program_);
  if (ImGui::GetCurrentContext() == ctx_) ImGui::SetCurrentContext(nullptr);
  ImGui::DestroyContext(ctx_);
}

void ImGuiLayer::make_current() const { ImGui::SetCurrentContext(ctx_); }

void ImGuiLayer::new_frame(int w, int h, float mouse_x, float mouse_y, bool mouse_down) {
  make_current();
  ImGuiIO& io = ImGui::GetIO();
  io.DisplaySize = ImVec2(static_cast<float>(w), static_cast<float>(h));
  io.DisplayFramebufferScale = ImVec2(1, 1);
  io.DeltaTime = 1.0f / 30.0f;  // fixed, so animations (none used) cannot depend on wall time
  io.MousePos = ImVec2(mouse_x, mouse_y);
  io.MouseDown[0] = mouse_down;
  ImGui::NewFrame();
  current_.clear();
}

void ImGuiLayer::end_frame_without_drawing() {
  make_current();
  ImGui::EndFrame();
  current_.clear();
}

bool ImGuiLayer::button(const std::string& label, bool active) {
  if (active) {
    ImGui::PushStyleColor(ImGuiCol_Button, ImGui::GetStyle().Colors[ImGuiCol_ButtonActive]);
  }
  const bool pressed = ImGui::Button(label.c_str());
  if (active) ImGui::PopStyleColor();
  const ImVec2 a = ImGui::GetItemRectMin();
  const ImVec2 b = ImGui::GetItemRectMax();
  current_.push_back(Record{label, WidgetRect{a.x, a.y, b.x, b.y}, pressed});
  return pressed;
}

ImDrawList* ImGuiLayer::background() const {
  make_current();
  return ImGui::GetBackgroundDrawList();
}

void ImGuiLayer::render(int w, int h) {
  make_current();
  ImGui::Render();
  last_ = current_;
  current_.clear();
  const ImDrawData* dd = ImGui::GetDrawData();
  if (!dd || dd->CmdListsCount == 0) return;

  glEnable(GL_BLEND);
  glBlendEquation(GL_FUNC_ADD);
  glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  glEnable(GL_SCISSOR_TEST);
  glUseProgram(program_);
  glUniform2f(u_viewport_, static_cast<float>(w), static_cast<float>(h));
  glUniform1i(u_texture_, 0);
  glActiveTexture(GL_TEXTURE0);
  glBindVertexArray(vao_);
  glBindBuffer(GL_ARRAY_BUFFER, vbo_);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo_);
  const GLenum idx_type = sizeof(ImDrawIdx) == 2 ? GL_UNSIGNED_SHORT : GL_UNSIGNED_INT;
  for (int n = 0; n < dd->CmdListsCount; ++n) {
    const ImDrawList* list = dd->CmdLists[n];
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(list->VtxBuffer.Size) * sizeof(ImDrawVert),
                 list->VtxBuffer.Data, GL_STREAM_DRAW);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(list->IdxBuffer.Size) * sizeof(ImDrawIdx),
                 list->IdxBuffer.Data, GL_STREAM_DRAW);
    for (int c = 0; c < list->CmdBuffer.Size; ++c) {
      const ImDrawCmd& cmd = list->CmdBuffer[c];
      if (cmd.UserCallback) continue;  // none are registered by this library
      const float x0 = cmd.ClipRect.x - dd->DisplayPos.x, y0 = cmd.ClipRect.y - dd->DisplayPos.y;
      const float x1 = cmd.ClipRect.z - dd->DisplayPos.x, y1 = cmd.ClipRect.w - dd->DisplayPos.y;
      if (x1 <= x0 || y1 <= y0) continue;
      // Rows run top-down in our framebuffer (see gl::Context::read_rgb), so no y flip.
      glScissor(static_cast<GLint>(x0), static_cast<GLint>(y0), static_cast<GLsizei>(x1 - x0),
                static_cast<GLsizei>(y1 - y0));
      glBindTexture(GL_TEXTURE_2D, static_cast<GLuint>(reinterpret_cast<std::uintptr_t>(cmd.GetTexID())));
      glDrawElementsBaseVertex(
          GL_TRIANGLES, static_cast<GLsizei>(cmd.ElemCount), idx_type,
          reinterpret_cast<void*>(static_cast<std::uintptr_t>(cmd.IdxOffset) * sizeof(ImDrawIdx)),
          static_cast<GLint>(cmd.VtxOffset));
    }
  }
  glDisable(GL_SCISSOR_TEST);
  glBindVertexArray(0);
  gl::check("drawing ImGui");
}

const ImGuiLayer::Record* ImGuiLayer::find(std::string_view name) const {
  for (const Record& r : last_) {
    if (r.name == name) return &r;
  }
  return nullptr;
}

bool ImGuiLayer::clicked(std::string_view name) const {
  const Record* r = find(name);
  return r && r->clicked;
}

const WidgetRect* ImGuiLayer::rect(std::string_view name) const {
  const Record* r = find(name);
  return r ? &r->rect : nullptr;
}

std::vector<std::string> ImGuiLayer::names() const {
  std::vector<std::string> out;
  for (const Record& r : last_) out.push_back(r.name);
  return out;
}

}  // namespace bpm2d
