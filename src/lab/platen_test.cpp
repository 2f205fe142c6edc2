#include "lab/platen_test.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "lab/format.h"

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
  static double strain(const World& w, const std::vector<std::int32_t>& left,
                       const std::vector<std::int32_t>& right, double width0) {
    if (width0 <= 0.0) return 0.0;
    return -((mean_x(w, right) - mean_x(w, left)) - width0) / width0;
  }
};

}  // namespace

PlatenTestResult run_platen_test(World& world, const TestSettings& test, const SampleObserver& observer) {
  if (!observer) return run_platen_test(world, test, ControlObserver{});
  return run_platen_test(world, test, [&observer](const World& w, const Sample& s, PlatenControl& c) {
    if (!observer(w, s)) {
      c.stop = true;
      c.stop_reason = "stopped by observer";
    }
  });
}

namespace {
/// The kinetic energy of the equations of motion: each body's mass and inertia with the mass and
/// body scaling the step uses (a clump's members move with it, so their sum is the grain's).
double scaled_kinetic_energy(const World& w) {
  const Particles& p = w.p;
  double e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    e += 0.5 * p.mass[i] * p.scale_t[i] * p.v[i].squaredNorm() +
         0.5 * p.inertia[i] * p.scale_r[i] * p.w[i] * p.w[i];
  return e;
}

/// dt over the critical step of the present neighbour list, its largest value and where it was met.
void track_critical_step(const World& world, PlatenTestResult& res) {
  const double ratio = res.dt / world.critical_dt_now();
  if (ratio > res.dt_over_critical_max) {
    res.dt_over_critical_max = ratio;
    res.dt_over_critical_max_strain = res.series.empty() ? 0.0 : res.series.back().axial_strain;
  }
}

/// The share of a confining stress the installation must reach, at two samples in a row, before
/// the loading starts (during the loading the error is measured, not bounded: confinement_error_max).
constexpr double kConfinementTolerance = 0.01;

/// The servo walls' speed limit over the platens' loading speed: the gain alone keeps the servo
/// stable; the limit keeps the installation from a specimen that touches a wall at one particle
/// (a large gain) quasi-static, and lets a dilating specimen push the walls back as fast as it
/// fails (twice the platen speed held the stress within 4 % up to the peak but let it rise by
/// half after it in small_ucs).
constexpr double kServoSpeedOverPlaten = 10.0;

/// A wall by its index in World::walls (the test keeps them as std::int32_t, as the bytes do).
Wall& wall_at(World& w, std::int32_t i) { return w.walls[static_cast<std::size_t>(i)]; }
const Wall& wall_at(const World& w, std::int32_t i) { return w.walls[static_cast<std::size_t>(i)]; }

/// Particles touching a wall now: each adds the wall's kn to what the wall pushes against.
std::int32_t touching(const World& world, const Wall& wall) {
  std::int32_t n = 0;
  Vec2 dir;
  for (std::size_t i = 0; i < world.p.size(); ++i)
    if (wall.penetration(world.p.x[i], world.p.r[i], dir) > 0.0) ++n;
  return n;
}

double platen_gap(const World& w, const PlatenTestState& st) {
  return wall_at(w, st.top).point.y() - wall_at(w, st.bottom).point.y();
}
double lateral_gap(const World& w, const PlatenTestState& st) {
  return wall_at(w, st.right).point.x() - wall_at(w, st.left).point.x();
}

/// PFC2D's servo for one wall, with an integral term: it moves towards the specimen at
/// u = alpha A (e + I) / (k N dt), e = target - sigma, sigma its force over its length A now, k N
/// the stiffness of its N contacts: one step then corrects alpha of the error (stable for alpha
/// < 1), at most umax either way. I, the wall's `integral`, adds beta e each step unless the speed
/// is at its bound (no wind-up): a specimen that widens at a steady rate is then held at the target
/// instead of trailing it by the error that drives the wall at that rate. beta = 0 is PFC2D's
/// servo (I stays 0 and is not added).
double servo_speed(const World& world, std::int32_t wall, double length, std::int32_t contacts, double target,
                   double alpha, double beta, double umax, double& integral) {
  const Wall& w = wall_at(world, wall);
  const double area = length * kThickness;
  const double error = target - w.force / area;
  const double drive = beta > 0.0 ? error + integral : error;
  const double u = alpha * area * drive / (w.kn * std::max(contacts, 1) * world.dt());
  if (beta > 0.0 && std::fabs(u) < umax) integral += beta * error;
  return std::clamp(u, -umax, umax);
}

/// The lateral walls (and, while the confinement is installed, the platens) follow the servo; the
/// walls never move faster than kServoSpeedOverPlaten times the loading platens. The integral term
/// acts during the loading only: the installation is PFC2D's servo, and the loading's integral
/// starts from zero (one carried over from the installation, where the walls closed in on the
/// specimen, pushed sigma_3 6 % off the target in the first samples of the loading).
void set_servo_velocities(World& world, PlatenTestState& st, const TestSettings& test, bool platens) {
  const double width = lateral_gap(world, st), height = platen_gap(world, st);
  const double umax = kServoSpeedOverPlaten * test.platen_velocity, target = test.confining_stress,
               a = test.servo_gain, b = platens ? 0.0 : test.servo_integral;
  const auto& n = st.servo_contacts;
  auto& in = st.servo_integral;
  wall_at(world, st.left).velocity =
      Vec2(servo_speed(world, st.left, height, n[2], target, a, b, umax, in[2]), 0);
  wall_at(world, st.right).velocity =
      Vec2(-servo_speed(world, st.right, height, n[3], target, a, b, umax, in[3]), 0);
  if (!platens) return;
  wall_at(world, st.bottom).velocity =
      Vec2(0, servo_speed(world, st.bottom, width, n[0], target, a, b, umax, in[0]));
  wall_at(world, st.top).velocity =
      Vec2(0, -servo_speed(world, st.top, width, n[1], target, a, b, umax, in[1]));
}

void count_servo_contacts(const World& world, PlatenTestState& st) {
  const std::int32_t walls[4] = {st.bottom, st.top, st.left, st.right};
  for (int k = 0; k < 4; ++k) st.servo_contacts[k] = touching(world, wall_at(world, walls[k]));
}

/// The platens' and the lateral walls' mean stresses now (Pa): sigma_1 and sigma_3.
std::pair<double, double> biaxial_stresses(const World& w, const PlatenTestState& st) {
  const auto f = [&w](std::int32_t i) { return wall_at(w, i).force; };
  return {0.5 * (f(st.bottom) + f(st.top)) / (lateral_gap(w, st) * kThickness),
          0.5 * (f(st.left) + f(st.right)) / (platen_gap(w, st) * kThickness)};
}

/// `steps` steps with the servo set before each (PFC2D's servo acts every cycle).
void run_servoed(World& world, PlatenTestState& st, const TestSettings& test, std::int64_t steps,
                 bool platens) {
  for (std::int64_t k = 0; k < steps; ++k) {
    set_servo_velocities(world, st, test, platens);
    world.step();
  }
}

/// Biaxial: the four walls servo the specimen to the confining stress (isotropic) before the
/// loading, until both mean stresses are within kConfinementTolerance of it at two samples in a
/// row; then the platens stop. Throws TestFailed past test.max_steps or if the assembly blows up.
void install_confinement(World& world, PlatenTestState& st, const TestSettings& test) {
  const std::int64_t start = world.step_count();
  const double target = test.confining_stress;
  for (int within = 0; within < 2;) {
    count_servo_contacts(world, st);
    try {
      run_servoed(world, st, test, test.record_every, true);
    } catch (const AssemblyBlewUp& e) {
      st.res.stop_reason = "failure";
      throw TestFailed("while the confinement was installed: " + std::string(e.what()), st.res);
    }
    const auto [s1, s3] = biaxial_stresses(world, st);
    const bool held = std::fabs(s1 - target) <= kConfinementTolerance * target &&
                      std::fabs(s3 - target) <= kConfinementTolerance * target;
    within = held ? within + 1 : 0;
    if (world.step_count() - start >= test.max_steps) {
      st.res.stop_reason = "failure";
      throw TestFailed("the servo did not install test.confining_stress_MPa = " + significant(target / 1e6) +
                           " within " + std::to_string(test.max_steps) + " steps (test.max_steps; sigma_1 " +
                           significant(s1 / 1e6) + " MPa, sigma_3 " + significant(s3 / 1e6) +
                           " MPa): check test.servo_gain and test.platen_velocity_m_s",
                       st.res);
    }
  }
  wall_at(world, st.bottom).velocity = Vec2(0, 0);
  wall_at(world, st.top).velocity = Vec2(0, 0);
  st.res.confinement_steps = world.step_count() - start;
}
/// Curved jaws of radius ratio R for a Brazilian disk (R: the disk's radius, the farthest reach
/// of a particle from its box's centre), their centres on the loaded diameter, each moved up to
/// the first particle it touches; the result's width and height become the disk's diameter and
/// the jaws' gap.
void place_jaws(const World& world, const TestSettings& test, Vec2& bottom_point, Vec2& top_point,
                PlatenTestResult& res) {
  const std::size_t n = world.p.size();
  const Vec2 centre = res.centre;
  double disk_r = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    disk_r = std::max(disk_r, (world.p.x[i] - centre).norm() + world.p.r[i]);
  const double jaw_r = test.jaw_radius_ratio * disk_r;
  // Particle i touches a jaw whose centre is h along the axis from it when h = sqrt((jaw_r -
  // r_i)^2 - dx_i^2): the top jaw's centre can come down to the highest of y_i - h, the bottom's
  // up to the lowest of y_i + h.
  double top_c = -std::numeric_limits<double>::max(), bottom_c = -top_c;
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = world.p.x[i].x() - centre.x(), reach = jaw_r - world.p.r[i];
    const double h = std::sqrt(std::max(0.0, reach * reach - dx * dx));
    top_c = std::max(top_c, world.p.x[i].y() - h);
    bottom_c = std::min(bottom_c, world.p.x[i].y() + h);
  }
  top_point = Vec2(centre.x(), top_c + jaw_r);
  bottom_point = Vec2(centre.x(), bottom_c - jaw_r);
  res.width = 2.0 * disk_r;                       // the disk's diameter
  res.height = top_point.y() - bottom_point.y();  // the jaws' gap
}

