// Whole-World checks against closed-form answers: bond breaking in tension, shear and bending,
// energy conservation and the oscillation period of an undamped bonded pair, the critical time step,
// and friction against a wall (sliding deceleration, rolling momentum).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/neighbor_grid.h"
#include "core/world.h"
#include "test_support.h"

namespace bpm2d {
namespace {

constexpr double kR = test::kPairR;
using test::bonded_pair;
using test::test_material;

/// Moves B (and rotates A, B) at the given velocities until the bond breaks; returns B's
/// displacement and the relative rotation at the break.
struct BreakResult {
  Vec2 displacement;
  double rotation = 0.0;
  CrackMode mode = CrackMode::Tension;
  bool broke = false;
};
BreakResult drive_until_break(World& w, const Vec2& vb, double wa, double wb) {
  w.p.fixed[0] = 7;
  w.p.fixed[1] = 7;
  const Vec2 x0 = w.p.x[1];
  for (int i = 0; i < 2'000'000 && w.cracks.empty(); ++i) {
    w.p.v[0].setZero();
    w.p.v[1] = vb;
    w.p.w[0] = wa;
    w.p.w[1] = wb;
    w.step();
  }
  BreakResult r;
  r.broke = !w.cracks.empty();
  // With the velocity prescribed before each step, the law's increments and the positions both
  // advance by v dt a step, so the bond's stretch at the break is the displacement so far.
  r.displacement = w.p.x[1] - x0;
  r.rotation = w.p.rot[1] - w.p.rot[0];
  if (r.broke) r.mode = w.cracks.front().mode;
  return r;
}

TEST(ParallelBondBreak, TensionAtTensileStrength) {
  const double sigma_c = 20e6;
  World w = bonded_pair(test_material(sigma_c, 1e12));
  const double kn_bar = 10e9 / (2 * kR);
  const double expected = sigma_c / kn_bar;  // fn/A = kn_bar * stretch
  const BreakResult r = drive_until_break(w, Vec2(expected / (5000 * w.dt()), 0), 0, 0);
  ASSERT_TRUE(r.broke);
  EXPECT_EQ(r.mode, CrackMode::Tension);
  EXPECT_NEAR(r.displacement.x(), expected, 0.01 * expected);
}

TEST(ParallelBondBreak, ShearAtShearStrength) {
  const double tau_c = 15e6;
  World w = bonded_pair(test_material(1e12, tau_c));
  const double ks_bar = 10e9 / (2 * kR) / 2.5;
  const double expected = tau_c / ks_bar;  // |V|/A = ks_bar * slip
  const BreakResult r = drive_until_break(w, Vec2(0, expected / (5000 * w.dt())), 0, 0);
  ASSERT_TRUE(r.broke);
  EXPECT_EQ(r.mode, CrackMode::Shear);
  EXPECT_NEAR(r.displacement.y(), expected, 0.01 * expected);
}

TEST(ParallelBondBreak, BendingAtMomentTermStrength) {
  // Opposite rotations of equal disks give no slip at the contact point: pure bending, so the bond
  // breaks when |M| R_bar / I = sigma_c with M = kn_bar I dtheta, i.e. dtheta = sigma_c / (kn_bar R).
  const double sigma_c = 25e6;
  World w = bonded_pair(test_material(sigma_c, 1e12));
  const double kn_bar = 10e9 / (2 * kR);
  const double expected = sigma_c / (kn_bar * kR);
  const double omega = expected / (2 * 5000 * w.dt());
  const BreakResult r = drive_until_break(w, Vec2(0, 0), -omega, omega);
  ASSERT_TRUE(r.broke);
  EXPECT_EQ(r.mode, CrackMode::Tension);
  EXPECT_NEAR(std::fabs(r.rotation), expected, 0.01 * expected);
}

/// Leapfrog's conserved energy for a linear system: 1/2 m v(n-1/2).v(n+1/2) + strain energy(x(n)).
double leapfrog_energy(const World& w, const std::vector<Vec2>& v_before,
                       const std::vector<double>& w_before) {
  double e = w.strain_energy();
  for (std::size_t i = 0; i < w.p.size(); ++i)
    e += 0.5 * w.p.mass[i] * v_before[i].dot(w.p.v[i]) + 0.5 * w.p.inertia[i] * w_before[i] * w.p.w[i];
  return e;
}

TEST(Dynamics, UndampedBondedPairConservesEnergyAndHasAnalyticPeriod) {
  // Bond installed across a small gap so the disks never touch: the bond alone acts (linear).
  const double gap = 2e-6;
  World w = bonded_pair(test_material(1e12, 1e12), gap);
  w.set_dt(0.05 * w.critical_dt());  // small enough that leapfrog's period error is < 0.02 %
  w.p.v[1] = Vec2(0.5e-2, 0.0);      // amplitude well below the gap
  w.p.w[1] = 2.0;                    // and some bending
  const double d0 = 2 * kR + gap;
  const int steps = 100000;
  std::vector<double> energy(steps);
  std::vector<double> crossings;
  double prev = 0.0;
  for (int i = 0; i < steps; ++i) {
    const std::vector<Vec2> vb = w.p.v;
    const std::vector<double> wb = w.p.w;
    w.step();
    energy[i] = leapfrog_energy(w, vb, wb);
    const double s = (w.p.x[1] - w.p.x[0]).norm() - d0;
    if (i > 0 && prev < 0.0 && s >= 0.0) crossings.push_back(w.time() - w.dt() * s / (s - prev));
    prev = s;
  }
  ASSERT_LT(w.p.x[1].x() - w.p.x[0].x(), d0 + gap);  // never touched in compression either
  double first = 0.0, last = 0.0;
  for (int i = 0; i < 1000; ++i) {
    first += energy[i];
    last += energy[steps - 1000 + i];
  }
  EXPECT_NEAR(last / first, 1.0, 1e-6);

  ASSERT_GE(crossings.size(), 10u);
  const double period = (crossings.back() - crossings.front()) / (crossings.size() - 1);
  const double mass = w.p.mass[0];
  const double k = 10e9 / (2 * kR) * (2 * kR);  // kn_bar * A
  const double analytic = 2 * std::numbers::pi * std::sqrt(0.5 * mass / k);
  EXPECT_NEAR(period / analytic, 1.0, 0.01);
}

TEST(Dynamics, CriticalTimeStepGrowsWhenStiffnessFalls) {
  auto dt_for = [](double Ec) {
    MaterialSettings m = test_material(1e9, 1e9);
    m.Ec = Ec;
    m.pb_Ec = Ec;
    World w;
    w.add_material(m);
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 4; ++i) w.add_particle(Vec2(2 * kR * i, 2 * kR * j), kR, 0);
    w.install_bonds(0.01, 1);
    return w.critical_dt();
  };
  const double stiff = dt_for(20e9), soft = dt_for(5e9);
  EXPECT_GT(soft, stiff);
  EXPECT_NEAR(soft / stiff, 2.0, 1e-9);  // dt ~ 1/sqrt(k)
}

TEST(Dynamics, DampingRemovesKineticEnergy) {
  World w = bonded_pair(test_material(1e12, 1e12), 1e-6);
  SolverSettings st;
  st.damping = 0.7;
  st.threads = 1;
  w.set_step_settings(st);
  w.p.v[1] = Vec2(1e-2, 0);
  const double e0 = w.kinetic_energy();
  w.run(2000);
  EXPECT_LT(w.kinetic_energy(), 1e-6 * e0);
}

/// One disk pressed delta into a floor (normal +y) with friction mu; y held so that fn = kn delta
/// stays fixed, undamped.
World disk_on_floor(double mu, bool fix_rotation) {
  World w;
  SolverSettings st;
  st.damping = 0.0;
  st.threads = 1;
  w.add_material(test_material(1e9, 1e9));
  w.set_step_settings(st);
  w.add_particle(Vec2(0, kR - 1e-9), kR, 0);
  Wall floor{Vec2(0, 0), Vec2(0, 1), Vec2(0, 0), 1e8};
  floor.ks = 4e7;
  floor.mu = mu;
  w.add_wall(floor);
  w.p.fixed[0] = fix_rotation ? 2 | 4 : 2;
  w.update_dt();
  return w;
}

TEST(WallFriction, SlidingDiskDeceleratesAtMuFnOverM) {
  const double mu = 0.4, fn = 1e8 * 1e-9;
  World w = disk_on_floor(mu, true);
  w.p.v[0] = Vec2(0.05, 0);
  // The shear spring saturates after a slip of mu fn / ks (1 nm here, within the first step).
  for (int i = 0; i < 20; ++i) w.step();
  const double dt = w.dt(), v1 = w.p.v[0].x();
  const int steps = 300;
  for (int i = 0; i < steps; ++i) w.step();
  ASSERT_GT(w.p.v[0].x(), 0.0) << "still sliding";
  EXPECT_NEAR((w.p.v[0].x() - v1) / (steps * dt), -mu * fn / w.p.mass[0], 1e-9 * mu * fn / w.p.mass[0]);
  EXPECT_DOUBLE_EQ(w.p.w[0], 0.0);
}

TEST(WallFriction, FrictionlessWallLeavesTheTangentialMotion) {
  World w = disk_on_floor(0.0, false);
  w.p.v[0] = Vec2(0.05, 0);
  w.run(2000);
  EXPECT_DOUBLE_EQ(w.p.v[0].x(), 0.05);
  EXPECT_DOUBLE_EQ(w.p.w[0], 0.0);
}

TEST(WallFriction, RollingKeepsAngularMomentumAboutTheContactAndNeverExceedsMuFn) {
  // Friction acts at the contact point, so m r v + I w is conserved (the moment is -r fs, the
  // force fs): a disk thrown sliding ends rolling at v = v0 / (1 + I / (m r^2)) = 2/3 v0.
  const double mu = 0.3, fn = 1e8 * 1e-9, v0 = 0.05;
  World w = disk_on_floor(mu, false);
  w.p.v[0] = Vec2(v0, 0);
  const double m = w.p.mass[0], I = w.p.inertia[0];
  const double L0 = m * kR * v0;
  double vmin = v0;
  for (int i = 0; i < 20000; ++i) {
    const double v_before = w.p.v[0].x();
    w.step();
    const double force = (w.p.v[0].x() - v_before) * m / w.dt();
    ASSERT_LE(std::fabs(force), mu * fn * (1 + 1e-9));
    ASSERT_NEAR(m * kR * w.p.v[0].x() - I * w.p.w[0], L0, 1e-9 * L0) << "step " << i;
    vmin = std::min(vmin, w.p.v[0].x());
  }
  // Rolling: the spring oscillates about stick, so the velocity swings about 2/3 v0; the slip
  // stage ends at 2/3 v0 and the elastic swing about it is small.
  EXPECT_NEAR(I / (m * kR * kR), 0.5, 1e-12);
  EXPECT_LT(vmin, (2.0 / 3.0) * v0 * 1.01);
  EXPECT_GT(vmin, (2.0 / 3.0) * v0 * 0.9);
}

/// Two disks, `plain` and the same world `renumbered` with its numbering reversed, stepped side
/// by side: a renumbering is a relabelling, so each disk must move exactly as in the plain run.
void expect_reversed_numbering_changes_nothing(World& plain, World& renumbered, int steps) {
  renumbered.permute({1, 0});
  for (int i = 0; i < steps; ++i) {
    plain.step();
    renumbered.step();
  }
  for (int k = 0; k < 2; ++k) {
    const int from = 1 - k;
    EXPECT_EQ(renumbered.p.x[k], plain.p.x[from]) << "disk " << from;
    EXPECT_EQ(renumbered.p.v[k], plain.p.v[from]) << "disk " << from;
    EXPECT_EQ(renumbered.p.w[k], plain.p.w[from]) << "disk " << from;
  }
}

TEST(ContactFriction, ARenumberingKeepsAnUnbondedContactsShearForce) {
  // Two unbonded disks pressed together along x (held there) and sheared along y below the
  // friction limit: the stored shear force is elastic, so dropping it would change the motion.
  // Reversing the numbering flips the pair (n -> -n, t -> -t); each disk must still move exactly
  // as in the run that was not renumbered.
  const auto make = [] {
    World w;
    SolverSettings st;
    st.damping = 0.0;
    st.threads = 1;
    MaterialSettings m = test_material(1e6, 1e6);
    m.mu = 0.5;
    w.add_material(m);
    w.set_step_settings(st);
    w.add_particle(Vec2(0, 0), kR, 0);
    w.add_particle(Vec2(2 * kR - 1e-7, 0), kR, 0);
    w.p.fixed[0] = 1;
    w.p.fixed[1] = 1;
    w.p.v[1] = Vec2(0, 1e-4);
    w.update_dt();
    for (int i = 0; i < 50; ++i) w.step();
    return w;
  };
  World plain = make(), renumbered = make();
  ASSERT_EQ(plain.contacts.size(), 1u);
  ASSERT_NE(plain.contacts.fs[0], 0.0);
  ASSERT_LT(std::fabs(plain.contacts.fs[0]), 0.5 * plain.contacts.fn[0]) << "elastic, below the limit";
  expect_reversed_numbering_changes_nothing(plain, renumbered, 200);
}

TEST(WallFriction, ARenumberingCarriesEachDisksWallShearForceWithIt) {
  // Two disks far apart on one frictional floor, pressed in by different depths and pushed at
  // different speeds, so their stored wall shear forces differ. Renumbering them (reversed) is a
  // relabelling: every disk must then move exactly as in the run that was not renumbered.
  const auto make = [] {
    World w = disk_on_floor(0.4, false);
    w.add_particle(Vec2(20 * kR, kR - 3e-9), kR, 0);
    w.p.fixed[1] = 2;
    w.p.v[0] = Vec2(0.05, 0);
    w.p.v[1] = Vec2(-1e-4, 0);
    w.update_dt();
    for (int i = 0; i < 50; ++i) w.step();
    return w;
  };
  World plain = make(), renumbered = make();
  expect_reversed_numbering_changes_nothing(plain, renumbered, 200);
  ASSERT_NE(plain.p.v[0].x(), plain.p.v[1].x()) << "the two disks' motions differ";
}

}  // namespace
}  // namespace bpm2d

