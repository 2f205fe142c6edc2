#include "render/renderer.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <stdexcept>

#include "render/colormap.h"
#include "render/gl_context.h"
#include "render/imgui_layer.h"

namespace bpm2d {
namespace {

constexpr int kMinSize = 16;
constexpr int kMaxSide = 3840;
constexpr long kMaxPixels = 3840L * 2160L;

// Instance records, laid out as the shaders' attributes (see shaders/disk.vert, segment.vert).
struct DiskInstance {
  float x, y, r;
  std::uint8_t rgba[4];
};
struct SegmentInstance {
  float x0, y0, x1, y1, width_px;
  std::uint8_t rgba[4];
};

std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
std::string format(const char* fmt, ...) {
  char buf[512];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buf, sizeof(buf), fmt, args);
  va_end(args);
  return buf;
}

ImU32 im(const Rgb& c, int alpha = 255) { return IM_COL32(c.r, c.g, c.b, alpha); }

// A force per metre of thickness with a readable unit: "850 N/m", "20 kN/m", "3.2 MN/m".
std::string format_force(double f) {
  const double a = std::abs(f);
  if (a >= 1e6) return format("%.3g MN/m", f / 1e6);
  if (a >= 1e3) return format("%.3g kN/m", f / 1e3);
  return format("%.3g N/m", f);
}

// 1, 2 or 5 times a power of ten, the largest not above x (x > 0).
double nice_floor(double x) {
  const double p = std::pow(10.0, std::floor(std::log10(x)));
  const double m = x / p;
  return (m >= 5 ? 5 : m >= 2 ? 2 : 1) * p;
}

// Tick step of about range/target, rounded to 1, 2 or 5 times a power of ten.
double nice_step(double range, int target) {
  if (!(range > 0) || !std::isfinite(range)) return 1;
  const double raw = range / target;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  const double m = raw / p;
  return (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * p;
}

// Decimals needed to print multiples of `step` exactly.
int decimals_for(double step) {
  return std::clamp(static_cast<int>(-std::floor(std::log10(step) + 1e-9)), 0, 6);
}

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

Bounds snapshot_bounds(const Snapshot& s) {
  if (std::isfinite(s.xmin) && std::isfinite(s.xmax) && std::isfinite(s.ymin) && std::isfinite(s.ymax) &&
      s.xmax > s.xmin && s.ymax > s.ymin) {
    return Bounds{s.xmin, s.xmax, s.ymin, s.ymax};
  }
  // No usable bounds: fit the particles instead.
  Bounds b{INFINITY, -INFINITY, INFINITY, -INFINITY};
  for (const SnapshotParticle& p : s.particles) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
    b.xmin = std::min(b.xmin, p.x - p.r);
    b.xmax = std::max(b.xmax, p.x + p.r);
    b.ymin = std::min(b.ymin, p.y - p.r);
    b.ymax = std::max(b.ymax, p.y + p.r);
  }
  if (!(b.xmax > b.xmin)) b.xmin -= 0.5f, b.xmax = b.xmin + 1;
  if (!(b.ymax > b.ymin)) b.ymin -= 0.5f, b.ymax = b.ymin + 1;
  if (!std::isfinite(b.xmin) || !std::isfinite(b.ymin)) return Bounds{};
  return b;
}

// Clips the line n.p = offset to the box; false if it misses.
bool clip_plane(const SnapshotPlane& plane, const Bounds& b, float out[4]) {
  const double len = std::hypot(plane.nx, plane.ny);
  if (!(len > 0)) return false;
  const double nx = plane.nx / len, ny = plane.ny / len, off = plane.offset / len;
  const double px = nx * off, py = ny * off;  // closest point to the origin
  const double dx = -ny, dy = nx;             // direction along the plane
  double t0 = -INFINITY, t1 = INFINITY;
  auto slab = [&](double p, double d, double lo, double hi) {
    if (std::abs(d) < 1e-12) return p >= lo && p <= hi;
    double a = (lo - p) / d, c = (hi - p) / d;
    if (a > c) std::swap(a, c);
    t0 = std::max(t0, a);
    t1 = std::min(t1, c);
    return t0 <= t1;
  };
  if (!slab(px, dx, b.xmin, b.xmax) || !slab(py, dy, b.ymin, b.ymax)) return false;
  out[0] = static_cast<float>(px + dx * t0);
  out[1] = static_cast<float>(py + dy * t0);
  out[2] = static_cast<float>(px + dx * t1);
  out[3] = static_cast<float>(py + dy * t1);
  return true;
}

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

}  // namespace

