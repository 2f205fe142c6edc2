#include "render/renderer.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "render/colormap.h"
#include "render/gl_context.h"
#include "render/imgui_layer.h"
#include "render/renderer_impl.h"

namespace bpm2d {
namespace {
using namespace render_detail;

constexpr int kMinSize = 16;
constexpr int kMaxSide = 3840;
constexpr long kMaxPixels = 3840L * 2160L;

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

}  // namespace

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
