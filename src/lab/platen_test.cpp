#include "lab/platen_test.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

namespace bpm2d {

namespace {

/// Lateral strain gauges: the outermost particles on each side in a band at mid-height.
struct LateralGauge {
  std::vector<std::int32_t> left, right;
  double width0 = 0.0;

  static double mean_x(const World& w, const std::vector<std::int32_t>& ids) {
    double s = 0.0;
    for (auto i : ids) s += w.p.x[i].x();
    return ids.empty() ? 0.0 : s / static_cast<double>(ids.size());
  }
  void init(const World& w, double ymid) {
    const double band = 3.0 * w.rmax();
    double xmin = std::numeric_limits<double>::max(), xmax = -xmin;
    for (std::size_t i = 0; i < w.p.size(); ++i) {
      if (std::fabs(w.p.x[i].y() - ymid) > band) continue;
      xmin = std::min(xmin, w.p.x[i].x() - w.p.r[i]);
      xmax = std::max(xmax, w.p.x[i].x() + w.p.r[i]);
    }
    for (std::size_t i = 0; i < w.p.size(); ++i) {
      if (std::fabs(w.p.x[i].y() - ymid) > band) continue;
      if (w.p.x[i].x() - w.p.r[i] < xmin + w.rmax()) left.push_back(static_cast<std::int32_t>(i));
      if (w.p.x[i].x() + w.p.r[i] > xmax - w.rmax()) right.push_back(static_cast<std::int32_t>(i));
    }
    width0 = mean_x(w, right) - mean_x(w, left);
  }
  /// Compression positive: a widening specimen gives a negative lateral strain.
  double strain(const World& w) const {
    if (width0 <= 0.0) return 0.0;
    return -((mean_x(w, right) - mean_x(w, left)) - width0) / width0;
  }
};

}  // namespace

PlatenTestResult run_platen_test(World& world, TestKind kind, const LoadingSettings& loading,
                                 const SampleObserver& observer) {
  if (!observer) return run_platen_test(world, kind, loading, ControlObserver{});
  return run_platen_test(world, kind, loading,
                         [&observer](const World& w, const Sample& s, PlatenControl& c) {
                           if (!observer(w, s)) {
                             c.stop = true;
                             c.stop_reason = "stopped by observer";
                           }
                         });
}

namespace {
/// dt over the critical step of the present neighbour list, its largest value and where it was met.
void track_critical_step(const World& world, PlatenTestResult& res) {
  const double ratio = res.dt / world.critical_dt_now();
  if (ratio > res.dt_over_critical_max) {
    res.dt_over_critical_max = ratio;
    res.dt_over_critical_max_strain = res.series.empty() ? 0.0 : res.series.back().axial_strain;
  }
}
}  // namespace

PlatenTestResult run_platen_test(World& world, TestKind kind, const LoadingSettings& loading,
                                 const ControlObserver& observer) {
  PlatenTestResult res;
  res.kind = kind;
  const std::size_t n = world.p.size();
  double ymin = std::numeric_limits<double>::max(), ymax = -ymin, xmin = ymin, xmax = -ymin;
  for (std::size_t i = 0; i < n; ++i) {
    ymin = std::min(ymin, world.p.x[i].y() - world.p.r[i]);
    ymax = std::max(ymax, world.p.x[i].y() + world.p.r[i]);
    xmin = std::min(xmin, world.p.x[i].x() - world.p.r[i]);
    xmax = std::max(xmax, world.p.x[i].x() + world.p.r[i]);
  }
  res.width = xmax - xmin;
  res.height = ymax - ymin;
  const double kw = world.wall_settings().kn_factor * 2.0 * world.rules.materials.at(0).Ec;
  for (auto& w : world.walls) w.active = false;
  const auto bottom = world.add_wall({Vec2(0, ymin), Vec2(0, 1), Vec2(0, 0), kw});
  const auto top = world.add_wall({Vec2(0, ymax), Vec2(0, -1), Vec2(0, 0), kw});
  for (const auto w : {bottom, top}) {
    world.walls[w].mu = loading.platen_friction;
    world.walls[w].ks = kw / world.rules.materials.at(0).kn_ks;
  }
  world.invalidate_neighbours();
  world.update_dt();
  res.dt = world.dt();
  world.reset_reference_positions();
  world.cracks.clear();
  std::size_t counted = 0;
  std::int64_t tension = 0, shear = 0;

  LateralGauge gauge;
  gauge.init(world, 0.5 * (ymin + ymax));
  const double h0 = res.height;
  const double ramp_time = loading.ramp_strain * h0 / (2.0 * loading.platen_velocity);
  const double force_to_stress =
      kind == TestKind::Uniaxial ? 1.0 / res.width : 2.0 / (std::numbers::pi * res.width);

  PlatenControl control;
  control.platen_velocity = loading.platen_velocity;
  const auto g = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.4g", v);
    return std::string(b);
  };
  // Ends the test with what it has so far (its metrics from the good samples).
  const auto fail = [&](const std::string& why) {
    res.steps = world.step_count() - res.start_step;
    res.stop_reason = "failure";
    res.metrics = analyze(res.series);
    throw TestFailed(why, res);
  };
  double peak = 0.0, peak_strain = 0.0;
  const std::int64_t start = world.step_count();
  const double t0 = world.time();
  const auto wall0 = std::chrono::steady_clock::now();
  res.start_step = start;
  res.start_time = t0;
  for (;;) {
    const double t = world.time() - t0;
    const double v = control.platen_velocity * (ramp_time > 0.0 ? std::min(1.0, t / ramp_time) : 1.0);
    world.walls[bottom].velocity = Vec2(0, v);
    world.walls[top].velocity = Vec2(0, -v);
    try {
      world.run(loading.record_every);
    } catch (const AssemblyBlewUp& e) {
      fail("at test step " + std::to_string(world.step_count() - start) + ": " + e.what());
    }

    Sample s;
    s.step = world.step_count() - start;
    s.time = world.time() - t0;
    const double gap = world.walls[top].point.y() - world.walls[bottom].point.y();
    s.axial_strain = (h0 - gap) / h0;
    s.lateral_strain = gauge.strain(world);
    s.platen_force = 0.5 * (world.walls[top].force + world.walls[bottom].force);
    s.axial_stress = s.platen_force * force_to_stress;
    // The crack log only grows during the test: count the new entries since the last sample.
    for (; counted < world.cracks.size(); ++counted)
      (world.cracks[counted].mode == CrackMode::Tension ? tension : shear)++;
    s.cracks_tension = tension;
    s.cracks_shear = shear;
    // Impossible measurements end the test here, before the sample joins the series.
    if (!std::isfinite(s.axial_stress) || !std::isfinite(s.axial_strain) || !std::isfinite(s.lateral_strain))
      fail("at test step " + std::to_string(s.step) +
           ": the measured stress or strain is no longer a number: the assembly blew up (a smaller solver.dt_safety, or check solver.mass_scale and the stiffnesses)");
    if (gap <= 0.0)
      fail("at test step " + std::to_string(s.step) + ": the platens passed each other (axial strain " + g(100.0 * s.axial_strain) +
           " %): each sample's platen travel outran the specimen (check solver.mass_scale, solver.dt_s and "
           "test.platen_velocity_m_s)");
    res.series.push_back(s);
    if (res.series.size() % 10 == 1) track_critical_step(world, res);
    if (s.axial_stress > peak) {
      peak = s.axial_stress;
      peak_strain = s.axial_strain;
    }
    if (observer) {
      observer(world, s, control);
      if (control.stop) {
        res.stop_reason = control.stop_reason.empty() ? "stopped by observer" : control.stop_reason;
        break;
      }
    }
    // Post-peak: below the fraction of peak, with cracks, and beyond the peak strain by a tenth of
    // it, so a brief local drop (a grain crushed at a platen) does not end the test. Only while the
    // platens close: a hold or an unload lowers the stress on purpose.
    if (control.platen_velocity > 0.0 && s.cracks() > 0 && s.axial_strain > 1.1 * peak_strain &&
        s.axial_stress < loading.stop_fraction * peak) {
      res.stop_reason = "post-peak";
      break;
    }
    if (s.axial_strain >= loading.max_axial_strain) {
      res.stop_reason = "max axial strain";
      break;
    }
    if (s.step >= loading.max_steps)
      fail("the test reached test.max_steps = " + std::to_string(loading.max_steps) +
           " steps without its stop (post-peak or test.max_axial_strain; axial strain " +
           g(100.0 * s.axial_strain) + " %): raise test.max_steps, or check "
           "test.platen_velocity_m_s and the stop keys");
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count() > loading.max_wall_seconds)
      fail("the test ran longer than test.max_wall_s = " + g(loading.max_wall_seconds) +
           " s at test step " + std::to_string(s.step) + " (axial strain " + g(100.0 * s.axial_strain) +
           " %): raise test.max_wall_s, or check test.platen_velocity_m_s and the stop keys");
  }
  res.steps = world.step_count() - start;
  track_critical_step(world, res);
  res.metrics = analyze(res.series);
  res.tensile_strength = kind == TestKind::Brazilian ? res.metrics.peak_stress : 0.0;
  return res;
}

}  // namespace bpm2d
