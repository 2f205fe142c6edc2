#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <set>
#include <string>
#include <vector>

#include "render/renderer_impl.h"

namespace bpm2d {
namespace {
using namespace render_detail;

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

}  // namespace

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

}  // namespace bpm2d