struct Renderer::Impl {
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

Rgb Renderer::Impl::particle_colour(const SnapshotParticle& p) const {
  const Palette& pal = settings.palette;
  auto categorical = [&](std::int32_t id, Rgb none) {
    if (id < 0 || pal.clumps.empty()) return none;
    return pal.clumps[static_cast<std::size_t>(id) % pal.clumps.size()];
  };
  const auto mute = [this](Rgb c) { return categorical_shown(c); };
  switch (mode) {
    case ParticleMode::Stress: return colormap::diverging(stress_range > 0 ? p.stress / stress_range : 0);
    case ParticleMode::Displacement: return colormap::sequential(disp_range > 0 ? p.disp / disp_range : 0);
    case ParticleMode::Fragments: return mute(categorical(p.fragment, pal.no_fragment));
    case ParticleMode::Clumps: return mute(categorical(p.clump, pal.unclumped));
    case ParticleMode::JointLayers: return mute(categorical(p.layer, pal.particle_plain));
    case ParticleMode::Plain: break;
  }
  return pal.particle_plain;
}

void Renderer::Impl::layout(const Snapshot& s) {
  const RenderSettings& st = settings;
  const float W = static_cast<float>(st.width), H = static_cast<float>(st.height);
  const unsigned L = st.layers;

  // Which layer colours the particles: the most specific one wins.
  if (L & kLayerStress) {
    mode = ParticleMode::Stress;
  } else if ((L & kLayerDisplacement) && !st.displacement_arrows) {
    mode = ParticleMode::Displacement;
  } else if (L & kLayerFragments) {
    mode = ParticleMode::Fragments;
  } else if (L & kLayerClumps) {
    mode = ParticleMode::Clumps;
  } else if ((L & kLayerJoints) && st.joints_colour_layers) {
    mode = ParticleMode::JointLayers;
  } else {
    mode = ParticleMode::Plain;
  }
  muted = (L & kLayerCracks) && (mode == ParticleMode::Clumps || mode == ParticleMode::Fragments ||
                                 mode == ParticleMode::JointLayers);

  force_scale = st.force_scale;
  if (!(force_scale > 0)) {
    force_scale = 0;
    for (const SnapshotLink& l : s.links) force_scale = std::max(force_scale, std::abs(l.force));
  }
  stress_range = st.stress_range;
  disp_range = st.displacement_range;
  if (!(stress_range > 0) || !(disp_range > 0)) {
    float smax = 0, dmax = 0;
    for (const SnapshotParticle& p : s.particles) {
      if (std::isfinite(p.stress)) smax = std::max(smax, std::abs(p.stress));
      if (std::isfinite(p.disp)) dmax = std::max(dmax, p.disp);
    }
    if (!(stress_range > 0)) stress_range = smax;
    if (!(disp_range > 0)) disp_range = dmax;
  }

  bars.clear();
  if (st.legend && mode == ParticleMode::Stress) {
    const float r = stress_range > 0 ? stress_range / 1e6f : 1;
    bars.push_back(ColourBar{"stress", "MPa", -r, r, true});
  }
  if (st.legend && (L & kLayerDisplacement) &&
      (mode == ParticleMode::Displacement || st.displacement_arrows)) {
    // Micrometres below 0.1 mm, so the labels stay short.
    const bool um = disp_range < 1e-4f;
    const float r = disp_range > 0 ? disp_range * (um ? 1e6f : 1e3f) : 1;
    bars.push_back(ColourBar{"displ.", um ? "\xC2\xB5m" : "mm", 0, r, false});
  }

  const float title_h = st.title ? 1.9f * f : 0.4f * f;
  const float bottom_h = st.legend ? 2.3f * f : 0.4f * f;
  const float side_w = (st.overlay_inset || st.legend) ? std::max(0.34f * W, 11.0f * f) : 0;
  const float bars_w = bars.empty() ? 0 : 4.6f * f;
  title_band = Rect{0, 0, W, title_h};
  side_rect = Rect{std::max(W - side_w, 0.0f), title_h, W, H - 0.3f * f};
  const float vx1 = std::max(side_rect.x0 - bars_w, 0.5f * W);
  bars_rect = Rect{vx1, title_h, side_rect.x0, H - bottom_h};
  view_rect = Rect{0.4f * f, title_h, vx1, std::max(H - bottom_h, title_h + 1)};

  bounds = snapshot_bounds(s);
  const float bw = bounds.xmax - bounds.xmin, bh = bounds.ymax - bounds.ymin;
  const float pad = std::max(0.0f, st.margin) * std::max(bw, bh);
  const float sx = view_rect.w() / (bw + 2 * pad), sy = view_rect.h() / (bh + 2 * pad);
  view.s = std::max(std::min(sx, sy), 1e-9f);
  const float cx = 0.5f * (bounds.xmin + bounds.xmax), cy = 0.5f * (bounds.ymin + bounds.ymax);
  view.ox = 0.5f * (view_rect.x0 + view_rect.x1) - cx * view.s;
  view.oy = 0.5f * (view_rect.y0 + view_rect.y1) + cy * view.s;
}

void Renderer::Impl::build_scene(const Snapshot& s) {
  const RenderSettings& st = settings;
  const Palette& pal = st.palette;
  const unsigned L = st.layers;
  const auto n = static_cast<std::int64_t>(s.particles.size());

  disks.clear();
  disks.reserve(s.particles.size());
  for (const SnapshotParticle& p : s.particles) {
    const Rgb c = particle_colour(p);
    disks.push_back(DiskInstance{p.x, p.y, p.r, {c.r, c.g, c.b, 255}});
  }

  segments.clear();
  if (L & kLayerJoints) {
    for (const SnapshotPlane& plane : s.planes) {
      float e[4];
      if (clip_plane(plane, bounds, e)) push_segment(e[0], e[1], e[2], e[3], joint_width(), pal.joint);
    }
  }
  if ((L & kLayerForces) && force_scale > 0) {
    segments.reserve(segments.size() + s.links.size());
    for (const SnapshotLink& l : s.links) {
      if (l.a < 0 || l.b < 0 || l.a >= n || l.b >= n || !(l.force != 0)) continue;
      const SnapshotParticle& a = s.particles[static_cast<std::size_t>(l.a)];
      const SnapshotParticle& b = s.particles[static_cast<std::size_t>(l.b)];
      const float w = st.force_width_max_px * std::min(std::abs(l.force) / force_scale, 4.0f);
      push_segment(a.x, a.y, b.x, b.y, w, l.force < 0 ? pal.compression : pal.tension);
    }
  }
  if (L & kLayerCracks) {
    for (const SnapshotCrack& c : s.cracks) {
      const float len = std::hypot(c.nx, c.ny);
      const float tx = len > 0 ? -c.ny / len : 0, ty = len > 0 ? c.nx / len : 1;
      const float h = 0.5f * c.length;
      Rgb col = c.mode == CrackMode::Shear ? pal.crack_shear : pal.crack_tension;
      if (st.crack_by_kind) col = pal.crack_kind[static_cast<std::size_t>(c.kind) & 3u];
      // A background-coloured halo keeps a crack visible on particles of a similar colour.
      push_segment(c.x - tx * h, c.y - ty * h, c.x + tx * h, c.y + ty * h, crack_width() + 2, pal.background,
                   200);
      push_segment(c.x - tx * h, c.y - ty * h, c.x + tx * h, c.y + ty * h, crack_width(), col);
    }
  }
  if ((L & kLayerDisplacement) && st.displacement_arrows && disp_range > 0) {
    float mean_r = 0;
    for (const SnapshotParticle& p : s.particles) mean_r += p.r;
    mean_r = s.particles.empty() ? 0 : mean_r / static_cast<float>(s.particles.size());
    // The largest displacement is drawn ~2.5 particle diameters long.
    const float max_px = std::max(8.0f, 5.0f * mean_r * view.s);
    const float k = max_px / (view.s * disp_range);  // world metres per metre of displacement
    const float w = std::max(1.0f, 0.08f * f);
    for (const SnapshotParticle& p : s.particles) {
      const float lx = p.dx * k, ly = p.dy * k;
      const float len_px = std::hypot(lx, ly) * view.s;
      if (!(len_px >= 1.5f)) continue;
      const Rgb c = colormap::sequential(p.disp / disp_range);
      const float x1 = p.x + lx, y1 = p.y + ly;
      push_segment(p.x, p.y, x1, y1, w, c);
      // Head: two strokes at +/-28 degrees back from the tip.
      const float head = std::min(0.35f * len_px, 3 * w + 4) / view.s;
      const float ux = -lx / (len_px / view.s), uy = -ly / (len_px / view.s);
      const float ca = 0.8829f, sa = 0.4695f;
      push_segment(x1, y1, x1 + head * (ux * ca - uy * sa), y1 + head * (ux * sa + uy * ca), w, c);
      push_segment(x1, y1, x1 + head * (ux * ca + uy * sa), y1 + head * (-ux * sa + uy * ca), w, c);
    }
  }
  if (L & kLayerWalls) {
    for (const SnapshotWall& wl : s.walls) {
      push_segment(wl.x0, wl.y0, wl.x1, wl.y1, wall_width(), pal.wall);
    }
  }
}

void Renderer::Impl::draw_scene() {
  const float W = static_cast<float>(settings.width), H = static_cast<float>(settings.height);
  // Scene layers stay inside the view; walls and arrows may reach beyond the bounds.
  glEnable(GL_SCISSOR_TEST);
  glScissor(static_cast<GLint>(view_rect.x0), static_cast<GLint>(view_rect.y0),
            static_cast<GLsizei>(view_rect.w()), static_cast<GLsizei>(view_rect.h()));
  glEnable(GL_BLEND);
  glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  const float world[4] = {view.s, -view.s, view.ox, view.oy};
  if (!disks.empty()) {
    glUseProgram(disk_prog);
    glUniform4fv(disk_world, 1, world);
    glUniform2f(disk_viewport, W, H);
    glUniform1f(disk_outline, settings.particle_outline ? std::max(0.6f, f / 20) : 0.0f);
    glBindVertexArray(disk_vao);
    glBindBuffer(GL_ARRAY_BUFFER, disk_vbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(disks.size() * sizeof(DiskInstance)), disks.data(),
                 GL_STREAM_DRAW);
    glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, static_cast<GLsizei>(disks.size()));
  }
  if (!segments.empty()) {
    glUseProgram(seg_prog);
    glUniform4fv(seg_world, 1, world);
    glUniform2f(seg_viewport, W, H);
    glBindVertexArray(seg_vao);
    glBindBuffer(GL_ARRAY_BUFFER, seg_vbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(segments.size() * sizeof(SegmentInstance)),
                 segments.data(), GL_STREAM_DRAW);
    glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, static_cast<GLsizei>(segments.size()));
  }
  glBindVertexArray(0);
  glDisable(GL_SCISSOR_TEST);
  gl::check("drawing the scene");
}

