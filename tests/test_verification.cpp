// Closed-form checks in a World, through the step the runs use (label "verification"): the
// central-difference step is stable just below its limit 2 / omega and unstable just above it,
// the time-step rule stays below that limit; PFC's local damping takes the energy ratio
// (1 - alpha) / (1 + alpha) each half cycle of a linear oscillator; a hexagonal lattice has the
// Poisson's ratio and modulus of its springs; a bonded pair in compression the stiffness
// t (Ec + pb_Ec), and breaks when T / A + |M| R / I reaches sigma_c; a wave in a bonded chain the speed
// 2R sqrt(kn_bar A / m); undamped collisions (disk-disk head on and oblique,
// clump-wall) keep energy and momentum, with the contact time of the spring; the blow-up guard.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "core/world.h"
#include "test_support.h"

namespace bpm2d {
namespace {

/// An empty World with one material, undamped, on one thread (rotations fixed if asked): the
/// start of every check below that builds its own assembly.
World undamped_world(const MaterialSettings& m, bool fix_rotation = false) {
  World w;
  w.add_material(m);
  SolverSettings st;
  st.damping = 0.0;
  st.threads = 1;
  st.fix_rotation = fix_rotation;
  w.set_step_settings(st);
  return w;
}

/// One degree of freedom: the bonded pair across a gap (the bond alone acts, so the spring is
/// linear), A held, rotations fixed, B moving along the bond: k = kn_bar A, omega = sqrt(k / m).
struct Oscillator {
  World w;
  double omega = 0.0;
  explicit Oscillator(double damping) : w(test::bonded_pair(test::test_material(1e12, 1e12), 2e-6)) {
    SolverSettings st = w.step_settings();
    st.damping = damping;
    st.fix_rotation = true;
    w.set_step_settings(st);
    w.p.fixed[0] = 7;
    const ParallelBond& b = w.bonds.law[0];
    omega = std::sqrt(b.kn * b.area / w.p.mass[1]);
  }
  /// The spring's stretch, from the bond's force. (Not B's position: the first step's increment
  /// v0 dt is counted before B has moved, so B oscillates about a rest point v0 dt off x0.)
  double stretch() const { return w.bonds.state[0].fn / (w.bonds.law[0].kn * w.bonds.law[0].area); }
};

TEST(Verification, CentralDifferenceIsStableJustBelowTwoOverOmegaAndNotAbove) {
  for (const double f : {0.95, 1.05}) {
    Oscillator o(0.0);
    o.w.set_dt(f * 2.0 / o.omega);
    const double v0 = 1e-3;
    o.w.p.v[1] = Vec2(v0, 0.0);
    const double a = v0 / o.omega;  // the amplitude; 4e-10 m, far inside the 2 um gap
    double worst = 0.0;
    for (int i = 0; i < 400 && worst < 1e3 * a; ++i) {
      o.w.step();
      worst = std::max(worst, std::fabs(o.stretch()));
    }
    // Stable, the discrete amplitude is a / sqrt(1 - (omega dt / 2)^2) = 3.2 a at 0.95; unstable,
    // it grows by 1.9 a step at 1.05.
    if (f < 1.0)
      EXPECT_LT(worst, 5.0 * a) << f;
    else
      EXPECT_GT(worst, 1e3 * a) << f;
  }
  // The rule: sqrt(m / k_sum) with k_sum >= k, times the safety factor, is below the limit.
  Oscillator o(0.0);
  EXPECT_LE(o.w.critical_dt(), 1.0 / o.omega);
  EXPECT_LT(o.w.dt(), 2.0 / o.omega);
}

TEST(Verification, LocalDampingTakesOneMinusAlphaOverOnePlusAlphaEachHalfCycle) {
  // Towards the rest position the damping lowers the driving force to (1 - alpha) |F|, away from
  // it raises the restoring force to (1 + alpha) |F|: from one turning point to the next the
  // stored energy 1/2 k A^2 falls by (1 - alpha) / (1 + alpha).
  for (const double alpha : {0.1, 0.3, 0.7}) {
    Oscillator o(alpha);
    o.w.set_dt(0.01 * 2.0 / o.omega);
    o.w.p.v[1] = Vec2(1e-3, 0.0);
    std::vector<double> amplitude;  // |stretch| at each turning point
    double v_prev = o.w.p.v[1].x();
    for (int i = 0; i < 100000 && amplitude.size() < 5; ++i) {
      o.w.step();
      const double v = o.w.p.v[1].x();
      if (v * v_prev < 0.0) amplitude.push_back(std::fabs(o.stretch()));
      v_prev = v;
    }
    ASSERT_EQ(amplitude.size(), 5u) << alpha;
    const double expect = (1.0 - alpha) / (1.0 + alpha);
    for (std::size_t k = 0; k + 1 < amplitude.size(); ++k) {
      const double ratio = amplitude[k + 1] * amplitude[k + 1] / (amplitude[k] * amplitude[k]);
      EXPECT_NEAR(ratio / expect, 1.0, 0.01) << "alpha " << alpha << ", half cycle " << k;
    }
  }
}

// A hexagonal lattice of equal bonded disks, rotations fixed, is an isotropic 2D solid whose
// constants follow from its springs (derivation in src/core/README.md, "Closed-form checks"): with
// K_n = kn_bar A and K_s = ks_bar A per bond, lambda = sqrt(3)/4 (K_n - K_s), mu = sqrt(3)/4 (K_n +
// K_s), so Poisson's ratio (K_n - K_s) / (3 K_n + K_s) and Young's modulus
// 2 sqrt(3) K_n (K_n + K_s) / (3 K_n + K_s) (per metre of thickness). A uniform strain rate is set
// as the particles' velocities for one step, and the stress is read back from the bonds' forces
// (sigma = sum of F l over a particle's three bond directions / its area sqrt(3)/2 l^2).
TEST(Verification, HexagonalLatticeHasThePoissonsRatioAndModulusOfItsSprings) {
  const double R = test::kPairR, gap = 1e-3 * R, l = 2 * R + gap;  // a gap: the contacts stay idle
  for (const double kn_ks : {1.0, 2.5, 1e9}) {
    MaterialSettings m = test::test_material(1e15, 1e15);
    m.pb_kn_ks = kn_ks;
    World w = undamped_world(m, true);
    const int nx = 10, ny = 10;
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        w.add_particle(Vec2(i * l + (j % 2 ? 0.5 * l : 0.0), j * l * std::sqrt(3.0) / 2.0), R, 0);
    // Nearest neighbours only: nx - 1 along each row, 2 nx - 1 between two rows.
    ASSERT_EQ(w.install_bonds(0.01, 1), std::size_t(ny * (nx - 1) + (ny - 1) * (2 * nx - 1)));
    w.update_dt();
    const double dt = w.dt(), rate = 1e-3 / dt;  // a strain of 1e-3 in the step
    const Vec2 o = w.p.x[0];
    for (std::size_t i = 0; i < w.p.size(); ++i) w.p.v[i] = Vec2(rate * (w.p.x[i].x() - o.x()), 0.0);
    const std::vector<Vec2> x0 = w.p.x;  // the step's forces act along the bonds as they began
    w.step();
    // Mean F l per bond direction (every bond of a direction carries the same force), summed.
    double sxx = 0, syy = 0, sxy = 0;
    int count[3] = {0, 0, 0};
    double acc[3][3] = {};
    for (std::size_t k = 0; k < w.bonds.size(); ++k) {
      const Vec2 lv = x0[w.bonds.b[k]] - x0[w.bonds.a[k]];
      const Vec2 fa = -w.bond_force({BondLaw::Parallel, static_cast<std::int32_t>(k)}).force_b;  // on A
      const double ang = std::atan2(lv.y(), lv.x());
      const int d = std::abs(ang) < 0.5 ? 0 : (ang > 0 && ang < 1.6 ? 1 : 2);
      ++count[d];
      acc[d][0] += fa.x() * lv.x();
      acc[d][1] += fa.y() * lv.y();
      acc[d][2] += fa.x() * lv.y();
    }
    for (int d = 0; d < 3; ++d) {
      ASSERT_GT(count[d], 0);
      sxx += acc[d][0] / count[d];
      syy += acc[d][1] / count[d];
      sxy += acc[d][2] / count[d];
    }
    const double area = std::sqrt(3.0) / 2.0 * l * l;
    sxx /= area, syy /= area, sxy /= area;
    const ParallelBond& b = w.bonds.law[0];
    const double Kn = b.kn * b.area, Ks = b.ks * b.area;
    const double eps = rate * dt;
    const double lam = std::sqrt(3.0) / 4.0 * (Kn - Ks), mu = std::sqrt(3.0) / 4.0 * (Kn + Ks);
    EXPECT_NEAR(sxx, (lam + 2 * mu) * eps, 1e-6 * (lam + 2 * mu) * eps) << kn_ks;
    EXPECT_NEAR(syy, lam * eps, 1e-6 * (lam + 2 * mu) * eps) << kn_ks;
    EXPECT_NEAR(sxy, 0.0, 1e-6 * (lam + 2 * mu) * eps) << kn_ks;
    // Poisson's ratio and Young's modulus of the lattice from the measured constants.
    const double lam_m = syy / eps, mu_m = 0.5 * (sxx - syy) / eps;
    const double nu = lam_m / (lam_m + 2 * mu_m), E = 4 * mu_m * (lam_m + mu_m) / (lam_m + 2 * mu_m);
    EXPECT_NEAR(nu, (Kn - Ks) / (3 * Kn + Ks), 1e-6) << kn_ks;
    const double E0 = 2 * std::sqrt(3.0) * Kn * (Kn + Ks) / (3 * Kn + Ks);
    EXPECT_NEAR(E, E0, 1e-6 * E0) << kn_ks;
  }
}

// Undamped collisions through World::step: two equal disks meeting head on part with their
// relative velocity reversed (restitution 1) after pi sqrt(m* / kn) in contact (m* = m / 2, kn the
// series contact stiffness); an oblique, frictionless impact with spin keeps the energy, the
// momentum and each spin; a spinning clump bouncing off a frictionless wall keeps its energy.
struct TwoDisks {
  World w;
  double m = 0.0;
  TwoDisks(double dy, double mu) {
    MaterialSettings mat = test::test_material(1e12, 1e12);
    mat.mu = mu;
    w = undamped_world(mat);
    const double R = test::kPairR;
    w.add_particle(Vec2(0, 0), R, 0);
    w.add_particle(Vec2(2 * R + 1e-6, dy), R, 0);  // 1 um apart
    m = w.p.mass[0];
  }
  double energy() const {
    double e = 0.0;
    for (std::size_t i = 0; i < 2; ++i)
      e += 0.5 * w.p.mass[i] * w.p.v[i].squaredNorm() + 0.5 * w.p.inertia[i] * w.p.w[i] * w.p.w[i];
    return e;
  }
  bool touching() const { return (w.p.x[1] - w.p.x[0]).norm() < w.p.r[0] + w.p.r[1]; }
};

TEST(Verification, HeadOnCollisionHasRestitutionOneAndTheContactTimeOfItsSpring) {
  TwoDisks d(0.0, 0.5);
  World& w = d.w;
  w.rebuild_neighbours();
  ASSERT_EQ(w.contacts.size(), 1u);
  const double kn = w.contacts.law[0].kn;
  const double T = std::numbers::pi * std::sqrt(0.5 * d.m / kn);
  w.set_dt(T / 2000.0);
  const double v0 = 0.1;
  w.p.v[0] = Vec2(v0, 0.0);
  w.p.v[1] = Vec2(-v0, 0.0);
  const double e0 = d.energy();
  std::int64_t in_contact = 0;
  bool met = false;
  for (int i = 0; i < 200000 && !(met && !d.touching()); ++i) {
    w.step();
    if (d.touching()) {
      met = true;
      ++in_contact;
    }
  }
  ASSERT_TRUE(met);
  EXPECT_NEAR(in_contact * w.dt(), T, 0.002 * T);
  EXPECT_NEAR((w.p.v[1] - w.p.v[0]).x(), 2 * v0, 0.002 * 2 * v0);  // reversed: restitution 1
  EXPECT_NEAR(d.energy(), e0, 1e-3 * e0);
}

TEST(Verification, ObliqueFrictionlessImpactWithSpinKeepsEnergyMomentumAndSpins) {
  TwoDisks d(0.5 * test::kPairR, 0.0);
  World& w = d.w;
  w.rebuild_neighbours();
  const double kn = w.contacts.law[0].kn;
  w.set_dt(std::numbers::pi * std::sqrt(0.5 * d.m / kn) / 2000.0);
  w.p.v[0] = Vec2(0.1, 0.02);
  w.p.v[1] = Vec2(-0.05, 0.0);
  w.p.w[0] = 30.0;
  w.p.w[1] = -12.0;
  const double e0 = d.energy();
  const Vec2 p0 = d.m * (w.p.v[0] + w.p.v[1]);
  bool met = false;
  for (int i = 0; i < 400000 && !(met && !d.touching()); ++i) {
    w.step();
    met = met || d.touching();
  }
  ASSERT_TRUE(met);
  EXPECT_NEAR(d.energy(), e0, 1e-3 * e0);
  EXPECT_NEAR((d.m * (w.p.v[0] + w.p.v[1]) - p0).norm(), 0.0, 1e-9 * p0.norm());
  EXPECT_DOUBLE_EQ(w.p.w[0], 30.0);  // a frictionless contact puts no moment on a disk
  EXPECT_DOUBLE_EQ(w.p.w[1], -12.0);
  EXPECT_GT(std::fabs(w.p.v[0].y() - 0.02), 1e-4);  // the impact did turn the disks
}

TEST(Verification, SpinningClumpBouncesOffAFrictionlessWallWithItsEnergy) {
  World w = undamped_world(test::test_material(1e12, 1e12));
  w.add_particle(Vec2(0, 0), 0.5e-3, 0);
  w.add_particle(Vec2(0.8e-3, 0.3e-3), 0.4e-3, 0);  // overlapping: one rigid grain
  w.p.clump[0] = w.p.clump[1] = 0;
  w.build_clumps();
  // The grain's mass and inertia are its members' sums: each disk's own m r^2 / 2 plus m d^2 about
  // the grain's centre of mass (parallel axes). The members' overlap is counted twice, as a PFC
  // clump whose mass properties come from its pebbles: the grain is as heavy as its disks.
  const double m0 = w.p.mass[0], m1 = w.p.mass[1];
  EXPECT_NEAR(w.p.inertia[0], 0.5 * m0 * 0.5e-3 * 0.5e-3, 1e-12 * w.p.inertia[0]);
  EXPECT_NEAR(w.p.inertia[1], 0.5 * m1 * 0.4e-3 * 0.4e-3, 1e-12 * w.p.inertia[1]);
  const Vec2 cm = (m0 * w.p.x[0] + m1 * w.p.x[1]) / (m0 + m1);
  const double parallel_axes = w.p.inertia[0] + m0 * (w.p.x[0] - cm).squaredNorm() + w.p.inertia[1] +
                               m1 * (w.p.x[1] - cm).squaredNorm();
  EXPECT_DOUBLE_EQ(w.clumps.mass[0], m0 + m1);
  EXPECT_NEAR(w.clumps.x[0].x(), cm.x(), 1e-15);
  EXPECT_NEAR(w.clumps.x[0].y(), cm.y(), 1e-15);
  EXPECT_NEAR(w.clumps.inertia[0], parallel_axes, 1e-12 * parallel_axes);
  const double kw = 1e10;
  w.add_wall({Vec2(0, -0.5e-3 - 1e-5), Vec2(0, 1), Vec2(0, 0), kw});  // the floor, 10 um below
  w.set_dt(std::numbers::pi * std::sqrt(w.clumps.mass[0] / kw) / 4000.0);
  w.clumps.v[0] = Vec2(0.03, -0.1);
  w.clumps.w[0] = 20.0;
  const auto energy = [&] {
    return 0.5 * w.clumps.mass[0] * w.clumps.v[0].squaredNorm() +
           0.5 * w.clumps.inertia[0] * w.clumps.w[0] * w.clumps.w[0];
  };
  w.step();  // the members take the body's motion
  const double e0 = energy();
  bool met = false, left = false;
  for (int i = 0; i < 400000 && !left; ++i) {
    w.step();
    const bool touching = std::fabs(w.walls[0].force) > 0.0;
    met = met || touching;
    left = met && !touching;
  }
  ASSERT_TRUE(left);
  EXPECT_GT(w.clumps.v[0].y(), 0.0);  // bounced
  EXPECT_NEAR(energy(), e0, 2e-3 * e0);
  EXPECT_DOUBLE_EQ(w.clumps.v[0].x(), 0.03);  // a frictionless floor pushes only upward
}

TEST(Verification, ACurvedJawPushesAlongTheLineToItsCentreAndLoadsAlongItsAxis) {
  // A jaw of radius Rj (deepest point at the origin, opening upward: centre at (0, Rj)) and one
  // disk held inside it, off the axis by the angle phi, reaching past the circle by u: the jaw
  // pushes the disk with kw u toward its centre, and its load along the axis is kw u cos(phi).
  World w = undamped_world(test::test_material(1e12, 1e12));
  const double Rj = 0.03, r = 0.5e-3, u = 1e-7, phi = 0.3, kw = 1e10;
  const Vec2 c(0, Rj), out(std::sin(phi), -std::cos(phi));  // from the centre toward the disk
  w.add_particle(c + (Rj - r + u) * out, r, 0);
  w.p.fixed[0] = 7;
  Wall jaw{Vec2(0, 0), Vec2(0, 1), Vec2(0, 0), kw};
  jaw.radius = Rj;
  w.add_wall(jaw);
  w.set_dt(1e-9);
  w.step();
  const Vec2 f = w.p.f[0];
  EXPECT_NEAR(f.norm(), kw * u, 1e-6 * kw * u);
  EXPECT_NEAR(f.normalized().dot(-out), 1.0, 1e-12);  // toward the centre
  EXPECT_NEAR(w.walls[0].force, kw * u * std::cos(phi), 1e-6 * kw * u);
  EXPECT_NEAR(w.strain_energy(), 0.5 * kw * u * u, 1e-6 * 0.5 * kw * u * u);
  // Inside the circle by the same u: no contact (a flat wall through the deepest point would
  // touch a disk there only if it reached below y = 0).
  w.p.x[0] = c + (Rj - r - u) * out;
  w.invalidate_neighbours();
  w.step();
  EXPECT_EQ(w.p.f[0].norm(), 0.0);
  EXPECT_EQ(w.walls[0].force, 0.0);
}

// The paper's pair stiffness: two touching bonded disks pressed together carry their linear
// contact (series of the two 2 t Ec springs: t Ec) and their parallel bond (kn_bar A = pb_Ec
// lambda t for equal disks) side by side, so the pair's normal stiffness is t (Ec + pb_Ec) at
// lambda = 1; pulled apart, only the bond acts (t pb_Ec).
TEST(Verification, BondedPairInCompressionHasStiffnessEcPlusPbEc) {
  for (const double sign : {1.0, -1.0}) {  // pressed, then pulled
    MaterialSettings m = test::test_material(1e15, 1e15);
    m.Ec = 10e9;
    m.pb_Ec = 25e9;
    World w = test::bonded_pair(m, 0.0);
    SolverSettings st = w.step_settings();
    st.fix_rotation = true;
    w.set_step_settings(st);
    const double delta = 1e-9;  // m closed (or opened) in the one step
    // Both disks held (a held disk keeps the velocity it is given): B moves delta in one step.
    w.p.fixed[0] = w.p.fixed[1] = 7;
    w.p.v[1] = Vec2(-sign * delta / w.dt(), 0.0);
    w.step();
    // The bond counts the step's relative motion; the contact reads the overlap at the start of a
    // step: one more step at rest, and both act on the closed distance.
    w.p.v[1] = Vec2(0.0, 0.0);
    w.step();
    const double f = w.bond_force({BondLaw::Parallel, 0}).force_b.x();  // on B, +x when pushed away
    const double k = sign > 0 ? m.Ec + m.pb_Ec : m.pb_Ec;               // t = 1 m
    EXPECT_NEAR(f, sign * k * delta, 1e-9 * k * delta) << (sign > 0 ? "pressed" : "pulled");
  }
}

// The break test in a World: a bonded pair opened and bent at a constant rate, both disks held,
// gains T / A + |M| R / I = kn_bar (u + R_bar theta) each step; it must break in the step where
// that sum first reaches sigma_c, as a tension crack, and not one step before.
TEST(Verification, BondBreaksWhenTensionAndBendingReachTheTensileStrength) {
  const int n0 = 50;
  const double du = 1e-10, R = test::kPairR;
  const double dtheta = du / R;  // the bending term equals the tension term
  MaterialSettings probe = test::test_material(1e15, 1e15);
  const double kn = probe.pb_Ec / (2 * R);
  const double per_step = kn * (du + R * dtheta);  // Pa
  for (const bool bend : {true, false}) {
    const double sigma_c = (n0 - 0.5) * (bend ? per_step : kn * du);
    World w = test::bonded_pair(test::test_material(sigma_c, 1e15), 0.0);
    w.p.fixed[0] = w.p.fixed[1] = 7;
    w.p.v[1] = Vec2(du / w.dt(), 0.0);
    w.p.w[1] = bend ? dtheta / w.dt() : 0.0;
    for (int i = 1; i < n0; ++i) {
      w.step();
      ASSERT_TRUE(w.bonds.intact[0]) << "broke at step " << i << ", before sigma_c";
    }
    w.step();
    EXPECT_FALSE(w.bonds.intact[0]) << "intact after step " << n0;
    ASSERT_EQ(w.cracks.size(), 1u);
    EXPECT_EQ(w.cracks[0].mode, CrackMode::Tension);
  }
}

// A wave in a chain of bonded disks (spacing l = 2R and a hair, so the contacts stay idle;
// rotations fixed) travels at c = l sqrt(K / m), K = kn_bar A the bond's normal spring: the long
// waves' speed of a discrete chain, 2R sqrt(kn_bar A / m). The first disk is driven at a constant
// small velocity; the front (where a disk first reaches half that velocity) is timed between the
// 100th and the 200th disk.
TEST(Verification, WaveInABondedChainTravelsAtTwoRSqrtKnAOverM) {
  const int n = 300;
  const double R = test::kPairR, l = 2 * R * (1 + 1e-3);
  const MaterialSettings mat = test::test_material(1e15, 1e15);
  World w = undamped_world(mat, true);
  for (int i = 0; i < n; ++i) w.add_particle(Vec2(i * l, 0.0), R, 0);
  ASSERT_EQ(w.install_bonds(0.01, 1), std::size_t(n - 1));
  w.update_dt();
  // From the inputs: K = kn_bar A = pb_Ec / (2R) x 2 lambda R t = pb_Ec (lambda 1, t 1 m), m = rho pi R^2 t.
  const double K = mat.pb_Ec * mat.pb_lambda, m = mat.density * std::numbers::pi * R * R;
  const double c = l * std::sqrt(K / m);
  const double v0 = 1e-3;
  w.p.fixed[0] = 7;
  w.p.v[0] = Vec2(v0, 0.0);
  double t100 = -1, t200 = -1;
  for (int i = 0; i < 20000 && t200 < 0; ++i) {
    w.step();
    if (t100 < 0 && w.p.v[100].x() >= 0.5 * v0) t100 = w.time();
    if (t200 < 0 && w.p.v[200].x() >= 0.5 * v0) t200 = w.time();
  }
  ASSERT_GT(t100, 0.0);
  ASSERT_GT(t200, t100);
  const double speed = 100 * l / (t200 - t100);
  EXPECT_NEAR(speed, c, 0.02 * c);
  std::printf("[ measured ] wave speed %.1f m/s against l sqrt(K / m) = %.1f m/s\n", speed, c);
}

// A cantilever: a straight chain of N + 1 bonded disks, disk 0 clamped, the tip disk moved
// across the chain by delta and held there with its rotation free; damped to rest. The chain is
// a discrete beam of rigid disks and elastic joints: the bond at joint i (contact point l = R +
// gap / 2 past disk i - 1) carries the shear P and the moment P (2 (N - i) + 1) l, so
//   dtheta_i = P (2 (N - i) + 1) l / Kr,   theta_i = sum_{j <= i} dtheta_j,
//   y_i - y_{i-1} - l (theta_i + theta_{i-1}) = P / Ks   (the contact point's shear slip),
// with Kr = kn_bar I and Ks = ks_bar A. The tip's deflection y_N fixes P, and with it the tip's
// rotation theta_N. The gap keeps the pairs' linear contacts out of it (the bonds alone act).
TEST(Verification, CantileverChainBendsAsADiscreteBeamOfItsBonds) {
  const int n = 10;  // joints
  const double R = test::kPairR, gap = 2e-6 * R, l = R + 0.5 * gap;
  MaterialSettings mat = test::test_material(1e15, 1e15);
  World w;
  w.add_material(mat);
  SolverSettings st;
  st.threads = 1;  // damping 0.7: the chain comes to rest
  w.set_step_settings(st);
  for (int i = 0; i <= n; ++i) w.add_particle(Vec2(i * 2.0 * l, 0.0), R, 0);
  ASSERT_EQ(w.install_bonds(0.01, 1), std::size_t(n));
  w.update_dt();
  const ParallelBond& b = w.bonds.law[0];
  const double Kr = b.kn * b.inertia, Ks = b.ks * b.area;
  // Closed form per unit tip force.
  std::vector<double> theta(n + 1, 0.0), y(n + 1, 0.0);
  for (int i = 1; i <= n; ++i) {
    theta[i] = theta[i - 1] + (2.0 * (n - i) + 1.0) * l / Kr;
    y[i] = y[i - 1] + l * (theta[i] + theta[i - 1]) + 1.0 / Ks;
  }
  const double delta = 1e-6 * R;
  const double P = delta / y[n], theta_tip = P * theta[n];
  w.p.fixed[0] = 7;
  w.p.fixed[n] = 3;  // tip: x and y prescribed, rotation free
  const int ramp = 2000;
  w.p.v[n] = Vec2(0.0, delta / (ramp * w.dt()));
  w.run(ramp);
  w.p.v[n] = Vec2(0.0, 0.0);
  w.run(200000);
  ASSERT_NEAR(w.p.x[n].y(), delta, 1e-9 * delta);
  const double force = -w.bond_force({BondLaw::Parallel, n - 1}).force_b.y();  // the tip pulls back
  EXPECT_NEAR(force, P, 1e-3 * P);
  EXPECT_NEAR(w.p.rot[n], theta_tip, 1e-3 * std::fabs(theta_tip));
  std::printf("[ measured ] tip force %.6g N/m against %.6g, tip rotation %.6g against %.6g rad\n", force, P,
              w.p.rot[n], theta_tip);
}

// The blow-up guard (World::set_blowup_guard, on by default): the step in which a state stops
// being a number, or a particle's displacement since the neighbour build passes half the skin by
// half the smallest radius (it moved at least half that radius in the step), throws AssemblyBlewUp.
// Detection delay, counted from the first step that is wrong, on the oscillator above (a 1 mm
// disk, amplitude 4e-10 m at the start): a NaN is caught in the step that makes it; a time step
// twice the stability limit, where the motion grows 14-fold a step, within 10 steps.
TEST(Guard, ANotANumberIsCaughtInTheStepThatMakesIt) {
  Oscillator o(0.0);
  o.w.p.v[1] = Vec2(1e-3, 0.0);
  for (int i = 0; i < 20; ++i) o.w.step();
  o.w.p.v[1] = Vec2(std::nan(""), 0.0);
  EXPECT_THROW(o.w.step(), AssemblyBlewUp);
}

TEST(Guard, AParticleThatJumpsHalfItsRadiusInOneStepIsCaught) {
  Oscillator o(0.0);
  o.w.bonds.intact[0] = 0;  // B free, moving away from A: its velocity is its step
  for (int i = 0; i < 20; ++i) o.w.step();
  // A quarter of the radius in one step passes; 0.7 of it is caught (the guard's bound is half the
  // radius beyond half the skin, 0.1 radius here: a jump of 0.5 to 0.6 radius, whatever came before).
  o.w.p.v[1] = Vec2(0.25 * test::kPairR / o.w.dt(), 0.0);
  EXPECT_NO_THROW(o.w.step());
  o.w.p.v[1] = Vec2(0.7 * test::kPairR / o.w.dt(), 0.0);
  EXPECT_THROW(o.w.step(), AssemblyBlewUp);
}

TEST(Guard, ATimeStepTwiceTheStabilityLimitIsCaughtWithinTenSteps) {
  for (const double f : {2.0, 1.5}) {
    Oscillator o(0.0);
    o.w.p.v[1] = Vec2(1e-3, 0.0);
    for (int i = 0; i < 20; ++i) o.w.step();
    o.w.set_dt(f * 2.0 / o.omega);
    int steps = 0;
    try {
      for (; steps < 1000; ++steps) o.w.step();
    } catch (const AssemblyBlewUp& e) {
      EXPECT_NE(std::string(e.what()).find("stability limit"), std::string::npos) << e.what();
    }
    ++steps;  // the step that threw
    EXPECT_LE(steps, f == 2.0 ? 10 : 15) << f << " x the limit";
    std::printf("[ measured ] time step %.1f x the stability limit: caught at the %d-th step\n", f, steps);
  }
}

TEST(Guard, OffItLetsTheStepGoOn) {
  Oscillator o(0.0);
  o.w.set_blowup_guard(false);
  o.w.p.v[1] = Vec2(0.6 * test::kPairR / o.w.dt(), 0.0);
  EXPECT_NO_THROW(o.w.step());
}

}  // namespace
}  // namespace bpm2d