/// Loading arcs of the disk's own rim particles (held fixed), the walls marking their travel.
void select_arcs(World& world, const TestSettings& test, PlatenTestState& st, Vec2& bottom_point,
                 Vec2& top_point) {
  const std::size_t n = world.p.size();
  const Vec2 centre = st.res.centre;
  PlatenTestResult& res = st.res;
  // Each arc: the particles at most half its angle from the loaded (vertical) diameter on its
  // side whose reach from the centre is within the largest radius of the farthest one there (the
  // rim layer of that sector; a cut disk is round only to about a particle).
  const double half = 0.5 * test.loading_arc_deg * std::numbers::pi / 180.0;
  auto in_sector = [&](std::size_t i, bool top) {
    const Vec2 d = world.p.x[i] - centre;
    return (d.y() > 0.0) == top && std::atan2(std::fabs(d.x()), std::fabs(d.y())) <= half;
  };
  for (const bool top : {false, true}) {
    double far = 0.0;
    for (std::size_t i = 0; i < n; ++i)
      if (in_sector(i, top)) far = std::max(far, (world.p.x[i] - centre).norm() + world.p.r[i]);
    for (std::size_t i = 0; i < n; ++i) {
      if (!in_sector(i, top) || (world.p.x[i] - centre).norm() + world.p.r[i] < far - world.rmax()) continue;
      if (world.p.clump[i] >= 0)
        throw std::invalid_argument("test.loading_arc_deg = " + significant(test.loading_arc_deg) +
                                    ": a loading arc would hold a member of a clump (a rigid grain moves as "
                                    "one body): load this disk with platens or jaws");
      (top ? st.arc_top : st.arc_bottom).push_back(static_cast<std::int32_t>(i));
    }
  }
  if (st.arc_top.empty() || st.arc_bottom.empty())
    throw std::invalid_argument(
        "test.loading_arc_deg = " + significant(test.loading_arc_deg) +
        ": no rim particle within half that angle of the loaded diameter: widen the arc");
  for (const auto* arc : {&st.arc_bottom, &st.arc_top})
    for (const auto i : *arc) {
      world.p.fixed[i] = 7;  // x, y and rotation prescribed
      world.p.v[i] = Vec2(0, 0);
      world.p.w[i] = 0.0;
    }
  // The walls mark the arcs' outer reach along the axis; the width stays the disk's extent.
  double top_y = -std::numeric_limits<double>::max(), bottom_y = -top_y;
  for (const auto i : st.arc_top) top_y = std::max(top_y, world.p.x[i].y() + world.p.r[i]);
  for (const auto i : st.arc_bottom) bottom_y = std::min(bottom_y, world.p.x[i].y() - world.p.r[i]);
  top_point = Vec2(centre.x(), top_y);
  bottom_point = Vec2(centre.x(), bottom_y);
  res.height = top_y - bottom_y;
}

}  // namespace

