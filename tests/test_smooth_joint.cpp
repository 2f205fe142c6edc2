// The smooth-joint law (core/smooth_joint.h) on one pair, in closed form: it acts along the
// plane's normal, not the centre line; it breaks at its strengths; unbonded, it slides along the
// plane with Coulomb friction and no dilation. In a World: an undamped pair conserves its energy,
// and an unbonded pair that has slid apart carries no force.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/smooth_joint.h"
#include "core/world.h"

namespace bpm2d {
namespace {

// A on the origin, B to its right; the plane's normal at 30 degrees from the centre line.
struct Pair {
  ParallelBond b = make_parallel_bond(0.5e-3, 0.5e-3, 10e9, 2.0, 1.0, 5e6, 8e6);
  Vec2 nj{std::cos(0.5235987755982988), std::sin(0.5235987755982988)};
  // Touching with a 1 um overlap: an unbonded joint acts only while the disks touch.
  PairKinematics k =
      pair_kinematics(Vec2(0, 0), Vec2(0.999e-3, 0), 0.5e-3, 0.5e-3, Vec2(0, 0), Vec2(0, 0), 0, 0, 1e-7);
};

TEST(SmoothJoint, ActsAlongThePlaneNormalNotTheCentreLine) {
  Pair p;
  ParallelBondState s;
  CrackMode broke;
  // B pushed 0.1 um into A along the plane's normal: compression kn A U along +n_j on B.
  const double u = 1e-7;
  const PairForce f = smooth_joint(p.b, 0.5, s, true, p.nj, -u * p.nj, p.k, broke);
  const double fn = p.b.kn * p.b.area * u;
  EXPECT_EQ(broke, CrackMode::None);
  EXPECT_NEAR(f.force_b.x(), fn * p.nj.x(), 1e-9 * fn);
  EXPECT_NEAR(f.force_b.y(), fn * p.nj.y(), 1e-9 * fn);
  EXPECT_NEAR(s.m, u, 1e-18);
  // A motion along the plane only shears it: F_s = -ks A du, along t_j.
  ParallelBondState s2;
  const PairForce g = smooth_joint(p.b, 0.5, s2, true, p.nj, u * perp(p.nj), p.k, broke);
  EXPECT_NEAR(g.force_b.dot(perp(p.nj)), -p.b.ks * p.b.area * u, 1e-9 * p.b.ks * p.b.area * u);
  EXPECT_NEAR(g.force_b.dot(p.nj), 0.0, 1e-12);
}

TEST(SmoothJoint, BreaksInTensionAtItsStrength) {
  Pair p;
  ParallelBondState s;
  CrackMode broke = CrackMode::None;
  const double step = 1e-9;
  int steps = 0;
  while (broke == CrackMode::None && steps < 100000) {
    smooth_joint(p.b, 0.5, s, true, p.nj, step * p.nj, p.k, broke);
    ++steps;
  }
  EXPECT_EQ(broke, CrackMode::Tension);
  const double opening = steps * step;  // sigma_c = kn U
  EXPECT_NEAR(p.b.kn * opening, p.b.sigma_c, p.b.kn * step * 1.01);
  // Broken and open: no force.
  EXPECT_EQ(s.fn, 0.0);
}

TEST(SmoothJoint, UnbondedSlidesWithCoulombFrictionAndNoDilation) {
  Pair p;
  ParallelBondState s;
  CrackMode broke;
  const double mu = 0.4, u = 2e-7;
  smooth_joint(p.b, mu, s, false, p.nj, -u * p.nj, p.k, broke);  // closed by u
  PairForce f;
  for (int i = 0; i < 200; ++i) f = smooth_joint(p.b, mu, s, false, p.nj, 1e-8 * perp(p.nj), p.k, broke);
  const double fn = p.b.kn * p.b.area * u;
  EXPECT_NEAR(f.force_b.dot(p.nj), fn, 1e-9 * fn);  // no dilation: sliding leaves U_n
  EXPECT_NEAR(std::fabs(f.force_b.dot(perp(p.nj))), mu * fn, 1e-9 * fn);
  EXPECT_LT(f.force_b.dot(perp(p.nj)), 0.0);  // opposes the slip
}

/// Two disks of radius R in a World, A on the origin and B touching it along x, on either side of a
/// joint plane whose normal is 30 degrees from the centre line, joined by a smooth joint.
struct JointWorld {
  static constexpr double R = 0.5e-3;
  World w;
  explicit JointWorld(bool bonded) {
    MaterialSettings m;
    w.add_material(m);
    w.rules.joint = m;
    w.rules.joints.enabled = true;
    w.rules.joints.smooth = true;
    SolverSettings st;
    st.damping = 0.0;
    st.threads = 1;
    st.dt_safety = 0.05;
    w.set_step_settings(st);
    w.add_particle(Vec2(0, 0), R, 0);
    w.add_particle(Vec2(2 * R - 1e-6, 0), R, 0);  // touching, 1 um overlap
    w.p.layer[0] = 0;
    w.p.layer[1] = 1;
    const double a = 0.5235987755982988;
    w.joint_planes.push_back({Vec2(std::cos(a), std::sin(a)), std::cos(a) * R});
    w.install_bonds(0.01, 1);
    if (!bonded) w.smooth_joints.intact.assign(w.smooth_joints.size(), 0);
    w.update_dt();
  }
  double energy() const { return w.kinetic_energy() + w.strain_energy(); }
};

TEST(SmoothJoint, UndampedPairConservesEnergyOverTenOscillations) {
  JointWorld j(true);
  World& w = j.w;
  ASSERT_EQ(w.smooth_joints.size(), 1u);
  ASSERT_EQ(w.bonds.size(), 0u);
  // B set moving obliquely and A spinning: the joint's force acts off the centres, so rotation
  // and translation exchange energy through its moments.
  w.p.v[1] = Vec2(2e-3, 1e-3);
  w.p.w[0] = 3.0;
  const double e0 = j.energy();
  ASSERT_GT(e0, 0.0);
  // Period of the normal mode: two masses m on a spring kn A (reduced mass m / 2).
  const ParallelBond& b = w.smooth_joints.law[0];
  const double period = 2.0 * 3.14159265358979 * std::sqrt(0.5 * w.p.mass[0] / (b.kn * b.area));
  const auto steps = static_cast<int>(10.0 * period / w.dt());
  double worst = 0.0;
  for (int i = 0; i < steps; ++i) {
    w.step();
    worst = std::max(worst, std::fabs(j.energy() / e0 - 1.0));
  }
  ASSERT_EQ(w.intact_bond_count(), 1u) << "the test wants an elastic joint";
  // The readout's own error (kinetic energy from half-step velocities) is first order in dt:
  // 1.2, 0.61, 0.30 and 0.15 % at dt_safety 0.1, 0.05, 0.025 and 0.0125, so nothing drifts. With
  // the centres' translation in place of the contact point's motion it was 136 %.
  EXPECT_LT(worst, 0.01);
}

TEST(SmoothJoint, UnbondedPairSlidApartCarriesNoForce) {
  JointWorld j(false);
  World& w = j.w;
  ASSERT_EQ(w.smooth_joints.size(), 1u);
  // Closed along the plane's normal by 0.1 um, then B slid 3 R along the plane at constant speed
  // (A held): the joint's displacements come from the velocities.
  const Vec2 nj = w.joint_planes[0].normal;
  const Vec2 tj = perp(nj);
  w.p.v[1] = -(1e-7 / w.dt()) * nj;
  w.step();
  ASSERT_GT(w.smooth_joints.contact_fn[0], 0.0);
  const int steps = 2000;
  for (int i = 0; i < steps; ++i) {
    w.p.v[0].setZero();
    w.p.w[0] = w.p.w[1] = 0.0;
    w.p.v[1] = (3.0 * JointWorld::R / (steps * w.dt())) * tj;
    w.step();
  }
  ASSERT_GT((w.p.x[1] - w.p.x[0]).norm(), 2.0 * JointWorld::R) << "the disks should have parted";
  EXPECT_EQ(w.smooth_joints.contact_fn[0], 0.0);
  EXPECT_EQ(w.smooth_joints.state[0].fs, 0.0);
  EXPECT_EQ(w.bond_force({BondLaw::Smooth, 0}).force_b.norm(), 0.0);
}

TEST(SmoothJoint, ABlockSlidesDownAnInclinedJointAtGTimesSinMinusMuCos) {
  // The block: B, its rotation held; the incline: the joint plane, at 30 degrees to the centre
  // line, carried by A. A World has no body force, so gravity is the frame's: A (fixed) is
  // accelerated by -g, and B, which only the joint pushes, falls relative to it by g (the joint
  // sees relative motion only; undamped, so the frame adds nothing). g presses B onto the plane
  // along -n_j with g cos(theta) and drives it along +t_j with g sin(theta), theta = 30 degrees:
  // sliding with Coulomb friction, B's acceleration along the plane relative to A is
  // g (sin theta - mu cos theta).
  JointWorld j(false);
  World& w = j.w;
  ASSERT_EQ(w.smooth_joints.size(), 1u);
  const double mu = 0.2, theta = 0.5235987755982988, g = 1e6;  // m/s^2: a slide of R/2 in ~3,000 steps
  w.smooth_joints.contact[0].mu = mu;
  const Vec2 nj = w.joint_planes[0].normal, tj = perp(nj);
  ASSERT_LT(tj.x(), 0.0);  // the slide first brings the centres closer: they stay touching throughout
  const Vec2 gravity = -g * std::cos(theta) * nj + g * std::sin(theta) * tj;
  // Start at rest on the plane, its overlap already the one that carries the block's weight.
  const double m = w.p.mass[1];
  const ParallelBond& b = w.smooth_joints.law[0];
  w.smooth_joints.state[0].m = m * g * std::cos(theta) / (b.kn * b.area);
  w.p.fixed[0] = 7;
  w.p.fixed[1] = 4;
  w.invalidate_neighbours();
  const Vec2 d0 = w.p.x[1] - w.p.x[0];
  double t = 0.0;
  Vec2 va(0.0, 0.0);  // A's velocity at the half step, as the leapfrog keeps a body's
  // The acceleration from the relative velocity along the plane between a slide of R/8 and one of
  // R/2: the shear spring first takes up its elastic slip (the block accelerates at g sin(theta)
  // until friction is mobilized), and that start is left out.
  double t1 = -1.0, v1 = 0.0;
  while ((w.p.x[1] - w.p.x[0] - d0).dot(tj) < 0.5 * JointWorld::R) {
    if (t1 < 0.0 && (w.p.x[1] - w.p.x[0] - d0).dot(tj) >= 0.125 * JointWorld::R) {
      t1 = t;
      v1 = (w.p.v[1] - va).dot(tj);
    }
    w.p.v[0] = va;  // what this step's kinematics read
    w.step();       // a fixed A moved by va dt; the leapfrog moves it by the next half step's velocity
    va -= gravity * w.dt();
    w.p.x[0] += (va - w.p.v[0]) * w.dt();
    t += w.dt();
    ASSERT_LT(t, 1e-3) << "the block does not slide";
  }
  const Vec2 d = w.p.x[1] - w.p.x[0] - d0;
  const double a = ((w.p.v[1] - va).dot(tj) - v1) / (t - t1);
  const double expected = g * (std::sin(theta) - mu * std::cos(theta));
  std::printf("acceleration along the plane %.6g m/s^2, closed form %.6g (%.3g %% off), %lld steps\n", a,
              expected, 100.0 * (a / expected - 1.0), static_cast<long long>(w.step_count()));
  EXPECT_NEAR(a / expected, 1.0, 1e-6);  // steady sliding: exact but for rounding
  // No dilation: it neither sinks into the plane nor leaves it.
  EXPECT_LT(std::fabs(d.dot(nj)), 1e-3 * d.dot(tj));
  EXPECT_GT(w.smooth_joints.contact_fn[0], 0.0);
}

}  // namespace
}  // namespace bpm2d
