// Clumps (rigid grains), their growth, joint planes and the pair-property rules.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>

#include "core/clump_growth.h"
#include "core/genesis.h"
#include "core/joint_planes.h"
#include "core/pair_properties.h"
#include "test_support.h"

namespace bpm2d {
namespace {

MaterialSettings mat(double E) {
  MaterialSettings m;
  m.Ec = E;
  m.pb_Ec = E;
  return m;
}

World clump_pair() {
  World w;
  w.add_material(mat(10e9));
  SolverSettings st;
  st.damping = 0.0;
  st.threads = 1;
  w.set_step_settings(st);
  w.add_particle(Vec2(0, 0), 0.5e-3, 0);
  w.add_particle(Vec2(0.8e-3, 0.3e-3), 0.4e-3, 0);  // overlapping the first: a rigid grain
  w.p.clump[0] = w.p.clump[1] = 7;
  w.build_clumps();
  w.set_dt(1e-7);  // nothing touches: no critical step to derive
  return w;
}

TEST(Clump, MassPropertiesFollowTheMembers) {
  World w = clump_pair();
  ASSERT_EQ(w.clumps.size(), 1u);
  EXPECT_EQ(w.p.clump[0], 0);  // renumbered from 7
  const double m0 = w.p.mass[0], m1 = w.p.mass[1];
  EXPECT_DOUBLE_EQ(w.clumps.mass[0], m0 + m1);
  const Vec2 c = (m0 * w.p.x[0] + m1 * w.p.x[1]) / (m0 + m1);
  EXPECT_NEAR((w.clumps.x[0] - c).norm(), 0.0, 1e-15);
  const double I =
      w.p.inertia[0] + w.p.inertia[1] + m0 * (w.p.x[0] - c).squaredNorm() + m1 * (w.p.x[1] - c).squaredNorm();
  EXPECT_NEAR(w.clumps.inertia[0], I, 1e-12 * I);
  EXPECT_EQ(w.contacts.size() + w.bonds.size(), 0u);
  w.run(1);
  EXPECT_EQ(w.contacts.size(), 0u) << "members of one clump must form no contact";
}

TEST(Clump, WallForceAcceleratesAndSpinsTheBodyAsNewtonSays) {
  World w = clump_pair();
  // A wall pressing member 1 from the right by 1 micron: F = kn delta along -x, off the centroid.
  const double kn = 1e9, delta = 1e-6;
  const Vec2 x1 = w.p.x[1];
  w.add_wall({Vec2(x1.x() + w.p.r[1] - delta, 0), Vec2(-1, 0), Vec2(0, 0), kn});
  const Vec2 c = w.clumps.x[0];
  const double dt = w.dt();
  w.step();
  const Vec2 F(-kn * delta, 0);
  const double M = cross(x1 - c, F);
  EXPECT_NEAR(w.clumps.v[0].x(), F.x() / w.clumps.mass[0] * dt,
              1e-9 * std::fabs(F.x() / w.clumps.mass[0] * dt));
  EXPECT_NEAR(w.clumps.w[0], M / w.clumps.inertia[0] * dt, 1e-9 * std::fabs(M / w.clumps.inertia[0] * dt));
  // Members follow the body rigidly: v_j = v + w x r_j.
  const Vec2 r1 = w.p.x[1] - w.clumps.x[0];
  EXPECT_NEAR((w.p.v[1] - (w.clumps.v[0] + w.clumps.w[0] * perp(r1))).norm(), 0.0, 1e-12 * w.p.v[1].norm());
}

TEST(Clump, FreeSpinKeepsShapeAndEnergy) {
  World w = clump_pair();
  w.clumps.w[0] = 50.0;  // rad/s
  w.clumps.v[0] = Vec2(0.01, -0.02);
  w.step();
  const double d0 = (w.p.x[1] - w.p.x[0]).norm();
  const double e0 = 0.5 * w.clumps.mass[0] * w.clumps.v[0].squaredNorm() +
                    0.5 * w.clumps.inertia[0] * w.clumps.w[0] * w.clumps.w[0];
  w.run(20000);
  EXPECT_NEAR((w.p.x[1] - w.p.x[0]).norm(), d0, 1e-12 * d0);
  const double e1 = 0.5 * w.clumps.mass[0] * w.clumps.v[0].squaredNorm() +
                    0.5 * w.clumps.inertia[0] * w.clumps.w[0] * w.clumps.w[0];
  EXPECT_NEAR(e1, e0, 1e-12 * e0);
  EXPECT_NEAR(w.clumps.q[0].norm(), 1.0, 1e-12);
}

TEST(PairRules, KindsAndTheSeriesInterface) {
  PairRules r;
  r.materials = {mat(8.45e9), mat(47.88e9)};
  r.joints.enabled = true;
  PairEnds mica{0.3e-3, 0.3e-3, 0, 0, -1, -1, 2, 2};
  EXPECT_EQ(r.kind(mica), ContactKind::Matrix);
  PairEnds across = mica;
  across.layer_b = 3;
  EXPECT_EQ(r.kind(across), ContactKind::Joint);
  PairEnds interface { 0.3e-3, 0.4e-3, 0, 1, -1, 5, 2, 3 };
  EXPECT_EQ(r.kind(interface), ContactKind::ClumpInterface);  // joints divide unclumped only
  r.joints.unclumped_only = false;
  EXPECT_EQ(r.kind(interface), ContactKind::Joint);
  r.joints.unclumped_only = true;
  Random rng(1);
  const ParallelBond b = r.bond(interface, rng);
  EXPECT_NEAR(b.kn, 1.0 / (0.3e-3 / 8.45e9 + 0.4e-3 / 47.88e9), 1e-6 * b.kn);
  EXPECT_LT(b.kn, 47.88e9 / 0.7e-3);  // softer than quartz, stiffer than mica
  EXPECT_GT(b.kn, 8.45e9 / 0.7e-3);
  // Weaker strength rule: the mica's mean strength (std 8 MPa default around 30 MPa here).
  MaterialSettings strong = mat(47.88e9);
  strong.pb_tensile = {60e6, 0};
  r.materials[1] = strong;
  r.materials[0].pb_tensile = {20e6, 0};
  EXPECT_DOUBLE_EQ(r.bond(interface, rng).sigma_c, 20e6);
  r.clumps.interface_strength = InterfaceRule::Clump;
  EXPECT_DOUBLE_EQ(r.bond(interface, rng).sigma_c, 60e6);
  // The interface scale acts on clump-matrix bonds only, after the rule.
  r.clumps.interface_strength_scale = 0.5;
  EXPECT_DOUBLE_EQ(r.bond(interface, rng).sigma_c, 30e6);
  PairEnds mica_pair{0.3e-3, 0.3e-3, 0, 0, -1, -1, 2, 2};
  EXPECT_DOUBLE_EQ(r.bond(mica_pair, rng).sigma_c, 20e6);
  r.clumps.interface_strength_scale = 1.0;
}

using test::small_box;

// Bond strengths with a lower cut: every draw lies above it, and the sample mean is the closed-form
// mean of the truncated normal, mu + sigma phi(a) / (1 - Phi(a)) with a = (cut - mu) / sigma.
TEST(PairRules, StrengthCutGivesTheTruncatedNormal) {
  PairRules r;
  MaterialSettings m = mat(8.45e9);
  m.pb_tensile = {27e6, 9e6, 20e6};
  r.materials = {m, m};
  const PairEnds mica{0.3e-3, 0.3e-3, 0, 0, -1, -1, 0, 0};
  Random rng(7);
  const int n = 200000;
  double sum = 0.0, lowest = 1e30;
  for (int i = 0; i < n; ++i) {
    const double s = r.bond(mica, rng).sigma_c;
    sum += s;
    lowest = std::min(lowest, s);
  }
  EXPECT_GT(lowest, 20e6);
  const double a = (20e6 - 27e6) / 9e6;
  const double phi = std::exp(-0.5 * a * a) / std::sqrt(2.0 * std::numbers::pi);
  const double tail = 0.5 * std::erfc(a / std::sqrt(2.0));  // 1 - Phi(a)
  const double expected = 27e6 + 9e6 * phi / tail;          // 30.38 MPa
  EXPECT_NEAR(sum / n, expected, 0.03e6);                   // standard error 0.014 MPa
  // Without the cut, the same draws keep their weak tail.
  r.materials[0].pb_tensile.min = 0.0;
  double below = 0;
  for (int i = 0; i < 10000; ++i) below += r.bond(mica, rng).sigma_c <= 20e6;
  EXPECT_GT(below, 1500);  // Phi(-0.78) = 22 % below 20 MPa
}

/// Mica matrix and quartz clumps of Table 5's moduli and grain size, clumps half the solid area.
PairRules half_clumped() {
  PairRules r;
  r.materials = {mat(8.45e9), mat(47.88e9)};
  r.clumps.content = 0.5;
  r.clumps.radius = 0.64e-3;
  r.clumps.radius_spread = 0.32e-3;
  return r;
}

TEST(ClumpGenesis, ContentReachedNoBondInsideAClumpDeterministic) {
  const PairRules r = half_clumped();
  SolverSettings st;
  World w;
  const GenesisReport rep = generate_specimen(w, small_box(), r, st, WallSettings{}, 5);
  EXPECT_NEAR(rep.clumped_fraction, 0.5, 0.05);
  EXPECT_GT(rep.clumps, 10u);
  std::size_t multi = 0;
  for (std::size_t c = 0; c < w.clumps.size(); ++c)
    if (w.clumps.offset[c + 1] - w.clumps.offset[c] > 1) ++multi;
  EXPECT_GT(multi, 0u) << "some clumps must hold several particles";
  for (std::size_t k = 0; k < w.bonds.size(); ++k) {
    const auto a = w.bonds.a[k], b = w.bonds.b[k];
    EXPECT_FALSE(w.p.clump[a] >= 0 && w.p.clump[a] == w.p.clump[b]);
    EXPECT_EQ(w.p.material[a] != w.p.material[b] || w.p.clump[a] >= 0,
              w.bonds.kind[k] == ContactKind::ClumpInterface);
  }
  World again;
  const GenesisReport rep2 = generate_specimen(again, small_box(), r, st, WallSettings{}, 5);
  EXPECT_EQ(rep2.clumps, rep.clumps);
  EXPECT_EQ(again.p.x, w.p.x);
}

TEST(JointPlanes, LayersCountThePlanesBelowAlongTheNormal) {
  PairRules r;
  r.materials = {mat(8.45e9)};
  r.joints.enabled = true;
  r.joints.dip_deg = 0.0;
  r.joints.spacing = 2e-3;
  r.joints.spacing_spread = 0.2e-3;
  World w;
  const GenesisReport rep = generate_specimen(w, small_box(), r, SolverSettings{}, WallSettings{}, 2);
  // 16 mm tall box, planes 1.8-2.2 mm apart: 7 or 8 planes.
  EXPECT_GE(rep.joint_planes, 7u);
  EXPECT_LE(rep.joint_planes, 9u);
  std::size_t joint_bonds = 0;
  for (std::size_t k = 0; k < w.bonds.size(); ++k) {
    const auto a = w.bonds.a[k], b = w.bonds.b[k];
    if (w.bonds.kind[k] == ContactKind::Joint) ++joint_bonds;
    EXPECT_EQ(w.p.layer[a] != w.p.layer[b], w.bonds.kind[k] == ContactKind::Joint);
  }
  EXPECT_GT(joint_bonds, 20u);
}

TEST(JointPlanes, DipAndSpacingOnAGrid) {
  World w;
  w.add_material(mat(1e9));
  for (int j = 0; j < 20; ++j)
    for (int i = 0; i < 20; ++i) w.add_particle(Vec2(i * 1e-3, j * 1e-3), 0.4e-3, 0);
  JointSettings js;
  js.enabled = true;
  js.spacing = 3e-3;
  js.spacing_spread = 0.0;
  for (double dip : {0.0, 90.0, 30.0}) {
    js.dip_deg = dip;
    Random rng(3);
    assign_joint_layers(w, js, rng);
    ASSERT_GE(w.joint_planes.size(), 5u);
    const Vec2 n = w.joint_planes[0].normal;
    EXPECT_NEAR(n.x(), -std::sin(dip * M_PI / 180), 1e-12);
    EXPECT_NEAR(n.y(), std::cos(dip * M_PI / 180), 1e-12);
    for (std::size_t k = 1; k < w.joint_planes.size(); ++k)
      EXPECT_NEAR(w.joint_planes[k].offset - w.joint_planes[k - 1].offset, 3e-3, 1e-12);
    for (std::size_t i = 0; i < w.p.size(); ++i) {
      const double s = n.dot(w.p.x[i]);
      const double first = w.joint_planes[0].offset;
      const auto expected = static_cast<std::int32_t>(s > first ? std::floor((s - first) / 3e-3) + 1 : 0);
      EXPECT_EQ(w.p.layer[i], expected) << "dip " << dip << " particle " << i;
    }
  }
}

}  // namespace
}  // namespace bpm2d