void Renderer::Impl::draw_title(const Snapshot& s, ImDrawList* dl) {
  std::string text = settings.title_prefix;
  if (!s.title.empty()) text += s.title + "   ";
  if (!s.test.empty()) text += s.test + "   ";
  text += format("step %lld   axial strain %.3f %%   %s %.2f MPa", static_cast<long long>(s.step),
                 s.axial_strain * 100.0, s.test == "biaxial" ? "deviatoric stress" : "axial stress",
                 s.axial_stress / 1e6);
  dl->AddText(ImVec2(0.6f * f, 0.45f * f), im(settings.palette.text), text.c_str());
}

void Renderer::Impl::draw_scale_bar(ImDrawList* dl) {
  const float bw_m = bounds.xmax - bounds.xmin;
  const double len_mm = nice_floor(std::max(1e-9, 0.3 * bw_m * 1e3));
  const float len_px = static_cast<float>(len_mm * 1e-3) * view.s;
  const ImVec2 left = view.px(bounds.xmin, bounds.ymin);
  const float x0 = std::max(left.x, view_rect.x0);
  const float y = view_rect.y1 + 0.9f * f;
  const ImU32 c = im(settings.palette.text);
  const float t = std::max(1.0f, 0.12f * f);
  dl->AddLine(ImVec2(x0, y), ImVec2(x0 + len_px, y), c, t * 1.5f);
  dl->AddLine(ImVec2(x0, y - 0.35f * f), ImVec2(x0, y + 0.35f * f), c, t);
  dl->AddLine(ImVec2(x0 + len_px, y - 0.35f * f), ImVec2(x0 + len_px, y + 0.35f * f), c, t);
  const std::string label = format("%.*f mm", decimals_for(len_mm), len_mm);
  dl->AddText(ImVec2(x0 + len_px + 0.5f * f, y - 0.55f * f), c, label.c_str());
}