PlatenTestState begin_platen_test(World& world, const TestSettings& test) {
  PlatenTestState st;
  PlatenTestResult& res = st.res;
  res.kind = test.kind;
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
  res.centre = Vec2(0.5 * (xmin + xmax), 0.5 * (ymin + ymax));
  const double kw = wall_kn(world.wall_settings(), world.rules.materials.at(0));
  for (auto& w : world.walls) w.active = false;
  // Flat platens touching the specimen's extremes; for a Brazilian disk, curved jaws of radius
  // ratio R (R: the disk's radius, the farthest reach of a particle from its box's centre), their
  // centres on the loaded diameter, each moved up to the first particle it touches; or loading
  // arcs of the disk's own rim particles, the walls marking their travel.
  const bool jaws = test.kind == TestKind::Brazilian && test.jaw_radius_ratio > 0.0;
  const bool arcs = test.kind == TestKind::Brazilian && test.loading_arc_deg > 0.0;
  if (jaws && arcs)
    throw std::invalid_argument(
        "test.jaw_radius_ratio and test.loading_arc_deg both set: a Brazilian disk is "
        "loaded by jaws or by arcs, not both");
  Vec2 bottom_point(0, ymin), top_point(0, ymax);
  if (jaws) place_jaws(world, test, bottom_point, top_point, res);
  if (arcs) select_arcs(world, test, st, bottom_point, top_point);
  st.bottom = world.add_wall({bottom_point, Vec2(0, 1), Vec2(0, 0), kw});
  st.top = world.add_wall({top_point, Vec2(0, -1), Vec2(0, 0), kw});
  for (const auto w : {st.bottom, st.top}) {
    world.walls[w].mu = test.platen_friction;
    world.walls[w].ks = kw / world.rules.materials.at(0).kn_ks;
    if (jaws) world.walls[w].radius = test.jaw_radius_ratio * 0.5 * res.width;
    if (arcs) world.walls[w].active = false;
  }
  const bool biaxial = test.kind == TestKind::Biaxial;
  if (biaxial) {  // lateral walls touching the specimen's sides
    st.left = world.add_wall({Vec2(xmin, 0), Vec2(1, 0), Vec2(0, 0), kw});
    st.right = world.add_wall({Vec2(xmax, 0), Vec2(-1, 0), Vec2(0, 0), kw});
    res.confining_stress = test.confining_stress;
  }
  world.invalidate_neighbours();
  world.update_dt();
  res.dt = world.dt();
  if (biaxial && test.confining_stress > 0.0) {
    install_confinement(world, st, test);
    res.confinement_cracks = static_cast<std::int64_t>(world.cracks.size());
    res.height = platen_gap(world, st);
    res.width = lateral_gap(world, st);
    ymin = wall_at(world, st.bottom).point.y();
    ymax = wall_at(world, st.top).point.y();
  }
  if (biaxial) st.lateral_gap0 = lateral_gap(world, st);
  world.reset_reference_positions();
  world.cracks.clear();

  LateralGauge gauge;
  gauge.init(world, 0.5 * (ymin + ymax));
  st.gauge_left = std::move(gauge.left);
  st.gauge_right = std::move(gauge.right);
  st.gauge_width0 = gauge.width0;
  st.h0 = res.height;
  st.ramp_time = test.ramp_strain * st.h0 / (2.0 * test.platen_velocity);
  st.force_to_stress =
      test.kind == TestKind::Uniaxial ? 1.0 / res.width : 2.0 / (std::numbers::pi * res.width);
  st.control.platen_velocity = test.platen_velocity;
  res.start_step = world.step_count();
  res.start_time = world.time();
  return st;
}

