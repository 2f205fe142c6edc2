// Specimen genesis and determinism.
#include <gtest/gtest.h>

#include <cstring>

#include "core/checkpoint.h"
#include "core/genesis.h"
#include "lab/platen_test.h"
#include "test_support.h"

namespace bpm2d {
namespace {

using test::small_box;

TEST(Genesis, ParticleCountsOfThePaperSpecimens) {
  SpecimenSettings g;  // 50 x 100 mm, Rmin 0.45 mm, Rmax/Rmin 1.66, porosity 0.16
  const double n = static_cast<double>(estimate_particle_count(g));
  EXPECT_NEAR(n / 3732.0, 1.0, 0.03);  // the paper's 3,732
  g.rmin = 0.25e-3;
  EXPECT_NEAR(static_cast<double>(estimate_particle_count(g)), 12000.0, 600.0);
}

TEST(Genesis, SmallSpecimenIsPackedBondedAndFloaterFree) {
  World w;
  SolverSettings st;
  st.threads = 2;
  const SpecimenSettings g = small_box();
  const GenesisReport rep = generate_specimen(w, g, MaterialSettings{}, st, WallSettings{}, 3);
  EXPECT_EQ(rep.particles + rep.loose_removed, estimate_particle_count(g));
  EXPECT_NEAR(rep.isotropic_stress, g.isotropic_stress, g.isotropic_tolerance * g.isotropic_stress);
  EXPECT_LE(rep.floaters, rep.particles / 50);  // rattlers in large pores may remain
  EXPECT_GT(rep.bonds, 3 * rep.particles / 2);  // about two bonds a particle
  for (const auto& wall : w.walls) EXPECT_FALSE(wall.active);
  EXPECT_TRUE(w.cracks.empty());
}

TEST(Genesis, ALooserRestBeforeJammingShortensTheExpansionOnly) {
  // specimen.expansion_rest_ratio ends the expansion stages before the last sooner; the last
  // stage, the isotropic stress and the relaxation keep their criteria, so the specimen is packed,
  // stressed and at rest as before, and 0.01 is the default bit for bit.
  SolverSettings st;
  st.threads = 1;
  SpecimenSettings g = small_box();
  World reference;
  const GenesisReport a = generate_specimen(reference, g, MaterialSettings{}, st, WallSettings{}, 3);
  g.expansion_rest_ratio = 0.01;
  World same;
  const GenesisReport b = generate_specimen(same, g, MaterialSettings{}, st, WallSettings{}, 3);
  EXPECT_EQ(b.steps(), a.steps());
  EXPECT_EQ(b.isotropic_stress, a.isotropic_stress);
  EXPECT_EQ(same.p.x, reference.p.x);
  g.expansion_rest_ratio = 0.05;
  World loose;
  const GenesisReport c = generate_specimen(loose, g, MaterialSettings{}, st, WallSettings{}, 3);
  EXPECT_LT(c.steps_expansion, a.steps_expansion);
  EXPECT_NEAR(c.isotropic_stress, g.isotropic_stress, g.isotropic_tolerance * g.isotropic_stress);
  EXPECT_NEAR(c.porosity, a.porosity, 0.005);
  EXPECT_NEAR(static_cast<double>(c.bonds), static_cast<double>(a.bonds),
              0.05 * static_cast<double>(a.bonds));
  EXPECT_LT(loose.unbalanced_force_ratio(), 1e-3);
}

TEST(DynamicRelaxation, EveryParticleTakesTheStiffestOnesStepAndInertShearSpringsDoNotCount) {
  // Three disks in a row, small - large - medium, each just touching the next, frictionless as
  // genesis packs them. The small one has the shortest step, sqrt(m / kn) of its one contact.
  World w;
  w.add_material(test::test_material(1e6, 1e6));
  SolverSettings st;
  st.threads = 1;
  w.set_step_settings(st);
  const double r0 = 0.3e-3, r1 = 0.6e-3, r2 = 0.45e-3, lap = 1e-6;
  w.add_particle(Vec2(0, 0), r0, 0);
  w.add_particle(Vec2(r0 + r1 - lap, 0), r1, 0);
  w.add_particle(Vec2(r0 + 2 * r1 + r2 - 2 * lap, 0), r2, 0);
  w.set_friction_override(0.0);
  w.rebuild_neighbours();
  ASSERT_EQ(w.contacts.size(), 2u);  // the small and the medium disk are far apart
  const double kn = w.contacts.law[0].kn, ks = w.contacts.law[0].ks;
  ASSERT_EQ(w.contacts.law[1].kn, kn);
  ASSERT_GT(ks, 0.0);
  const double k[3] = {kn, 2 * kn, kn};  // normal springs only
  const double ref = std::sqrt(w.p.mass[0] / kn);
  w.set_dynamic_relaxation(true);
  w.update_dt();
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(std::sqrt(w.p.mass[i] * w.p.scale_t[i] / k[i]), ref, 1e-12 * ref) << i;
    EXPECT_EQ(w.p.scale_r[i], 1.0) << i << ": no rotational spring acts without friction";
  }
  EXPECT_EQ(w.p.scale_t[0], 1.0);
  // Masses go as r^2: the large disk (two contacts, four times the mass) at 1/2, the medium 1/2.25.
  EXPECT_NEAR(w.p.scale_t[1], 2.0 * r0 * r0 / (r1 * r1), 1e-12);
  EXPECT_NEAR(w.p.scale_t[2], r0 * r0 / (r2 * r2), 1e-12);
  EXPECT_NEAR(w.critical_dt(), ref, 1e-12 * ref);
  EXPECT_NEAR(w.dt(), st.dt_safety * ref, 1e-12 * ref);
  // Off: every body its own mass, and the bound counts the shear spring, which a friction makes act.
  w.set_dynamic_relaxation(false);
  w.update_dt();
  for (int i = 0; i < 3; ++i) EXPECT_EQ(w.p.scale_t[i], 1.0);
  const double bound = std::sqrt(w.p.mass[0] / (kn + ks));
  EXPECT_NEAR(w.critical_dt(), bound, 1e-12 * bound);
  w.set_friction_override(-1.0);
  w.set_dynamic_relaxation(true);
  w.update_dt();
  EXPECT_NEAR(w.critical_dt(), bound, 1e-12 * bound);
}

TEST(DynamicRelaxation, GenesisPacksALikeSpecimenAndResumesBitForBit) {
  // specimen.genesis_density_scaling: the specimen is packed, stressed, bonded and at rest as
  // without it, and the test gets the true masses back.
  SolverSettings st;
  st.threads = 1;
  SpecimenSettings g = small_box();
  PairRules rules;
  rules.materials = {MaterialSettings{}};
  World plain;
  const GenesisReport a = generate_specimen(plain, g, rules, st, WallSettings{}, 3);
  g.genesis_density_scaling = true;
  World fast;
  std::string saved;
  GenesisCursor cursor;
  const GenesisReport b = generate_specimen(fast, g, rules, st, WallSettings{}, 3, {},
                                            [&](const World& w, const GenesisCursor& c) {
                                              if (c.stage == 1 && c.index == 3)
                                                saved = serialize_world(w), cursor = c;
                                            });
  // The steps it saves are measured on the full DanBa specimen (src/core/README.md): on this small
  // box they depend on the compiler's rounding (clang's sanitized build took more than without).
  EXPECT_NEAR(b.isotropic_stress, g.isotropic_stress, g.isotropic_tolerance * g.isotropic_stress);
  EXPECT_NEAR(b.porosity, a.porosity, 0.005);
  EXPECT_NEAR(static_cast<double>(b.bonds), static_cast<double>(a.bonds),
              0.05 * static_cast<double>(a.bonds));
  EXPECT_LE(b.floaters, b.particles / 50);
  EXPECT_LT(fast.unbalanced_force_ratio(), 1e-3);
  EXPECT_FALSE(fast.dynamic_relaxation());
  for (const double s : fast.p.scale_t) EXPECT_EQ(s, 1.0);
  // From the checkpoint after the third expansion stage, in a World restored from its bytes.
  ASSERT_FALSE(saved.empty());
  World resumed;
  resumed.rules = rules;
  deserialize_world(saved, resumed);
  const GenesisReport c = resume_specimen(resumed, g, rules, st, 3, cursor);
  EXPECT_EQ(c.steps(), b.steps());
  EXPECT_EQ(resumed.p.x, fast.p.x);
  EXPECT_EQ(resumed.p.r, fast.p.r);
}

TEST(Genesis, ReportsProgressAtLeastEvery200StepsSoAStopRequestIsAnsweredSoon) {
  // bpm2d run stops genesis by throwing from the progress callback (app/interrupt.h): it must
  // come often, not only at the stage ends (a stage is up to 20,000 steps).
  World w;
  SolverSettings st;
  st.threads = 1;
  std::int64_t last = 0, widest = 0, calls = 0;
  const GenesisReport rep = generate_specimen(w, small_box(), MaterialSettings{}, st, WallSettings{}, 3,
                                              [&](std::string_view, double) {
                                                widest = std::max(widest, w.step_count() - last);
                                                last = w.step_count();
                                                ++calls;
                                              });
  EXPECT_LE(widest, 200);
  EXPECT_GT(calls, rep.steps() / 200 / 2);
  // And a throw from it ends genesis there.
  World w2;
  std::int64_t stopped_at = -1;
  try {
    generate_specimen(w2, small_box(), MaterialSettings{}, st, WallSettings{}, 3,
                      [&](std::string_view, double) {
                        if (w2.step_count() >= 1000) {
                          stopped_at = w2.step_count();
                          throw std::runtime_error("stop");
                        }
                      });
  } catch (const std::runtime_error&) {
  }
  EXPECT_GE(stopped_at, 1000);
  EXPECT_LE(stopped_at, 1200);
}

TEST(Genesis, BondsBrokenInTheFinalRelaxationAreCountedNotLogged) {
  // Bonds too weak for the locked-in isotropic stress: the relaxation after bonding breaks some.
  World w;
  SolverSettings st;
  st.threads = 1;
  MaterialSettings m;
  m.pb_tensile = {2e4, 0.0};
  m.pb_shear = {2e4, 0.0};
  SpecimenSettings g = small_box();
  g.remove_loose_grains = false;  // every particle kept, so every broken bond stays to be counted
  const GenesisReport rep = generate_specimen(w, g, m, st, WallSettings{}, 3);
  EXPECT_GT(rep.relaxation_breaks, 0u);
  EXPECT_EQ(rep.bonds, w.intact_bond_count());
  EXPECT_EQ(rep.bonds + rep.relaxation_breaks, w.bond_count());  // each break is one bond
  EXPECT_TRUE(w.cracks.empty());                                 // the test's log starts empty
  // With the loose grains removed (the default) the breaks are still counted, though the grains
  // that lost every bond take their broken bonds with them.
  World wr;
  const GenesisReport removed = generate_specimen(wr, small_box(), m, st, WallSettings{}, 3);
  EXPECT_GT(removed.loose_removed, 0u);
  EXPECT_EQ(removed.relaxation_breaks, rep.relaxation_breaks);
  EXPECT_TRUE(wr.cracks.empty());
  // Strong bonds: none.
  World w2;
  EXPECT_EQ(generate_specimen(w2, small_box(), MaterialSettings{}, st, WallSettings{}, 3).relaxation_breaks,
            0u);
}

TEST(Genesis, UnbondedGrainStandingOutOfTheSpecimenIsRemoved) {
  // A surface grain whose bonds are gone, pushed 5 um out: a platen placed on it would close a
  // gap before it loads the specimen. It goes, and nothing else does.
  World w;
  SolverSettings st;
  st.threads = 1;
  generate_specimen(w, small_box(), MaterialSettings{}, st, WallSettings{}, 3);
  const std::size_t n = w.p.size();
  EXPECT_EQ(remove_protruding_loose_grains(w), 0u) << "genesis left one";
  EXPECT_EQ(w.p.size(), n);
  std::size_t top = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (w.p.x[i].y() + w.p.r[i] > w.p.x[top].y() + w.p.r[top]) top = i;
  const double ytop = w.p.x[top].y() + w.p.r[top];
  for (std::size_t k = 0; k < w.bonds.size(); ++k)
    if (w.bonds.a[k] == static_cast<std::int32_t>(top) || w.bonds.b[k] == static_cast<std::int32_t>(top))
      w.bonds.intact[k] = 0;
  w.p.x[top] += Vec2(0.0, 5e-6);
  EXPECT_EQ(remove_protruding_loose_grains(w), 1u);
  EXPECT_EQ(w.p.size(), n - 1);
  double ymax = -1.0;
  for (std::size_t i = 0; i < w.p.size(); ++i) ymax = std::max(ymax, w.p.x[i].y() + w.p.r[i]);
  EXPECT_LE(ymax, ytop);
  EXPECT_EQ(remove_protruding_loose_grains(w), 0u);
}

std::uint64_t hash_state(const World& w) {
  std::uint64_t h = 1469598103934665603ULL;
  auto mix = [&](const void* data, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ULL;
  };
  mix(w.p.x.data(), w.p.x.size() * sizeof(Vec2));
  mix(w.p.v.data(), w.p.v.size() * sizeof(Vec2));
  mix(w.p.w.data(), w.p.w.size() * sizeof(double));
  return h;
}

std::uint64_t run_with_threads(int threads) {
  World w;
  SolverSettings st;
  st.threads = threads;
  generate_specimen(w, small_box(), MaterialSettings{}, st, WallSettings{}, 11);
  TestSettings load;
  int samples = 0;
  run_platen_test(w, load, [&](const World&, const Sample&) { return ++samples < 40; });
  return hash_state(w);
}

TEST(Determinism, SameSeedSameResultForOneAndTwoThreads) {
  const std::uint64_t one = run_with_threads(1);
  const std::uint64_t one_again = run_with_threads(1);
  const std::uint64_t two = run_with_threads(2);
  EXPECT_EQ(one, one_again);
  EXPECT_EQ(one, two);  // every sum runs in a fixed order, whatever the thread partition
}

}  // namespace
}  // namespace bpm2d