void Renderer::Impl::draw_colour_bars(ImDrawList* dl) {
  if (bars.empty()) return;
  const ImU32 text = im(settings.palette.text);
  const float gap = 0.8f * f;
  const float slot =
      (bars_rect.h() - gap * static_cast<float>(bars.size() - 1)) / static_cast<float>(bars.size());
  for (std::size_t i = 0; i < bars.size(); ++i) {
    const ColourBar& b = bars[i];
    const float top = bars_rect.y0 + static_cast<float>(i) * (slot + gap);
    const float x0 = bars_rect.x0 + 0.5f * f, x1 = x0 + 1.0f * f;
    dl->AddText(ImVec2(x0 - 0.2f * f, top), text, b.name.c_str());
    dl->AddText(ImVec2(x0 - 0.2f * f, top + 1.05f * f), text, b.unit.c_str());
    const float y0 = top + 2.4f * f, y1 = top + slot - 0.6f * f;
    if (y1 - y0 < 2 * f) continue;
    constexpr int kSteps = 32;  // piecewise-linear gradient, close enough to the shader's map
    for (int k = 0; k < kSteps; ++k) {
      const float ta = 1 - static_cast<float>(k) / kSteps, tb = 1 - static_cast<float>(k + 1) / kSteps;
      const Rgb ca = b.diverging ? colormap::diverging(2 * ta - 1) : colormap::sequential(ta);
      const Rgb cb = b.diverging ? colormap::diverging(2 * tb - 1) : colormap::sequential(tb);
      const float ya = y0 + (y1 - y0) * static_cast<float>(k) / kSteps;
      const float yb = y0 + (y1 - y0) * static_cast<float>(k + 1) / kSteps;
      dl->AddRectFilledMultiColor(ImVec2(x0, ya), ImVec2(x1, yb), im(ca), im(ca), im(cb), im(cb));
    }
    dl->AddRect(ImVec2(x0, y0), ImVec2(x1, y1), text, 0, 0, 1);
    const double step = nice_step(b.hi - b.lo, 4);
    const int dec = decimals_for(step);
    for (double v = std::ceil(b.lo / step - 1e-6) * step; v <= b.hi + step * 1e-6; v += step) {
      const float y = y1 - static_cast<float>((v - b.lo) / (b.hi - b.lo)) * (y1 - y0);
      dl->AddLine(ImVec2(x1, y), ImVec2(x1 + 0.3f * f, y), text, 1);
      const std::string label = format("%.*f", dec, std::abs(v) < step * 1e-6 ? 0.0 : v);
      dl->AddText(ImVec2(x1 + 0.4f * f, y - 0.5f * f), text, label.c_str());
    }
  }
}

