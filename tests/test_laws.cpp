// Closed-form checks of the pair laws, each on one pair alone (the single-pair entry points).
#include <gtest/gtest.h>

#include <cmath>

#include "core/linear_contact.h"
#include "core/parallel_bond.h"

namespace bpm2d {
namespace {

TEST(LinearContact, NormalForceIsSeriesStiffnessTimesOverlap) {
  const double Ec_a = 16.9e9, Ec_b = 47.88e9;  // biotite against quartz (Tables 2 and 3)
  const double kn_a = 2.0 * Ec_a, kn_b = 2.0 * Ec_b;
  LinearContact c{series_stiffness(kn_a, kn_b), 1.0, 0.5};
  const double ra = 0.5e-3, rb = 0.7e-3, overlap = 2e-6;
  const Vec2 xa(0, 0), xb(ra + rb - overlap, 0);
  const PairKinematics k = pair_kinematics(xa, xb, ra, rb, Vec2(0, 0), Vec2(0, 0), 0, 0, 1e-7);
  double fs = 0.0, fn = 0.0;
  const PairForce f = linear_contact(c, fs, k, fn);
  const double expected = kn_a * kn_b / (kn_a + kn_b) * overlap;
  EXPECT_NEAR(fn, expected, 1e-12 * expected);
  EXPECT_NEAR(f.force_b.x(), expected, 1e-12 * expected);  // pushes B away from A
  // The soft-stiff pair is softer than the stiff particle and stiffer than the soft one.
  EXPECT_LT(c.kn, kn_b);
  EXPECT_GT(c.kn, 0.5 * kn_a);
}

TEST(LinearContact, NoForceWithoutOverlapAndShearResets) {
  LinearContact c{1e10, 4e9, 0.5};
  const PairKinematics k =
      pair_kinematics(Vec2(0, 0), Vec2(2.1e-3, 0), 1e-3, 1e-3, Vec2(0, 0), Vec2(0, 1), 0, 0, 1e-6);
  double fs = 7.0, fn = 1.0;
  const PairForce f = linear_contact(c, fs, k, fn);
  EXPECT_EQ(f.force_b.norm(), 0.0);
  EXPECT_EQ(fs, 0.0);
  EXPECT_EQ(fn, 0.0);
}

TEST(LinearContact, CoulombLimitsShearForce) {
  LinearContact c{1e10, 4e9, 0.3};
  const double overlap = 1e-6;
  double fs = 0.0, fn = 0.0;
  for (int i = 0; i < 100; ++i) {
    const PairKinematics k = pair_kinematics(Vec2(0, 0), Vec2(2e-3 - overlap, 0), 1e-3, 1e-3,
                                             Vec2(0, 0), Vec2(0, 1e-2), 0, 0, 1e-6);
    linear_contact(c, fs, k, fn);
  }
  EXPECT_NEAR(std::fabs(fs), 0.3 * 1e10 * overlap, 1e-9);
  EXPECT_LT(fs, 0.0);  // opposes B's upward motion
}

TEST(ParallelBond, GeometryFollowsPaperEquations) {
  const ParallelBond b = make_parallel_bond(0.4e-3, 0.6e-3, 16.9e9, 2.5, 1.0, 30e6, 30e6);
  EXPECT_DOUBLE_EQ(b.radius, 0.4e-3);
  EXPECT_DOUBLE_EQ(b.area, 0.8e-3);
  EXPECT_NEAR(b.inertia, std::pow(0.8e-3, 3) / 12.0, 1e-24);
  EXPECT_NEAR(b.kn, 16.9e9 / 1.0e-3, 1.0);
  EXPECT_NEAR(b.ks, b.kn / 2.5, 1.0);
}

TEST(ParallelBond, SigmaFormulaCombinesTensionAndBending) {
  const ParallelBond b = make_parallel_bond(0.5e-3, 0.5e-3, 10e9, 2.5, 1.0, 1e9, 1e9);
  ParallelBondState s{100.0, 0.0, 0.01};
  EXPECT_NEAR(bond_sigma_max(b, s), 100.0 / b.area + 0.01 * b.radius / b.inertia, 1e-6);
  s = {-100.0, 30.0, 0.0};
  EXPECT_NEAR(bond_tau_max(b, s), 30.0 / b.area, 1e-9);
}

}  // namespace
}  // namespace bpm2d