namespace {
/// Ends the test with what it has so far (its metrics from the good samples).
[[noreturn]] void fail_test(const World& world, PlatenTestResult& res, const std::string& why) {
  res.steps = world.step_count() - res.start_step;
  res.stop_reason = "failure";
  res.metrics = analyze(res.series);
  throw TestFailed(why, res);
}
}  // namespace

bool advance_platen_test(World& world, PlatenTestState& st, const TestSettings& test,
                         const ControlObserver& observer) {
  PlatenTestResult& res = st.res;
  const std::int64_t start = res.start_step;
  const double t0 = res.start_time;
  const std::size_t bottom = static_cast<std::size_t>(st.bottom), top = static_cast<std::size_t>(st.top);
  const double t = world.time() - t0;
  const double v = st.control.platen_velocity * (st.ramp_time > 0.0 ? std::min(1.0, t / st.ramp_time) : 1.0);
  world.walls[bottom].velocity = Vec2(0, v);
  world.walls[top].velocity = Vec2(0, -v);
  for (const auto i : st.arc_bottom) world.p.v[i] = Vec2(0, v);
  for (const auto i : st.arc_top) world.p.v[i] = Vec2(0, -v);
  const bool biaxial = st.left >= 0;
  try {
    if (biaxial)
      run_servoed(world, st, test, test.record_every, false);
    else
      world.run(test.record_every);
  } catch (const AssemblyBlewUp& e) {
    fail_test(world, res, "at test step " + std::to_string(world.step_count() - start) + ": " + e.what());
  }

  Sample s;
  s.step = world.step_count() - start;
  s.time = world.time() - t0;
  const double gap = world.walls[top].point.y() - world.walls[bottom].point.y();
  s.axial_strain = (st.h0 - gap) / st.h0;
  s.lateral_strain = LateralGauge::strain(world, st.gauge_left, st.gauge_right, st.gauge_width0);
  if (st.arc_top.empty()) {
    s.platen_force = 0.5 * (world.walls[top].force + world.walls[bottom].force);
  } else {  // the disk pushes the top arc up and the bottom arc down
    double up = 0.0, down = 0.0;
    for (const auto i : st.arc_top) up += world.p.f[i].y();
    for (const auto i : st.arc_bottom) down -= world.p.f[i].y();
    s.platen_force = 0.5 * (up + down);
  }
  s.axial_stress = s.platen_force * st.force_to_stress;
  if (biaxial) {  // the deviatoric stress over the present gaps; the lateral strain is the gauges'
    const auto [s1, s3] = biaxial_stresses(world, st);
    s.axial_stress = s1 - s3;
    res.lateral_stress.push_back(s3);
    count_servo_contacts(world, st);
  }
  // The crack log only grows during the test: count the new entries since the last sample.
  for (; st.counted < world.cracks.size(); ++st.counted)
    (world.cracks[st.counted].mode == CrackMode::Tension ? st.tension : st.shear)++;
  s.cracks_tension = st.tension;
  s.cracks_shear = st.shear;
  // Impossible measurements end the test here, before the sample joins the series.
  if (!std::isfinite(s.axial_stress) || !std::isfinite(s.axial_strain) || !std::isfinite(s.lateral_strain))
    fail_test(world, res,
              "at test step " + std::to_string(s.step) +
                  ": the measured stress or strain is no longer a number: the assembly blew up (a smaller "
                  "solver.dt_safety, or check solver.mass_scale and the stiffnesses)");
  if (gap <= 0.0)
    fail_test(
        world, res,
        "at test step " + std::to_string(s.step) + ": the platens passed each other (axial strain " +
            significant(100.0 * s.axial_strain) +
            " %): each sample's platen travel outran the specimen (check solver.mass_scale, solver.dt_s and "
            "test.platen_velocity_m_s)");
  res.series.push_back(s);
  if (res.series.size() % 10 == 1) {
    track_critical_step(world, res);
    const double strain = world.strain_energy();
    if (strain > 0.0)
      res.kinetic_energy_ratio.emplace_back(static_cast<std::int64_t>(res.series.size() - 1),
                                            scaled_kinetic_energy(world) / strain);
  }
  // A biaxial test's deviatoric stress starts from what the installation left (either sign, and
  // a few cracks at high confinement): its peak and stops count from the end of the ramp.
  const bool counting = !biaxial || s.axial_strain >= test.ramp_strain;
  if (counting && s.axial_stress > st.peak) {
    st.peak = s.axial_stress;
    st.peak_strain = s.axial_strain;
    st.peak_cracks = s.cracks();
  }
  if (observer) {
    observer(world, s, st.control);
    if (st.control.stop) {
      res.stop_reason = st.control.stop_reason.empty() ? "stopped by observer" : st.control.stop_reason;
      return false;
    }
  }
  // Post-peak: below the fraction of peak, with cracks, and beyond the peak strain by a tenth of
  // it, so a brief local drop (a grain crushed at a platen) does not end the test. Only while the
  // platens close: a hold or an unload lowers the stress on purpose.
  if (counting && st.control.platen_velocity > 0.0 && s.cracks() > 0 &&
      s.axial_strain > 1.1 * st.peak_strain && s.axial_stress < test.stop_fraction * st.peak) {
    res.stop_reason = "post-peak";
    return false;
  }
  // A residual plateau: past stop_strain_over_peak times the peak's strain, at least 5 % below it,
  // the peak one the specimen cracked up to (not the stress the loading starts from).
  if (counting && test.stop_strain_over_peak > 0.0 && st.control.platen_velocity > 0.0 &&
      st.peak_cracks > 0 && s.axial_strain > test.stop_strain_over_peak * st.peak_strain &&
      s.axial_stress < 0.95 * st.peak) {
    res.stop_reason = "past the peak's strain";
    return false;
  }
  if (s.axial_strain >= test.max_axial_strain) {
    res.stop_reason = "max axial strain";
    return false;
  }
  if (s.step >= test.max_steps)
    fail_test(world, res,
              "the test reached test.max_steps = " + std::to_string(test.max_steps) +
                  " steps without its stop (post-peak or test.max_axial_strain; axial strain " +
                  significant(100.0 * s.axial_strain) +
                  " %): raise test.max_steps, or check "
                  "test.platen_velocity_m_s and the stop keys");
  return true;
}