float Renderer::Impl::draw_legend(const Snapshot& s, ImDrawList* dl) {
  const RenderSettings& st = settings;
  const Palette& pal = st.palette;
  const unsigned L = st.layers;
  std::vector<LegendEntry> entries;
  auto distinct = [&](auto field) {
    std::set<std::int32_t> ids;
    for (const SnapshotParticle& p : s.particles) {
      if (field(p) >= 0) ids.insert(field(p));
    }
    return ids.size();
  };
  auto first_colours = [&](std::size_t k) {
    std::vector<Rgb> c;
    for (std::size_t i = 0; i < std::min(k, pal.clumps.size()); ++i)
      c.push_back(categorical_shown(pal.clumps[i]));
    return c;
  };
  if (mode == ParticleMode::Clumps) {
    entries.push_back({LegendEntry::kDots, {categorical_shown(pal.unclumped)}, 0, "unclumped"});
    const std::size_t n = distinct([](const SnapshotParticle& p) { return p.clump; });
    entries.push_back({LegendEntry::kDots, first_colours(3), 0, format("clumps (%zu)", n)});
  }
  if (mode == ParticleMode::Fragments) {
    const std::size_t n = distinct([](const SnapshotParticle& p) { return p.fragment; });
    entries.push_back({LegendEntry::kDots, first_colours(3), 0, format("fragments (%zu)", n)});
  }
  if (L & kLayerJoints) {
    entries.push_back(
        {LegendEntry::kLine, {pal.joint}, joint_width(), format("joint planes (%zu)", s.planes.size())});
    if (mode == ParticleMode::JointLayers) {
      entries.push_back({LegendEntry::kDots, first_colours(3), 0, "joint layers"});
    }
  }
  if (L & kLayerForces) {
    const float w = std::min(3.0f, st.force_width_max_px);
    entries.push_back({LegendEntry::kLine, {pal.compression}, w, "compression"});
    entries.push_back({LegendEntry::kLine, {pal.tension}, w, "tension"});
    // Scale entry: the line width that force_scale gets.
    entries.push_back(
        {LegendEntry::kLine, {pal.compression}, st.force_width_max_px, "|F| = " + format_force(force_scale)});
  }
  if (L & kLayerCracks) {
    std::size_t by_mode[2] = {0, 0}, by_kind[4] = {0, 0, 0, 0};
    for (const SnapshotCrack& c : s.cracks) {
      ++by_mode[c.mode == CrackMode::Shear ? 1 : 0];
      ++by_kind[static_cast<std::size_t>(c.kind) & 3u];
    }
    if (st.crack_by_kind) {
      static const char* kKind[4] = {"matrix", "interface", "joint", "wall"};
      for (std::size_t k = 0; k < 4; ++k) {
        if (by_kind[k] == 0 && k != 0) continue;
        entries.push_back({LegendEntry::kLine,
                           {pal.crack_kind[k]},
                           crack_width(),
                           format("%s cracks (%zu)", kKind[k], by_kind[k])});
      }
    } else {
      entries.push_back({LegendEntry::kLine,
                         {pal.crack_tension},
                         crack_width(),
                         format("tension cracks (%zu)", by_mode[0])});
      entries.push_back(
          {LegendEntry::kLine, {pal.crack_shear}, crack_width(), format("shear cracks (%zu)", by_mode[1])});
    }
  }
  if (L & kLayerWalls) {
    entries.push_back({LegendEntry::kLine, {pal.wall}, wall_width(), "walls"});
  }

  const float row = 1.35f * f;
  const float x0 = side_rect.x0 + 0.6f * f;
  float y = side_rect.y0 + 0.2f * f;
  const ImU32 text = im(pal.text);
  for (const LegendEntry& e : entries) {
    const float cy = y + 0.5f * row;
    if (e.kind == LegendEntry::kLine) {
      dl->AddLine(ImVec2(x0, cy), ImVec2(x0 + 1.8f * f, cy), im(e.colours[0]), e.width);
    } else {
      const float r = 0.32f * f;
      for (std::size_t i = 0; i < e.colours.size(); ++i) {
        dl->AddCircleFilled(ImVec2(x0 + r + static_cast<float>(i) * 2.2f * r, cy), r, im(e.colours[i]), 16);
      }
    }
    dl->AddText(ImVec2(x0 + 2.4f * f, cy - 0.55f * f), text, e.text.c_str());
    y += row;
  }
  return y;
}

