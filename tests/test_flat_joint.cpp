// The flat-joint law (core/flat_joint.h) on one pair, in closed form: its stiffness in tension,
// shear and bending; element-by-element breaking; a broken interface that still resists rotation
// in compression but carries no tension; Coulomb sliding; the hand-over from a bond and contact;
// and in a World, one crack per element in the crack log.
#include <gtest/gtest.h>

#include <cmath>

#include "core/flat_joint.h"
#include "core/flaws.h"
#include "core/genesis.h"
#include "core/world.h"
#include "test_support.h"

namespace bpm2d {
namespace {

constexpr double kR = 0.5e-3;

// A on the origin, B to its right, touching; the bond of two equal disks and their contact.
struct Pair {
  ParallelBond b = make_parallel_bond(kR, kR, 10e9, 2.0, 1.0, 5e6, 8e6);
  LinearContact c{5e9, 2e9, 0.4, 0.0};
  PairKinematics k = pair_kinematics(Vec2(0, 0), Vec2(2 * kR, 0), kR, kR, Vec2(0, 0), Vec2(0, 0), 0, 0, 1e-7);
  FlatJoint f(int n) const { return flat_joint_from(b, c, n); }
};

PairKinematics moved(PairKinematics k, double dun, double dus, double dtheta) {
  k.dun = dun;
  k.dus = dus;
  k.dtheta = dtheta;
  return k;
}

/// Repeats one step's motion until an element breaks; returns the number of steps taken.
int drive_until_a_break(const FlatJoint& f, FlatJointState& s, const PairKinematics& step,
                        FlatJointBreaks& br, double& fs) {
  double fn = 0.0, m = 0.0;
  int steps = 0;
  do {
    flat_joint(f, s, step, br, fn, fs, m);
    ++steps;
  } while (br.total() == 0 && steps < 1000000);
  return steps;
}

TEST(FlatJoint, StiffnessIsTheBondsPlusTheContactSpreadOverTheInterface) {
  const Pair p;
  const FlatJoint f = p.f(2);
  const double len = 2.0 * kR;
  EXPECT_DOUBLE_EQ(f.kn * len, p.b.kn * p.b.area + p.c.kn);
  EXPECT_DOUBLE_EQ(f.ks * len, p.b.ks * p.b.area + p.c.ks);
  EXPECT_DOUBLE_EQ(f.element_length(), kR);
  EXPECT_DOUBLE_EQ(f.offset(0), -0.5 * kR);
  EXPECT_DOUBLE_EQ(f.offset(1), 0.5 * kR);
}

TEST(FlatJoint, BondedInterfaceInTensionShearAndBending) {
  const Pair p;
  for (int n = 1; n <= 4; ++n) {
    const FlatJoint f = p.f(n);
    const double len = 2.0 * kR;
    FlatJointState s = flat_joint_state_from(f, 0.0, 0.0, 0.0);
    FlatJointBreaks br;
    double fn, fs, m;
    // Opening by u: F_n = kn L u (tension), pulling B back towards A.
    const double u = 1e-8;
    PairForce out = flat_joint(f, s, moved(p.k, u, 0, 0), br, fn, fs, m);
    EXPECT_NEAR(fn, f.kn * len * u, 1e-9 * f.kn * len * u);
    EXPECT_NEAR(out.force_b.x(), -fn, 1e-12);
    EXPECT_EQ(br.total(), 0);
    // Shear by v: F_s = -ks L v on B along t.
    FlatJointState s2 = flat_joint_state_from(f, 0.0, 0.0, 0.0);
    out = flat_joint(f, s2, moved(p.k, 0, u, 0), br, fn, fs, m);
    EXPECT_NEAR(fs, -f.ks * len * u, 1e-9 * f.ks * len * u);
    EXPECT_NEAR(out.force_b.y(), fs, 1e-12);
    // Relative rotation th: M = -kn I_N th, I_N = L^3/12 (1 - 1/N^2).
    FlatJointState s3 = flat_joint_state_from(f, 0.0, 0.0, 0.0);
    const double th = 1e-6;
    flat_joint(f, s3, moved(p.k, 0, 0, th), br, fn, fs, m);
    const double inertia = len * len * len / 12.0 * (1.0 - 1.0 / (n * n));
    EXPECT_NEAR(m, -f.kn * inertia * th, 1e-9 * f.kn * len * len * len * th);
    EXPECT_NEAR(fn, 0.0, 1e-9 * f.kn * len * len * th);
  }
}

TEST(FlatJoint, BendingBreaksTheOuterElementFirst) {
  const Pair p;
  const FlatJoint f = p.f(2);
  FlatJointState s = flat_joint_state_from(f, 0.0, 0.0, 0.0);
  FlatJointBreaks br;
  double fs;
  // Rotating B positively opens the element at s < 0 (dg = -s dtheta): it breaks at
  // kn (R/2) theta = sigma_c, the other one stays bonded and in compression.
  const double dth = 1e-8;
  const int steps = drive_until_a_break(f, s, moved(p.k, 0, 0, dth), br, fs);
  EXPECT_EQ(s.bonded, 2);  // element 0 (s < 0) broke
  EXPECT_EQ(br.tension, 1);
  EXPECT_NEAR(f.kn * 0.5 * kR * steps * dth, f.sigma_c, f.kn * 0.5 * kR * dth * 1.01);
  EXPECT_LT(flat_joint_sigma(f, s, 1), 0.0);
  EXPECT_TRUE(s.any_bonded());
}

TEST(FlatJoint, BrokenInterfaceResistsRotationInCompressionButNotTension) {
  const Pair p;
  const FlatJoint f = p.f(2);
  FlatJointState s = flat_joint_state_from(f, -1.0, 0.0, 0.0);  // 1 N/m in compression
  s.bonded = 0;
  FlatJointBreaks br;
  double fn, fs, m;
  // Compressed by 1 N/m over L: a small rotation (both elements stay closed) meets kn I_N.
  const double th = 0.1 / (f.kn * kR * kR);  // closed while kn (R/2) th < 1 / (2R)
  flat_joint(f, s, moved(p.k, 0, 0, th), br, fn, fs, m);
  const double len = 2.0 * kR;
  EXPECT_NEAR(m, -f.kn * len * len * len / 16.0 * th, 1e-9 * std::fabs(m));
  EXPECT_NEAR(fn, -1.0, 1e-9);
  // Opened past its gap it carries nothing.
  FlatJointState t = flat_joint_state_from(f, -1.0, 0.0, 0.0);
  t.bonded = 0;
  flat_joint(f, t, moved(p.k, 1e-6, 0, 0), br, fn, fs, m);
  EXPECT_EQ(fn, 0.0);
  EXPECT_EQ(m, 0.0);
  // A point contact (the parallel-bond model after its bond breaks) has no moment at all.
  double lcfn = 0.0, lcfs = 0.0;
  const PairForce lc = linear_contact(p.c, lcfs, moved(p.k, 0, 0, th), lcfn);
  EXPECT_EQ(lc.moment_b, 0.0);
}

TEST(FlatJoint, UnbondedElementsSlideAtCoulombFriction) {
  const Pair p;
  const FlatJoint f = p.f(2);
  FlatJointState s = flat_joint_state_from(f, -2.0, 0.0, 0.0);  // 2 N/m in compression
  s.bonded = 0;
  FlatJointBreaks br;
  double fn, fs, m;
  flat_joint(f, s, moved(p.k, 0, 1e-5, 0), br, fn, fs, m);  // a large slide
  EXPECT_NEAR(std::fabs(fs), p.c.mu * 2.0, 1e-12);
  EXPECT_NEAR(fn, -2.0, 1e-12);
}

TEST(FlatJoint, ShearBreaksEveryElementTogether) {
  const Pair p;
  const FlatJoint f = p.f(3);
  FlatJointState s = flat_joint_state_from(f, 0.0, 0.0, 0.0);
  FlatJointBreaks br;
  double fs;
  const double v = 1e-9;
  const int steps = drive_until_a_break(f, s, moved(p.k, 0, v, 0), br, fs);
  EXPECT_FALSE(s.any_bonded());
  EXPECT_EQ(br.shear, 3);
  EXPECT_NEAR(f.ks * steps * v, f.tau_c, f.ks * v * 1.01);
  EXPECT_EQ(fs, 0.0);  // no normal load: nothing left to slide against
}

TEST(FlatJoint, TakesOverABondsForcesUnchanged) {
  const Pair p;
  const FlatJoint f = p.f(3);
  const double fn0 = -3.0, fs0 = 0.7, m0 = 2e-4;
  FlatJointState s = flat_joint_state_from(f, fn0, fs0, m0);
  FlatJointBreaks br;
  double fn, fs, m;
  flat_joint(f, s, moved(p.k, 0, 0, 0), br, fn, fs, m);
  EXPECT_NEAR(fn, fn0, 1e-12);
  EXPECT_NEAR(fs, fs0, 1e-12);
  EXPECT_NEAR(m, m0, 1e-15);
}

MaterialSettings pair_material() {
  MaterialSettings m;
  m.Ec = 10e9;
  m.pb_Ec = 10e9;
  m.pb_tensile = {5e6, 0.0};
  m.pb_shear = {50e6, 0.0};
  return m;
}

TEST(FlatJoint, InAWorldEachElementIsOneCrack) {
  for (int n : {1, 2, 3}) {
    World w;
    SolverSettings st;
    st.damping = 0.0;
    st.threads = 1;
    w.add_material(pair_material());
    w.set_step_settings(st);
    w.add_particle(Vec2(0, 0), kR, 0);
    w.add_particle(Vec2(2 * kR, 0), kR, 0);
    ASSERT_EQ(w.install_bonds(0.1, 1), 1u);
    FlatJointSettings fs;
    fs.scope = FlatJointScope::Matrix;
    fs.elements = n;
    ASSERT_EQ(w.install_flat_joints(fs), 1u);
    w.update_dt();
    w.p.fixed[0] = 7;
    w.p.fixed[1] = 7;
    // Pull B away at constant speed: all elements open together and break in one step.
    for (int i = 0; i < 200000 && w.cracks.empty(); ++i) {
      w.p.v[0].setZero();
      w.p.v[1] = Vec2(1e-3, 0);
      w.step();
    }
    ASSERT_EQ(w.cracks.size(), static_cast<std::size_t>(n));
    for (const CrackEvent& c : w.cracks) {
      EXPECT_EQ(c.mode, CrackMode::Tension);
      EXPECT_NEAR(c.length, 2.0 * kR / n, 1e-15);
    }
    EXPECT_EQ(w.intact_bond_count(), 0u);
    // The opening at the break is sigma_c / kn, kn the bond's plus the contact's per area.
    const double kn = w.flat_joints.joint[0].kn;
    EXPECT_NEAR(w.p.x[1].x() - 2 * kR, 5e6 / kn, 3.0 * 1e-3 * w.dt());
  }
}

TEST(FlatJoint, ScopeNoneInstallsNothingAndBadElementCountsAreRefused) {
  World w;
  w.add_material(pair_material());
  w.add_particle(Vec2(0, 0), kR, 0);
  w.add_particle(Vec2(2 * kR, 0), kR, 0);
  ASSERT_EQ(w.install_bonds(0.1, 1), 1u);
  EXPECT_EQ(w.install_flat_joints(FlatJointSettings{}), 0u);
  EXPECT_EQ(w.flat_joints.size(), 0u);
  EXPECT_EQ(w.bonds.size(), 1u);
  FlatJointSettings bad;
  bad.scope = FlatJointScope::All;
  bad.elements = 5;
  EXPECT_THROW(w.install_flat_joints(bad), std::invalid_argument);
}

// A bonded specimen handed over to flat joints keeps its forces (no jolt), and its steps are
// bit-identical for 1 and 2 threads.
TEST(FlatJoint, SpecimenHandOverIsSmoothAndDeterministic) {
  auto make = [](int threads) {
    World w;
    SolverSettings st;
    st.threads = threads;
    st.parallel_min_particles = 0;
    generate_specimen(w, test::small_box(), MaterialSettings{}, st, WallSettings{}, 5);
    return w;
  };
  World w1 = make(1);
  const std::size_t intact = w1.bonds.count_intact();
  ASSERT_GT(intact, 100u);
  for (auto& v : w1.p.v) v.setZero();
  for (auto& v : w1.p.w) v = 0.0;
  World bonded = w1;
  FlatJointSettings fs;
  fs.scope = FlatJointScope::All;
  fs.elements = 3;
  EXPECT_EQ(w1.install_flat_joints(fs), intact);
  // At rest, the flat joints give every particle the force and moment its bonds and contacts gave.
  // (Their stored energy is lower: the same forces on the two springs' sum.)
  w1.step();
  bonded.step();
  double fmax = 0.0;
  for (std::size_t i = 0; i < w1.p.size(); ++i) fmax = std::max(fmax, bonded.p.f[i].norm());
  ASSERT_GT(fmax, 0.0);
  for (std::size_t i = 0; i < w1.p.size(); ++i) {
    EXPECT_NEAR(w1.p.f[i].x(), bonded.p.f[i].x(), 1e-9 * fmax);
    EXPECT_NEAR(w1.p.f[i].y(), bonded.p.f[i].y(), 1e-9 * fmax);
    EXPECT_NEAR(w1.p.moment[i], bonded.p.moment[i], 1e-9 * fmax * 1e-3);
  }
  EXPECT_LT(w1.strain_energy(), bonded.strain_energy());
  World w2 = make(2);
  for (auto& v : w2.p.v) v.setZero();
  for (auto& v : w2.p.w) v = 0.0;
  w2.install_flat_joints(fs);
  w2.step();
  // Squeeze both by moving every particle towards the centre, then let them run.
  for (World* w : {&w1, &w2})
    for (std::size_t i = 0; i < w->p.size(); ++i) w->p.v[i] = -0.05 * w->p.x[i];
  w1.run(300);
  w2.run(300);
  for (std::size_t i = 0; i < w1.p.size(); ++i) {
    ASSERT_EQ(w1.p.x[i].x(), w2.p.x[i].x());
    ASSERT_EQ(w1.p.x[i].y(), w2.p.x[i].y());
  }
  EXPECT_EQ(w1.cracks.size(), w2.cracks.size());
}

TEST(FlatJoint, FlawsStayPointContacts) {
  World w;
  SolverSettings st;
  st.threads = 1;
  generate_specimen(w, test::small_box(), MaterialSettings{}, st, WallSettings{}, 5);
  FlawSettings fl;
  fl.open_fraction = 0.1;
  fl.aperture_max = 1e-6;
  fl.damage_fraction = 0.05;
  fl.bridged_normal_ratio = 0.5;  // open cracks keep a softened bond: intact, but with a gap
  const FlawReport rep = apply_flaws(w, fl, 5);
  ASSERT_GT(rep.open, 0u);
  std::size_t plain = 0;
  for (std::size_t k = 0; k < w.bonds.size(); ++k)
    if (w.bonds.intact[k] && w.bonds.contact[k].gap == 0.0) ++plain;
  ASSERT_LT(plain, w.bonds.count_intact());  // the bridged open cracks are intact
  FlatJointSettings fs;
  fs.scope = FlatJointScope::All;
  EXPECT_EQ(w.install_flat_joints(fs), plain);
  // The flaws stay parallel-bonded point contacts; every other intact bond became a flat joint.
  for (std::size_t k = 0; k < w.flat_joints.size(); ++k) EXPECT_EQ(w.flat_joints.contact[k].gap, 0.0);
  for (std::size_t k = 0; k < w.bonds.size(); ++k) {
    if (w.bonds.intact[k]) {
      EXPECT_NE(w.bonds.contact[k].gap, 0.0);
    }
  }
  EXPECT_EQ(w.bond_count(), w.bonds.size() + w.flat_joints.size());
}

}  // namespace
}  // namespace bpm2d