void check_platen_test_wall_time(const World& world, PlatenTestState& st, const TestSettings& test,
                                 double seconds) {
  if (seconds <= test.max_wall_seconds) return;
  const Sample& s = st.res.series.back();
  fail_test(world, st.res,
            "the test ran longer than test.max_wall_s = " + significant(test.max_wall_seconds) +
                " s at test step " + std::to_string(s.step) + " (axial strain " +
                significant(100.0 * s.axial_strain) +
                " %): raise test.max_wall_s, or check test.platen_velocity_m_s and the stop keys");
}

PlatenTestResult finish_platen_test(const World& world, PlatenTestState& st) {
  PlatenTestResult& res = st.res;
  res.steps = world.step_count() - res.start_step;
  track_critical_step(world, res);
  res.metrics = analyze(res.series);
  res.kinetic_energy_ratio_max = std::numeric_limits<double>::quiet_NaN();
  for (const auto& [k, ratio] : res.kinetic_energy_ratio) {
    const auto i = static_cast<std::size_t>(k);
    if (i > res.metrics.peak_index || res.series[i].axial_stress < 0.1 * res.metrics.peak_stress) continue;
    if (!(ratio <= res.kinetic_energy_ratio_max)) res.kinetic_energy_ratio_max = ratio;  // NaN: the first
  }
  res.tensile_strength = res.kind == TestKind::Brazilian ? res.metrics.peak_stress : 0.0;
  if (res.kind == TestKind::Biaxial && res.confining_stress > 0.0)
    for (std::size_t i = 0; i < res.lateral_stress.size(); ++i) {
      const double e = std::fabs(res.lateral_stress[i] - res.confining_stress) / res.confining_stress;
      double& worst =
          i <= res.metrics.peak_index ? res.confinement_error_max : res.confinement_error_max_post_peak;
      worst = std::max(worst, e);
    }
  if (res.kind == TestKind::Brazilian && !res.series.empty())
    res.split = brazilian_split(world.cracks, res.start_step + res.series[res.metrics.peak_index].step,
                                res.centre, res.width);
  return res;
}