void Renderer::Impl::draw_plot(ImDrawList* dl, const Rect& r, const std::vector<float>& xs,
                               const std::vector<float>& ys, float xscale, float yscale, float cur_x,
                               float cur_y, const char* title, bool x_label, Rgb colour) {
  const ImU32 text = im(settings.palette.text);
  const std::size_t n = std::min(xs.size(), ys.size());
  double xmax = cur_x * xscale, ymin = 0, ymax = cur_y * yscale;
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(xs[i]) || !std::isfinite(ys[i])) continue;
    xmax = std::max(xmax, static_cast<double>(xs[i]) * xscale);
    ymin = std::min(ymin, static_cast<double>(ys[i]) * yscale);
    ymax = std::max(ymax, static_cast<double>(ys[i]) * yscale);
  }
  if (!(xmax > 0)) xmax = 1;
  xmax *= 1.04;  // headroom: the current point is usually the last one
  if (!(ymax > ymin)) ymax = ymin + 1;
  ymax += 0.05 * (ymax - ymin);

  const Rect a{r.x0 + 3.4f * f, r.y0 + 1.3f * f, r.x1 - 1.5f * f, r.y1 - (x_label ? 2.5f : 1.3f) * f};
  dl->AddText(ImVec2(r.x0 + 0.2f * f, r.y0), text, title);
  if (a.w() < 2 * f || a.h() < f) return;
  auto px = [&](double x, double y) {
    return ImVec2(a.x0 + static_cast<float>(x / xmax) * a.w(),
                  a.y1 - static_cast<float>((y - ymin) / (ymax - ymin)) * a.h());
  };
  dl->AddRect(ImVec2(a.x0, a.y0), ImVec2(a.x1, a.y1), IM_COL32(90, 90, 90, 255), 0, 0, 1);
  const double xs_step = nice_step(xmax, 3), ys_step = nice_step(ymax - ymin, 3);
  for (double v = 0; v <= xmax * (1 + 1e-9); v += xs_step) {
    const ImVec2 p = px(v, ymin);
    dl->AddLine(p, ImVec2(p.x, p.y + 0.25f * f), text, 1);
    const std::string label = format("%.*f", decimals_for(xs_step), v);
    const float tw = ImGui::CalcTextSize(label.c_str()).x;
    dl->AddText(ImVec2(p.x - 0.5f * tw, p.y + 0.2f * f), text, label.c_str());
  }
  for (double v = std::ceil(ymin / ys_step - 1e-9) * ys_step; v <= ymax; v += ys_step) {
    const ImVec2 p = px(0, v);
    dl->AddLine(p, ImVec2(p.x - 0.25f * f, p.y), text, 1);
    const std::string label = format("%.*f", decimals_for(ys_step), std::abs(v) < ys_step * 1e-6 ? 0.0 : v);
    const float tw = ImGui::CalcTextSize(label.c_str()).x;
    dl->AddText(ImVec2(p.x - 0.35f * f - tw, p.y - 0.5f * f), text, label.c_str());
  }
  if (x_label) {
    const char* xl = "axial strain (%)";
    const float tw = ImGui::CalcTextSize(xl).x;
    dl->AddText(ImVec2(0.5f * (a.x0 + a.x1 - tw), a.y1 + 1.2f * f), text, xl);
  }
  // Curve, decimated to the first/min/max/last point of each pixel column: long histories stay
  // cheap and peaks survive.
  std::vector<ImVec2> pts;
  pts.reserve(std::min<std::size_t>(n, 4 * static_cast<std::size_t>(a.w()) + 4));
  int column = INT32_MIN;
  std::size_t col_begin = pts.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(xs[i]) || !std::isfinite(ys[i])) continue;
    const ImVec2 p = px(xs[i] * xscale, ys[i] * yscale);
    const int c = static_cast<int>(std::floor(p.x));
    if (c != column) {
      column = c;
      col_begin = pts.size();
      pts.push_back(p);
      continue;
    }
    // Same column: keep at most first, min, max, last (in this order of arrival).
    std::size_t count = pts.size() - col_begin;
    if (count < 4) {
      pts.push_back(p);
      continue;
    }
    ImVec2* b = &pts[col_begin];
    float lo = std::min(b[1].y, b[2].y), hi = std::max(b[1].y, b[2].y);
    lo = std::min({lo, b[3].y, p.y});
    hi = std::max({hi, b[3].y, p.y});
    b[1].y = lo;
    b[2].y = hi;
    b[3] = p;
  }
  dl->PushClipRect(ImVec2(a.x0, a.y0), ImVec2(a.x1 + 1, a.y1 + 1), true);
  if (pts.size() >= 2) {
    dl->AddPolyline(pts.data(), static_cast<int>(pts.size()), im(colour), 0, std::max(1.5f, 0.12f * f));
  }
  const ImVec2 cur = px(cur_x * xscale, cur_y * yscale);
  dl->AddCircleFilled(cur, 0.32f * f, IM_COL32(220, 0, 0, 255), 16);
  dl->AddCircle(cur, 0.32f * f, IM_COL32(0, 0, 0, 255), 16, 1);
  dl->PopClipRect();
}