namespace bpm2d {
namespace {

/// The clump pair with a free particle bonded to member 1 on its right.
World clump_with_free_neighbour(bool body_scaling) {
  World w = clump_pair();
  w.add_particle(Vec2(1.6e-3, 0.3e-3), 0.4e-3, 0);  // touches member 1
  w.install_bonds(0.01, 3);
  SolverSettings st = w.step_settings();
  st.body_scaling = body_scaling;
  w.set_step_settings(st);
  return w;
}

TEST(BodyScaling, OffLeavesEveryBodyItsOwnInertia) {
  World w = clump_with_free_neighbour(false);
  ASSERT_EQ(w.bonds.size(), 1u);
  w.update_dt();
  for (double s : w.p.scale_t) EXPECT_EQ(s, 1.0);
  for (double s : w.clumps.scale_r) EXPECT_EQ(s, 1.0);
  EXPECT_DOUBLE_EQ(w.dt(), w.step_settings().dt_safety * w.critical_dt());
}

TEST(BodyScaling, EveryBodyReachesTheFreeParticlesStep) {
  World w = clump_with_free_neighbour(true);
  const double dt_unscaled = [] {
    World u = clump_with_free_neighbour(false);
    return u.critical_dt();
  }();
  w.update_dt();
  // The free particle's translational step: m / (kn + ks of its bond and contact).
  const ParallelBond& pb = w.bonds.law[0];
  const LinearContact& lc = w.bonds.contact[0];
  const double k = (pb.kn + pb.ks) * pb.area + lc.kn + lc.ks;
  const double ref = std::sqrt(w.p.mass[2] / k);
  EXPECT_EQ(w.p.scale_t[2], 1.0) << "the reference body keeps its mass";
  EXPECT_GT(w.clumps.scale_r[0], 1.0) << "the clump's rotation limited the unscaled step";
  EXPECT_LT(dt_unscaled, ref);
  EXPECT_NEAR(w.critical_dt(), ref, 1e-12 * ref);
  EXPECT_NEAR(w.dt(), w.step_settings().dt_safety * ref, 1e-12 * ref);
  // The scaled body obeys M = (s I) dw/dt: the free particle moving up drags member 1 through the
  // bond, off the centroid; one step's spin change of the clump is M dt / (s I).
  w.p.v[2] = Vec2(0.0, 0.01);
  const std::vector<Vec2> x_before = w.p.x;
  const Vec2 xc = w.clumps.x[0];
  const double w0 = w.clumps.w[0];
  w.run(1);
  double moment = 0.0;
  for (int j : {0, 1}) moment += w.p.moment[j] + cross(x_before[j] - xc, w.p.f[j]);
  ASSERT_GT(std::fabs(moment), 0.0);
  const double expect = w0 + moment / (w.clumps.inertia[0] * w.clumps.scale_r[0]) * w.dt();
  EXPECT_NEAR(w.clumps.w[0], expect, 1e-12 * std::fabs(expect));
  EXPECT_GT(std::fabs(w.clumps.w[0] - (w0 + moment / w.clumps.inertia[0] * w.dt())), 1e-3 * std::fabs(expect))
      << "unscaled inertia would give another spin";
}

TEST(Equilibrium, AClumpCountsAsOneBodyInTheUnbalancedForceRatio) {
  // A grain whose two members are pushed equally and oppositely is at rest: the ratio counts it
  // as one body (PFC), the member-by-member count sees two unbalanced particles.
  World w = clump_with_free_neighbour(false);
  w.rebuild_neighbours();
  w.set_bond_force({BondLaw::Parallel, 0}, {Vec2(3.0, 4.0), 0.0, 0.0});  // the one bond: 5 N/m
  w.p.f[0] = Vec2(1.0, 0.0);
  w.p.f[1] = Vec2(-1.0, 0.0);
  w.p.f[2] = Vec2(0.0, 0.0);
  EXPECT_EQ(w.unbalanced_force_ratio(EquilibriumMeasure::Bodies), 0.0);
  EXPECT_DOUBLE_EQ(w.unbalanced_force_ratio(EquilibriumMeasure::Particles), (2.0 / 3.0) / 5.0);
  // An unbalanced grain: its net force, once, over two bodies.
  w.p.f[1] = Vec2(0.0, 0.5);
  EXPECT_DOUBLE_EQ(w.unbalanced_force_ratio(EquilibriumMeasure::Bodies), (std::sqrt(1.25) / 2.0) / 5.0);
}

TEST(Equilibrium, WithoutClumpsBothMeasuresAreTheSameNumber) {
  World w;
  const GenesisReport rep = generate_specimen(w, small_box(), mat(10e9), SolverSettings{}, WallSettings{}, 3);
  ASSERT_GT(rep.particles, 100u);
  w.run(10);
  EXPECT_EQ(w.unbalanced_force_ratio(EquilibriumMeasure::Bodies),
            w.unbalanced_force_ratio(EquilibriumMeasure::Particles));
}

TEST(Equilibrium, AClumpedSpecimenRelaxesToRestBeforeTheStepCap) {
  // Counted member by member, a clumped specimen never looks balanced (a member carries its
  // share of the grain's contact forces): the relaxation after bonding ran to its 20,000-step
  // cap. Counted by body, it stops once the specimen is at rest.
  const PairRules r = half_clumped();
  SpecimenSettings g = small_box();
  World bodies;
  const GenesisReport by_body = generate_specimen(bodies, g, r, SolverSettings{}, WallSettings{}, 5);
  g.equilibrium = EquilibriumMeasure::Particles;
  World particles;
  const GenesisReport by_particle = generate_specimen(particles, g, r, SolverSettings{}, WallSettings{}, 5);
  ASSERT_GT(by_body.clumps, 10u);
  EXPECT_EQ(by_particle.steps_relaxation, 20000);
  EXPECT_LT(by_body.steps_relaxation, 20000);
  // The stages before the clumps are built are the same.
  EXPECT_EQ(by_body.steps_expansion, by_particle.steps_expansion);
  EXPECT_EQ(by_body.steps_isotropic, by_particle.steps_isotropic);
}

TEST(Equilibrium, RelaxingWithBodyScalingReachesRestInFewerStepsOnTheSamePacking) {
  // The clumps' rotation sets the unscaled step; with per-body density scaling the relaxation
  // after bonding reaches the same equilibrium ratio in fewer steps, on the same packing and bonds.
  const PairRules r = half_clumped();
  SpecimenSettings g = small_box();
  World plain;
  const GenesisReport a = generate_specimen(plain, g, r, SolverSettings{}, WallSettings{}, 5);
  g.relax_with_body_scaling = true;
  World scaled;
  const GenesisReport b = generate_specimen(scaled, g, r, SolverSettings{}, WallSettings{}, 5);
  ASSERT_GT(a.clumps, 10u);
  EXPECT_LT(b.steps_relaxation, a.steps_relaxation);
  EXPECT_EQ(b.steps_expansion, a.steps_expansion);
  EXPECT_EQ(b.steps_isotropic, a.steps_isotropic);
  EXPECT_EQ(b.bonds, a.bonds);
  EXPECT_EQ(b.clumps, a.clumps);
  EXPECT_LT(scaled.unbalanced_force_ratio(), 1e-3);
  // Genesis hands the test the solver's own scaling (off here): every factor is 1 again once the
  // test sets its step.
  scaled.update_dt();
  for (const double s : scaled.clumps.scale_r) EXPECT_EQ(s, 1.0);
}

}  // namespace
}  // namespace bpm2d