BrazilianSplit brazilian_split(const std::vector<CrackEvent>& cracks, std::int64_t after_step, Vec2 centre,
                               double diameter) {
  BrazilianSplit s;
  std::int64_t band = 0;
  const double sixth = diameter / 6.0;
  for (const CrackEvent& c : cracks) {
    if (c.step <= after_step) continue;
    ++s.cracks;
    const Vec2 d = c.position - centre;
    if (std::fabs(d.x()) > sixth) continue;
    ++band;
    (d.y() < -sixth ? s.band_bottom : d.y() > sixth ? s.band_top : s.band_centre)++;
  }
  s.band_fraction = s.cracks > 0 ? static_cast<double>(band) / static_cast<double>(s.cracks) : 0.0;
  s.through_centre =
      s.cracks > 0 && 2 * band >= s.cracks && s.band_bottom > 0 && s.band_centre > 0 && s.band_top > 0;
  return s;
}

PlatenTestResult run_platen_test(World& world, const TestSettings& test, const ControlObserver& observer) {
  PlatenTestState st = begin_platen_test(world, test);
  const auto wall0 = std::chrono::steady_clock::now();
  while (advance_platen_test(world, st, test, observer))
    check_platen_test_wall_time(
        world, st, test, std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count());
  return finish_platen_test(world, st);
}

}  // namespace bpm2d