void Renderer::Impl::draw_inset(const Snapshot& s, ImDrawList* dl, float top) {
  const Rect area{side_rect.x0 + 0.2f * f, top + 0.4f * f, side_rect.x1, side_rect.y1};
  if (area.h() < 6 * f) return;  // no room left under the legend
  const float half = 0.5f * area.h();
  const Rect upper{area.x0, area.y0, area.x1, area.y0 + half};
  const Rect lower{area.x0, area.y0 + half, area.x1, area.y1};
  const float cur_strain = static_cast<float>(s.axial_strain);
  draw_plot(dl, upper, s.curve_strain, s.curve_stress, 100.0f, 1e-6f, cur_strain,
            static_cast<float>(s.axial_stress),
            s.test == "biaxial" ? "deviatoric stress (MPa)" : "axial stress (MPa)", false, Rgb{31, 119, 180});
  draw_plot(dl, lower, s.curve_strain, s.curve_cracks, 100.0f, 1.0f, cur_strain,
            static_cast<float>(s.cracks.size()), "cracks", true, Rgb{255, 120, 0});
}

void Renderer::Impl::draw_panel(const Snapshot& s) {
  ImGui::SetNextWindowPos(ImVec2(view_rect.x0 + 0.3f * f, view_rect.y0 + 0.3f * f), ImGuiCond_Always);
  const ImGuiWindowFlags flags = ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize |
                                 ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoMove |
                                 ImGuiWindowFlags_NoNav | ImGuiWindowFlags_NoFocusOnAppearing;
  ImGui::Begin("state", nullptr, flags);
  std::size_t bonded = 0, shear = 0;
  for (const SnapshotLink& l : s.links) bonded += l.bonded ? 1 : 0;
  for (const SnapshotCrack& c : s.cracks) shear += c.mode == CrackMode::Shear ? 1 : 0;
  ImGui::Text("particles %zu   links %zu (bonded %zu)", s.particles.size(), s.links.size(), bonded);
  ImGui::Text("cracks %zu (tension %zu, shear %zu)", s.cracks.size(), s.cracks.size() - shear, shear);
  ImGui::Text("t = %.4g s   max |F| = %s", s.time, format_force(force_scale).c_str());
  int i = 0;
  for (Layer layer : all_layers()) {
    if (i++ % 4 != 0) ImGui::SameLine();
    const std::string name(layer_name(layer));
    if (ui->button(name, (settings.layers & layer) != 0) && settings.panel_toggles_layers) {
      settings.layers ^= layer;  // takes effect in the next frame
    }
  }
  ImGui::End();
}

void Renderer::Impl::build_ui(const Snapshot& s) {
  ImDrawList* dl = ui->background();
  if (settings.title) draw_title(s, dl);
  if (settings.legend) {
    draw_scale_bar(dl);
    draw_colour_bars(dl);
  }
  float top = side_rect.y0;
  if (settings.legend) top = draw_legend(s, dl);
  if (settings.overlay_inset) draw_inset(s, dl, top);
  if (settings.overlay_panel) draw_panel(s);
}