namespace bpm2d {
namespace {

TEST(NeighborGrid, ABlownUpAssemblyIsAnErrorNotAnAllocation) {
  NeighborGrid g;
  std::vector<std::int32_t> a, b;
  const std::vector<double> r = {1e-3, 1e-3, 1e-3};
  std::vector<Vec2> x = {Vec2(0, 0), Vec2(2e-3, 0), Vec2(4e-3, 0)};
  EXPECT_NO_THROW(g.find_pairs(x, r, 1e-3, 2e-4, a, b));
  EXPECT_EQ(a.size(), 2u);
  x[2] = Vec2(std::numeric_limits<double>::quiet_NaN(), 0.0);
  EXPECT_THROW(g.find_pairs(x, r, 1e-3, 2e-4, a, b), std::runtime_error);
  x[2] = Vec2(50.0, 50.0);  // 50 m away with 2.2 mm cells: over 1e8 cells
  EXPECT_THROW(g.find_pairs(x, r, 1e-3, 2e-4, a, b), std::runtime_error);
}

TEST(NeighborGrid, TheSamePairsInTheSameOrderOnAnyThreadCount) {
  // A jittered 40 x 40 lattice: the ranges searched at once join into the serial list exactly.
  std::vector<Vec2> x;
  std::vector<double> r;
  for (int j = 0; j < 40; ++j)
    for (int i = 0; i < 40; ++i) {
      const double jitter = 1e-4 * std::sin(12.9898 * i + 78.233 * j);
      x.emplace_back(1.8e-3 * i + jitter, 1.8e-3 * j - jitter);
      r.push_back(1e-3 * (0.8 + 0.2 * std::cos(3.1 * i + 1.7 * j)));
    }
  NeighborGrid g;
  std::vector<std::int32_t> a1, b1;
  g.find_pairs(x, r, 1e-3, 2e-4, a1, b1, 1);
  ASSERT_GT(a1.size(), 1500u);
  for (int threads : {2, 3, 7}) {
    std::vector<std::int32_t> a, b;
    g.find_pairs(x, r, 1e-3, 2e-4, a, b, threads);
    EXPECT_EQ(a, a1) << threads << " threads";
    EXPECT_EQ(b, b1) << threads << " threads";
  }
}

TEST(NeighborGrid, EveryPairWithinReachOnceInOrderAsAllPairsFindThem) {
  // Disks at random places in random order (as in genesis before the spatial sort), radii in a
  // 1:2 range, some overlapping: the grid's pairs against every pair tested with the same
  // expression, with and without the vector lanes, on 1, 2 and 3 threads.
  std::uint64_t state = 12345;
  const auto uniform = [&] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 11) * 0x1.0p-53;
  };
  const int n = 1500;
  const double rmax = 1e-3, skin = 0.2 * rmax;
  std::vector<Vec2> x;
  std::vector<double> r;
  for (int i = 0; i < n; ++i) {
    x.emplace_back(0.06 * uniform(), 0.03 * uniform());
    r.push_back(rmax * (0.5 + 0.5 * uniform()));
  }
  std::vector<std::int32_t> want_a, want_b;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const double dx = x[j].x() - x[i].x(), dy = x[j].y() - x[i].y();
      const double reach = r[i] + skin + r[j];
      if (dx * dx + dy * dy < reach * reach) {
        want_a.push_back(i);
        want_b.push_back(j);
      }
    }
  ASSERT_GT(want_a.size(), 1000u);
  for (const bool lanes : {true, false})
    for (const int threads : {1, 2, 3}) {
      NeighborGrid g;
      g.set_vector_search(lanes);
      std::vector<std::int32_t> a, b;
      g.find_pairs(x, r, rmax, skin, a, b, threads);
      EXPECT_EQ(a, want_a) << threads << " threads, lanes " << lanes;
      EXPECT_EQ(b, want_b) << threads << " threads, lanes " << lanes;
    }
}

}  // namespace
}  // namespace bpm2d
