// Specimen genesis and determinism.
#include <gtest/gtest.h>

#include <cstring>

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
