// The smooth-joint law (core/smooth_joint.h) on one pair, in closed form: it acts along the
// plane's normal, not the centre line; it breaks at its strengths; unbonded, it slides along the
// plane with Coulomb friction and no dilation.
#include <gtest/gtest.h>

#include <cmath>

#include "core/smooth_joint.h"

namespace bpm2d {
namespace {

// A on the origin, B to its right; the plane's normal at 30 degrees from the centre line.
struct Pair {
  ParallelBond b = make_parallel_bond(0.5e-3, 0.5e-3, 10e9, 2.0, 1.0, 5e6, 8e6);
  Vec2 nj{std::cos(0.5235987755982988), std::sin(0.5235987755982988)};
  PairKinematics k = pair_kinematics(Vec2(0, 0), Vec2(1e-3, 0), 0.5e-3, 0.5e-3, Vec2(0, 0), Vec2(0, 0), 0, 0, 1e-7);
};

TEST(SmoothJoint, ActsAlongThePlaneNormalNotTheCentreLine) {
  Pair p;
  ParallelBondState s;
  BondBreak broke;
  // B pushed 0.1 um into A along the plane's normal: compression kn A U along +n_j on B.
  const double u = 1e-7;
  const PairForce f = smooth_joint(p.b, 0.5, s, true, p.nj, -u * p.nj, p.k, broke);
  const double fn = p.b.kn * p.b.area * u;
  EXPECT_EQ(broke, BondBreak::None);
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
  BondBreak broke = BondBreak::None;
  const double step = 1e-9;
  int steps = 0;
  while (broke == BondBreak::None && steps < 100000) {
    smooth_joint(p.b, 0.5, s, true, p.nj, step * p.nj, p.k, broke);
    ++steps;
  }
  EXPECT_EQ(broke, BondBreak::Tension);
  const double opening = steps * step;  // sigma_c = kn U
  EXPECT_NEAR(p.b.kn * opening, p.b.sigma_c, p.b.kn * step * 1.01);
  // Broken and open: no force.
  EXPECT_EQ(s.fn, 0.0);
}

TEST(SmoothJoint, UnbondedSlidesWithCoulombFrictionAndNoDilation) {
  Pair p;
  ParallelBondState s;
  BondBreak broke;
  const double mu = 0.4, u = 2e-7;
  smooth_joint(p.b, mu, s, false, p.nj, -u * p.nj, p.k, broke);  // closed by u
  PairForce f;
  for (int i = 0; i < 200; ++i) f = smooth_joint(p.b, mu, s, false, p.nj, 1e-8 * perp(p.nj), p.k, broke);
  const double fn = p.b.kn * p.b.area * u;
  EXPECT_NEAR(f.force_b.dot(p.nj), fn, 1e-9 * fn);  // no dilation: sliding leaves U_n
  EXPECT_NEAR(std::fabs(f.force_b.dot(perp(p.nj))), mu * fn, 1e-9 * fn);
  EXPECT_LT(f.force_b.dot(perp(p.nj)), 0.0);  // opposes the slip
}

}  // namespace
}  // namespace bpm2d
