// Closed-form checks of the pair laws, each on one pair alone (the single-pair entry points).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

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
    const PairKinematics k = pair_kinematics(Vec2(0, 0), Vec2(2e-3 - overlap, 0), 1e-3, 1e-3, Vec2(0, 0),
                                             Vec2(0, 1e-2), 0, 0, 1e-6);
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

// A bond pulled apart along its axis in small steps (no shear, no rotation); returns fn after each.
std::vector<double> pull(const ParallelBond& b, ParallelBondState& s, double du, int steps, CrackMode& broke,
                         int& broke_at) {
  PairKinematics k;
  k.la = k.lb = 0.5e-3;
  k.dun = du;
  std::vector<double> fn;
  broke_at = -1;
  for (int i = 0; i < steps; ++i) {
    parallel_bond(b, s, k, broke);
    fn.push_back(s.fn);
    if (broke != CrackMode::None) {
      broke_at = i;
      break;
    }
  }
  return fn;
}

TEST(ParallelBond, SofteningFollowsTheBilinearLawInTension) {
  // zeta = 3: the force rises to sigma_c A at u_c = sigma_c / kn and falls linearly to zero at
  // 4 u_c, where the bond breaks in tension.
  ParallelBond b = make_parallel_bond(0.5e-3, 0.5e-3, 10e9, 2.5, 1.0, 20e6, 1e9);
  b.softening = 3.0;
  const double uc = b.sigma_c / b.kn;
  const double fmax = b.sigma_c * b.area;
  const int n_per_uc = 1000;
  ParallelBondState s;
  CrackMode broke = CrackMode::None;
  int broke_at = -1;
  const std::vector<double> fn = pull(b, s, uc / n_per_uc, 10 * n_per_uc, broke, broke_at);
  ASSERT_EQ(broke, CrackMode::Tension);
  EXPECT_NEAR(broke_at + 1, 4 * n_per_uc, 1);
  for (int i : {n_per_uc / 2, 2 * n_per_uc, 3 * n_per_uc, 3 * n_per_uc + n_per_uc / 2}) {
    const double u = (i + 1) * uc / n_per_uc;
    const double expected = u <= uc ? fmax * u / uc : fmax * (1.0 - (u - uc) / (3.0 * uc));
    EXPECT_NEAR(fn[static_cast<std::size_t>(i)], expected, 1e-9 * fmax) << "step " << i;
  }
  // The work of separation is the triangle's area, sigma_c A (1 + zeta) u_c / 2.
  double work = 0.0;
  for (double f : fn) work += f * uc / n_per_uc;
  EXPECT_NEAR(work, 0.5 * fmax * 4.0 * uc, 2e-3 * fmax * uc);
}

TEST(ParallelBond, SofteningBondUnloadsElasticallyAndReloadsToItsLoweredStrength) {
  ParallelBond b = make_parallel_bond(0.5e-3, 0.5e-3, 10e9, 2.5, 1.0, 20e6, 1e9);
  b.softening = 4.0;
  const double uc = b.sigma_c / b.kn;
  const double fmax = b.sigma_c * b.area;
  ParallelBondState s;
  CrackMode broke = CrackMode::None;
  int at = -1;
  pull(b, s, uc / 1000, 3000, broke, at);  // to 3 u_c: damage 2 u_c of 4 u_c, strength halved
  ASSERT_EQ(broke, CrackMode::None);
  EXPECT_NEAR(s.damage, 2.0 * uc, 1e-12 * uc);
  EXPECT_NEAR(s.fn, 0.5 * fmax, 1e-9 * fmax);
  pull(b, s, -uc / 1000, 1000, broke, at);  // back by u_c at the elastic slope kn A
  EXPECT_NEAR(s.fn, 0.5 * fmax - b.kn * b.area * uc, 1e-9 * fmax);
  EXPECT_NEAR(s.damage, 2.0 * uc, 1e-12 * uc);  // no new damage on unloading
  pull(b, s, uc / 1000, 1200, broke, at);       // reloads elastically, then softens on from 0.5 fmax
  EXPECT_LT(s.fn, 0.5 * fmax);
  EXPECT_GT(s.damage, 2.0 * uc);
}

TEST(ParallelBond, SofteningBondLosesShearStrengthWithItsDamage) {
  // Damage half of delta_s: a shear load at 60 % of tau_c breaks the bond in shear.
  ParallelBond b = make_parallel_bond(0.5e-3, 0.5e-3, 10e9, 2.5, 1.0, 20e6, 20e6);
  b.softening = 2.0;
  ParallelBondState s;
  s.damage = 0.5 * bond_softening_opening(b);
  s.fs = 0.6 * b.tau_c * b.area;
  PairKinematics k;
  CrackMode broke = CrackMode::None;
  parallel_bond(b, s, k, broke);
  EXPECT_EQ(broke, CrackMode::Shear);
  ParallelBond brittle = b;
  brittle.softening = 0.0;
  ParallelBondState s2;
  s2.fs = 0.6 * b.tau_c * b.area;
  parallel_bond(brittle, s2, k, broke);
  EXPECT_EQ(broke, CrackMode::None);
}

TEST(ParallelBond, SofteningBondUnderBendingKeepsItsAxialCompression) {
  // Axial compression with a bending moment above the strength: only the moment is cut back.
  ParallelBond b = make_parallel_bond(0.5e-3, 0.5e-3, 10e9, 2.5, 1.0, 20e6, 1e9);
  b.softening = 5.0;
  ParallelBondState s;
  s.fn = -0.5 * b.sigma_c * b.area;
  s.m = 1.2 * (b.sigma_c - s.fn / b.area) * b.inertia / b.radius;
  PairKinematics k;
  CrackMode broke = CrackMode::None;
  parallel_bond(b, s, k, broke);
  ASSERT_EQ(broke, CrackMode::None);
  EXPECT_DOUBLE_EQ(s.fn, -0.5 * b.sigma_c * b.area);
  const double strength = b.sigma_c * (1.0 - s.damage / bond_softening_opening(b));
  EXPECT_NEAR(bond_sigma_max(b, s), strength, 1e-9 * b.sigma_c);
  EXPECT_GT(s.damage, 0.0);
  EXPECT_GT(s.m, 0.0);
}

TEST(ParallelBond, ZeroSofteningIsTheBrittleBond) {
  ParallelBond b = make_parallel_bond(0.5e-3, 0.5e-3, 10e9, 2.5, 1.0, 20e6, 1e9);
  const double uc = b.sigma_c / b.kn;
  ParallelBondState s;
  CrackMode broke = CrackMode::None;
  int at = -1;
  pull(b, s, uc / 1000, 2000, broke, at);
  EXPECT_EQ(broke, CrackMode::Tension);
  EXPECT_NEAR(at + 1, 1000, 1);
}

}  // namespace
}  // namespace bpm2d
