// The ESyS-Particle mapping (lab/esys_mapping.h) on specimens small enough to know every answer:
// each group's values are its bonds' own closed forms, tags and contact laws follow the materials
// and the joint bands, a clump's members are joined by unbreakable bonds, the time step is the
// smallest sqrt(m / sum k). No ESyS needed (the runs are in test_scaleout).
#include <gtest/gtest.h>

#include <cmath>

#include "core/parallel_bond.h"
#include "lab/esys_mapping.h"

namespace bpm2d {
namespace {

MaterialSettings material(double E, double tensile_std) {
  MaterialSettings m;
  m.Ec = E;
  m.pb_Ec = E;
  m.pb_tensile = StrengthSettings{30e6, tensile_std, 0.0};
  m.pb_shear = StrengthSettings{40e6, tensile_std, 0.0};
  return m;
}

/// Three touching disks in a row, radii 0.5, 0.4 and 0.3 mm: two bonds of different radii.
World row_of_three() {
  World w;
  w.add_material(material(10e9, 3e6));
  w.add_particle(Vec2(0, 0), 0.5e-3, 0);
  w.add_particle(Vec2(0.9e-3, 0), 0.4e-3, 0);
  w.add_particle(Vec2(1.6e-3, 0), 0.3e-3, 0);
  w.install_bonds(0.01, 5);
  return w;
}

TEST(EsysMapping, EachBondInItsOwnGroupCarriesItsClosedForms) {
  const World w = row_of_three();
  ASSERT_EQ(w.bonds.size(), 2u);
  const EsysMapping m = map_to_esys(w, EsysMapOptions{2, 2, 2});
  ASSERT_EQ(m.bond_a.size(), 2u);
  EXPECT_NE(m.bond_tag[0], m.bond_tag[1]);
  for (std::size_t k = 0; k < 2; ++k) {
    const ParallelBond& pb = w.bonds.law[k];
    const EsysBondGroup& g = m.groups[static_cast<std::size_t>(m.bond_tag[k])];
    EXPECT_EQ(g.bonds, 1u);
    EXPECT_EQ(g.kind, "matrix");
    EXPECT_DOUBLE_EQ(g.kr, pb.kn * pb.area);
    EXPECT_DOUBLE_EQ(g.ks, pb.ks * pb.area);
    EXPECT_DOUBLE_EQ(g.kb, pb.kn * pb.inertia);
    EXPECT_DOUBLE_EQ(g.fn_max, pb.sigma_c * pb.area);
    EXPECT_DOUBLE_EQ(g.fs_max, pb.tau_c * pb.area);
    EXPECT_DOUBLE_EQ(g.mb_max, pb.sigma_c * pb.inertia / pb.radius);
    EXPECT_GT(g.mt_max, 1e29);  // torsion never breaks a 2D bond
  }
  EXPECT_NEAR(m.kr_rms, 0.0, 1e-15);
  // The disks touch: no gap for ESyS's rest length r1 + r2 to undo.
  EXPECT_LT(m.gap_over_radius_max, 1e-12);
  // The time step: each disk alone, translating against its bonds' and contacts' normal springs
  // (the middle disk carries both bonds and both contacts) and turning against its bonds' bending
  // springs plus r^2 times their and the contacts' shear springs, with ESyS's sphere inertia 2/5 m r^2.
  const EsysBondGroup& g0 = m.groups[static_cast<std::size_t>(m.bond_tag[0])];
  const EsysBondGroup& g1 = m.groups[static_cast<std::size_t>(m.bond_tag[1])];
  const EsysContactGroup& c = m.contacts.at(0);
  const double k[3] = {g0.kr + c.kn, g0.kr + g1.kr + 2.0 * c.kn, g1.kr + c.kn};
  const double ks[3] = {g0.ks + c.ks, g0.ks + g1.ks + 2.0 * c.ks, g1.ks + c.ks};
  const double kb[3] = {g0.kb, g0.kb + g1.kb, g1.kb};
  double bound = 1e300, translation = 1e300;
  for (std::size_t i = 0; i < 3; ++i) {
    const double r = w.p.r[i], mass = w.p.mass[i];
    translation = std::min(translation, std::sqrt(mass / k[i]));
    bound =
        std::min({bound, std::sqrt(mass / k[i]), std::sqrt(0.4 * mass * r * r / (kb[i] + r * r * ks[i]))});
  }
  EXPECT_NEAR(m.dt, 0.8 * bound, 1e-12 * bound);
  // Here the turning binds: the translational bound alone would be above ESyS's limit.
  EXPECT_LT(bound, translation);
}

TEST(EsysMapping, OneGroupHoldsTheMeanOfItsBondsAndSaysHowFarItIs) {
  const World w = row_of_three();
  const EsysMapping m = map_to_esys(w, EsysMapOptions{1, 1, 1});
  ASSERT_EQ(m.bond_tag[0], m.bond_tag[1]);
  const EsysBondGroup& g = m.groups[static_cast<std::size_t>(m.bond_tag[0])];
  const double kr0 = w.bonds.law[0].kn * w.bonds.law[0].area, kr1 = w.bonds.law[1].kn * w.bonds.law[1].area;
  EXPECT_DOUBLE_EQ(g.kr, 0.5 * (kr0 + kr1));
  // rms of (mean - own) over the mean: |kr0 - kr1| / 2 over the mean.
  EXPECT_NEAR(m.kr_rms, 0.5 * std::fabs(kr0 - kr1) / (0.5 * (kr0 + kr1)), 1e-12);
}

TEST(EsysMapping, JointBandsTagTheParticlesAndAContactAcrossAPlaneTakesItsLaw) {
  World w = row_of_three();
  w.joint_planes.push_back(JointPlane{Vec2(1, 0), 0.45e-3});
  w.joint_planes.push_back(JointPlane{Vec2(1, 0), 1.25e-3});
  w.p.layer = {0, 1, 2};
  const EsysMapping m = map_to_esys(w);
  EXPECT_EQ(m.particle_tag, (std::vector<int>{0, 2, 0}));
  // Tags 0 and 2 present: three unordered pairs, the (0, 2) law the bonded pairs' own contact.
  ASSERT_EQ(m.contacts.size(), 3u);
  int across = 0;
  for (const EsysContactGroup& c : m.contacts) {
    if (c.tag1 != 0 || c.tag2 != 2) continue;
    EXPECT_DOUBLE_EQ(c.kn, w.bonds.contact[0].kn);
    ++across;
  }
  EXPECT_EQ(across, 1);
  EXPECT_EQ(m.contact_mismatches, 0u);
}

TEST(EsysMapping, AClumpsMembersAreJoinedByUnbreakableBondsOfItsMaterial) {
  World w;
  w.add_material(material(10e9, 0.0));
  MaterialSettings quartz = material(50e9, 0.0);
  quartz.pb_kn_ks = 0.6;
  w.add_material(quartz);
  w.add_particle(Vec2(0, 0), 0.5e-3, 1);
  w.add_particle(Vec2(0.9e-3, 0), 0.4e-3, 1);
  w.add_particle(Vec2(1.6e-3, 0), 0.3e-3, 0);
  w.p.clump[0] = w.p.clump[1] = 0;
  w.build_clumps();
  w.install_bonds(0.01, 5);  // the free disk to member 1; none inside the clump
  ASSERT_EQ(w.bonds.size(), 1u);
  for (const double factor : {1.0, 4.0}) {
    EsysMapOptions o;
    o.clump_stiffness_factor = factor;
    const EsysMapping m = map_to_esys(w, o);
    EXPECT_EQ(m.clump_bonds, 1u);
    ASSERT_EQ(m.bond_a.size(), 2u);
    EXPECT_EQ(m.bond_a[1], 0);
    EXPECT_EQ(m.bond_b[1], 1);
    const EsysBondGroup& g = m.groups[static_cast<std::size_t>(m.bond_tag[1])];
    EXPECT_EQ(g.kind, "clump member");
    const ParallelBond q =
        make_parallel_bond(0.5e-3, 0.4e-3, quartz.pb_Ec, quartz.pb_kn_ks, quartz.pb_lambda, 1, 1);
    EXPECT_DOUBLE_EQ(g.kr, factor * q.kn * q.area);
    EXPECT_DOUBLE_EQ(g.ks, factor * q.ks * q.area);
    EXPECT_GT(g.fn_max, 1e29);
    EXPECT_GT(g.fs_max, 1e29);
    EXPECT_EQ(m.particle_tag, (std::vector<int>{1, 1, 0}));
  }
}

TEST(EsysMapping, WhatHasNoCounterpartIsRefused) {
  World soft = row_of_three();
  soft.bonds.law[0].softening = 1.0;
  EXPECT_THROW(map_to_esys(soft), EsysMappingError);
  World three = row_of_three();
  three.add_material(material(20e9, 0.0));
  three.add_material(material(30e9, 0.0));
  three.p.material[2] = 2;
  EXPECT_THROW(map_to_esys(three), EsysMappingError);
  EXPECT_THROW(map_to_esys(row_of_three(), EsysMapOptions{0, 1, 1}), EsysMappingError);
  World none;
  none.add_material(material(10e9, 0.0));
  none.add_particle(Vec2(0, 0), 0.5e-3, 0);
  EXPECT_THROW(map_to_esys(none), EsysMappingError);
}

}  // namespace
}  // namespace bpm2d
