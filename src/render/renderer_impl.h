// Renderer::Impl, shared by renderer.cpp (the GL scene and the public calls) and
// renderer_overlay.cpp (the ImGui overlay: title, bars, legend, plots). Internal to src/render.
#pragma once

#include <imgui.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "render/colormap.h"
#include "render/gl_context.h"
#include "render/imgui_layer.h"
#include "render/renderer.h"

namespace bpm2d {
namespace render_detail {

// Instance records, laid out as the shaders' attributes (see shaders/disk.vert, segment.vert).
struct DiskInstance {
  float x, y, r;
  std::uint8_t rgba[4];
};
struct SegmentInstance {
  float x0, y0, x1, y1, width_px;
  std::uint8_t rgba[4];
};

struct Rect {
  float x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  float w() const { return x1 - x0; }
  float h() const { return y1 - y0; }
};

// World (m, y up) -> pixels (y down): px = x * s + ox, py = -y * s + oy.
struct View {
  float s = 1, ox = 0, oy = 0;
  ImVec2 px(float x, float y) const { return ImVec2(x * s + ox, -y * s + oy); }
};

struct Bounds {
  float xmin = 0, xmax = 1, ymin = 0, ymax = 1;
};

enum class ParticleMode { Plain, Stress, Displacement, Fragments, Clumps, JointLayers };

struct ColourBar {
  std::string name, unit;
  float lo = 0, hi = 1;  // in display units
  bool diverging = false;
};

struct LegendEntry {
  enum Kind { kLine, kDots } kind = kLine;
  std::vector<Rgb> colours;
  float width = 2;
  std::string text;
};

}  // namespace render_detail

struct Renderer::Impl {
  using DiskInstance = render_detail::DiskInstance;
  using SegmentInstance = render_detail::SegmentInstance;
  using Rect = render_detail::Rect;
  using View = render_detail::View;
  using Bounds = render_detail::Bounds;
  using ParticleMode = render_detail::ParticleMode;
  using ColourBar = render_detail::ColourBar;
  RenderSettings settings;
  std::unique_ptr<gl::Context> ctx;
  std::unique_ptr<ImGuiLayer> ui;
  GLuint disk_prog = 0, seg_prog = 0;
  GLint disk_world = -1, disk_viewport = -1, disk_outline = -1;
  GLint seg_world = -1, seg_viewport = -1;
  GLuint disk_vao = 0, disk_vbo = 0, seg_vao = 0, seg_vbo = 0;
  std::vector<DiskInstance> disks;
  std::vector<SegmentInstance> segments;
  std::vector<std::uint8_t> pixels;
  float mouse_x = -1e6f, mouse_y = -1e6f;
  bool mouse_down = false;
  bool first_frame = true;
  float f = 13;  // font size in pixels; the unit of every layout distance

  // Per-frame state.
  Rect title_band, view_rect, bars_rect, side_rect;
  View view;
  Bounds bounds;
  ParticleMode mode = ParticleMode::Plain;
  /// Categorical particle colours (clumps, fragments, joint layers) under the crack layer are
  /// muted, so that the cracks, in the same hues, are seen first (as the paper's Figs. 21, 23).
  bool muted = false;
  std::vector<ColourBar> bars;
  float force_scale = 0, stress_range = 0, disp_range = 0;

  void layout(const Snapshot& s);
  void build_scene(const Snapshot& s);
  void draw_scene();
  void build_ui(const Snapshot& s);
  void draw_title(const Snapshot& s, ImDrawList* dl);
  void draw_scale_bar(ImDrawList* dl);
  void draw_colour_bars(ImDrawList* dl);
  float draw_legend(const Snapshot& s, ImDrawList* dl);
  void draw_inset(const Snapshot& s, ImDrawList* dl, float top);
  void draw_plot(ImDrawList* dl, const Rect& r, const std::vector<float>& xs, const std::vector<float>& ys,
                 float xscale, float yscale, float cur_x, float cur_y, const char* title, bool x_label,
                 Rgb colour);
  void draw_panel(const Snapshot& s);

  Rgb particle_colour(const SnapshotParticle& p) const;
  float crack_width() const {
    return settings.crack_width_px > 0 ? settings.crack_width_px : std::max(2.5f, 0.2f * f);
  }
  float wall_width() const {
    return settings.wall_width_px > 0 ? settings.wall_width_px : std::max(3.0f, 0.3f * f);
  }
  float joint_width() const { return std::max(1.5f, 0.1f * f); }

  /// A categorical colour as drawn: muted under the crack layer, three quarters of the way to a
  /// light grey (the hue stays, its weight goes).
  Rgb categorical_shown(Rgb c) const {
    if (!muted) return c;
    const auto towards = [](std::uint8_t v) { return static_cast<std::uint8_t>((v + 3 * 232 + 2) / 4); };
    return Rgb{towards(c.r), towards(c.g), towards(c.b)};
  }

  void push_segment(float x0, float y0, float x1, float y1, float w, Rgb c, std::uint8_t a = 255) {
    segments.push_back(SegmentInstance{x0, y0, x1, y1, w, {c.r, c.g, c.b, a}});
  }
};

}  // namespace bpm2d