Renderer::Renderer(const RenderSettings& settings) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.settings = settings;
  const int w = settings.width, h = settings.height;
  if (w < kMinSize || h < kMinSize || w > kMaxSide || h > kMaxSide || static_cast<long>(w) * h > kMaxPixels) {
    throw std::invalid_argument("Renderer: size " + std::to_string(w) + "x" + std::to_string(h) +
                                " out of range (" + std::to_string(kMinSize) + " .. 3840x2160)");
  }
  m.f = settings.font_px > 0 ? settings.font_px
                             : std::clamp(std::round(static_cast<float>(h) / 45.0f), 12.0f, 48.0f);
  m.ctx = std::make_unique<gl::Context>(w, h);
  const std::filesystem::path dir = shader_dir();
  std::string font = settings.font_path;
  if (font.empty() && std::filesystem::is_regular_file(BPM2D_DEFAULT_FONT)) font = BPM2D_DEFAULT_FONT;
  try {
    m.disk_prog = gl::load_program(dir, "disk");
    m.seg_prog = gl::load_program(dir, "segment");
    m.ui = std::make_unique<ImGuiLayer>(dir, font, m.f);
  } catch (...) {
    glDeleteProgram(m.disk_prog);
    glDeleteProgram(m.seg_prog);
    throw;
  }
  m.disk_world = glGetUniformLocation(m.disk_prog, "u_world");
  m.disk_viewport = glGetUniformLocation(m.disk_prog, "u_viewport");
  m.disk_outline = glGetUniformLocation(m.disk_prog, "u_outline_px");
  m.seg_world = glGetUniformLocation(m.seg_prog, "u_world");
  m.seg_viewport = glGetUniformLocation(m.seg_prog, "u_viewport");

  // One VAO per instanced layer kind; divisor 1 makes every attribute per instance.
  auto setup = [](GLuint* vao, GLuint* vbo) {
    glGenVertexArrays(1, vao);
    glGenBuffers(1, vbo);
    glBindVertexArray(*vao);
    glBindBuffer(GL_ARRAY_BUFFER, *vbo);
  };
  auto attrib = [](GLuint index, GLint size, GLenum type, GLboolean norm, GLsizei stride,
                   std::size_t offset) {
    glEnableVertexAttribArray(index);
    glVertexAttribPointer(index, size, type, norm, stride, reinterpret_cast<void*>(offset));
    glVertexAttribDivisor(index, 1);
  };
  setup(&m.disk_vao, &m.disk_vbo);
  attrib(0, 2, GL_FLOAT, GL_FALSE, sizeof(DiskInstance), offsetof(DiskInstance, x));
  attrib(1, 1, GL_FLOAT, GL_FALSE, sizeof(DiskInstance), offsetof(DiskInstance, r));
  attrib(2, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(DiskInstance), offsetof(DiskInstance, rgba));
  setup(&m.seg_vao, &m.seg_vbo);
  attrib(0, 4, GL_FLOAT, GL_FALSE, sizeof(SegmentInstance), offsetof(SegmentInstance, x0));
  attrib(1, 1, GL_FLOAT, GL_FALSE, sizeof(SegmentInstance), offsetof(SegmentInstance, width_px));
  attrib(2, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(SegmentInstance), offsetof(SegmentInstance, rgba));
  glBindVertexArray(0);
  gl::check("Renderer setup");
}

Renderer::~Renderer() {
  Impl& m = *impl_;
  try {
    m.ctx->make_current();
  } catch (...) {
    // Wrong thread: GL objects cannot be freed here and the context may be current elsewhere.
    // Leak them rather than crash.
    (void)m.ui.release();
    (void)m.ctx.release();
    return;
  }
  m.ui.reset();
  glDeleteBuffers(1, &m.disk_vbo);
  glDeleteBuffers(1, &m.seg_vbo);
  glDeleteVertexArrays(1, &m.disk_vao);
  glDeleteVertexArrays(1, &m.seg_vao);
  glDeleteProgram(m.disk_prog);
  glDeleteProgram(m.seg_prog);
  m.ctx.reset();
}

const std::vector<std::uint8_t>& Renderer::render(const Snapshot& snapshot) {
  Impl& m = *impl_;
  m.ctx->make_current();
  const Rgb bg = m.settings.palette.background;
  glDisable(GL_SCISSOR_TEST);
  glClearColor(bg.r / 255.0f, bg.g / 255.0f, bg.b / 255.0f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT);
  m.layout(snapshot);
  m.build_scene(snapshot);
  m.draw_scene();
  // ImGui sizes an auto-resized window one frame after it first appears; a throw-away pass on
  // the first frame makes even a single rendered frame show the panel.
  if (m.first_frame && m.settings.overlay_panel) {
    const unsigned layers = m.settings.layers;
    m.ui->new_frame(m.settings.width, m.settings.height, m.mouse_x, m.mouse_y, false);
    m.build_ui(snapshot);
    m.ui->end_frame_without_drawing();
    m.settings.layers = layers;
  }
  m.first_frame = false;
  m.ui->new_frame(m.settings.width, m.settings.height, m.mouse_x, m.mouse_y, m.mouse_down);
  m.build_ui(snapshot);
  m.ui->render(m.settings.width, m.settings.height);
  m.ctx->read_rgb(&m.pixels);
  return m.pixels;
}

void Renderer::render_png(const Snapshot& snapshot, const std::filesystem::path& path) {
  const std::vector<std::uint8_t>& rgb = render(snapshot);
  write_png(path, rgb.data(), width(), height());
}

int Renderer::width() const { return impl_->settings.width; }
int Renderer::height() const { return impl_->settings.height; }
const RenderSettings& Renderer::settings() const { return impl_->settings; }
void Renderer::set_layers(unsigned layers) { impl_->settings.layers = layers; }

void Renderer::set_mouse(float x, float y, bool left_down) {
  impl_->mouse_x = x;
  impl_->mouse_y = y;
  impl_->mouse_down = left_down;
}

bool Renderer::clicked(std::string_view name) const { return impl_->ui->clicked(name); }

std::optional<WidgetRect> Renderer::button_rect(std::string_view name) const {
  const WidgetRect* r = impl_->ui->rect(name);
  if (!r) return std::nullopt;
  return *r;
}

std::vector<std::string> Renderer::buttons() const { return impl_->ui->names(); }

std::filesystem::path Renderer::shader_dir() {
  const char* env = std::getenv("BPM2D_SHADER_DIR");
  if (env && *env) return env;
  return BPM2D_SHADER_DIR;
}

}  // namespace bpm2d
