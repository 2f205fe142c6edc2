// The biaxial test (test.kind = "biaxial"): on an elastic hexagonal lattice the servo holds the
// confining stress within 1 % while the platens load, and the axial modulus and Poisson's ratio
// are the uniaxial ones (with sigma_3 held, d sigma_1 / d epsilon_1 = E of the plane medium: the
// closed form of the lattice's springs, Verification.HexagonalLattice...); at zero confinement a
// bonded specimen's biaxial test is its uniaxial test; the scenario refuses a confinement
// without lateral walls.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <utility>

#include "core/world.h"
#include "lab/experiment.h"
#include "lab/platen_test.h"
#include "scenario/scenario.h"
#include "test_support.h"

namespace bpm2d {
namespace {

/// A hexagonal lattice of nx x ny equal disks, nearest neighbours bonded across a small gap (the
/// contacts idle), bonds too strong to break, PFC's damping, one thread.
World elastic_lattice(int nx, int ny) {
  World w;
  MaterialSettings m = test::test_material(1e15, 1e15);
  w.add_material(m);
  SolverSettings st;
  st.threads = 1;
  st.fix_rotation = true;
  w.set_step_settings(st);
  const double R = test::kPairR, l = 2 * R * (1 + 1e-3);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      w.add_particle(Vec2(i * l + (j % 2 ? 0.5 * l : 0.0), j * l * std::sqrt(3.0) / 2.0), R, 0);
  w.install_bonds(0.01, 1);
  return w;
}

TestSettings lattice_loading(TestKind kind, double confining) {
  TestSettings t;
  t.kind = kind;
  t.confining_stress = confining;
  t.platen_velocity = 0.002;
  t.max_axial_strain = 4e-4;  // elastic throughout
  t.record_every = 20;
  return t;
}

TEST(Biaxial, ServoHoldsTheConfinementAndTheLatticeKeepsItsUniaxialModulus) {
  const double sigma3 = 2e6;
  World uw = elastic_lattice(20, 24);
  const PlatenTestResult u = run_platen_test(uw, lattice_loading(TestKind::Uniaxial, 0.0));
  World bw = elastic_lattice(20, 24);
  const PlatenTestResult b = run_platen_test(bw, lattice_loading(TestKind::Biaxial, sigma3));
  ASSERT_EQ(b.lateral_stress.size(), b.series.size());
  EXPECT_GT(b.confinement_steps, 0);
  // Installed isotropic: at the loading's start the deviatoric stress is about nil.
  EXPECT_LT(std::fabs(b.series.front().axial_stress), 0.02 * sigma3);
  // Held within 1 % over the whole loading (no peak: the last sample is the highest).
  EXPECT_LT(b.confinement_error_max, 0.01);
  for (const double s3 : b.lateral_stress) EXPECT_NEAR(s3, sigma3, 0.01 * sigma3);
  // The modulus and Poisson's ratio of the lattice's springs, as in the uniaxial test (the
  // platens' contact compliance is the same in both).
  EXPECT_NEAR(b.metrics.youngs_modulus, u.metrics.youngs_modulus, 0.01 * u.metrics.youngs_modulus);
  EXPECT_NEAR(b.metrics.poisson_ratio, u.metrics.poisson_ratio, 0.02);
  // ... and the closed form's modulus (Verification.HexagonalLattice...), less the compliance of
  // the platens' contacts (which adds none of its own stiffness: 0.93 E0 here).
  const ParallelBond& pb = bw.bonds.law[0];
  const double Kn = pb.kn * pb.area, Ks = pb.ks * pb.area;
  const double E0 = 2 * std::sqrt(3.0) * Kn * (Kn + Ks) / (3 * Kn + Ks);
  EXPECT_GT(b.metrics.youngs_modulus, 0.88 * E0);
  EXPECT_LT(b.metrics.youngs_modulus, E0);
  EXPECT_NEAR(b.metrics.poisson_ratio, (Kn - Ks) / (3 * Kn + Ks), 0.05);
}

TEST(Biaxial, AtZeroConfinementABondedSpecimenGivesItsUniaxialTest) {
  Scenario s = builtin_scenario("small_ucs");
  World uw, bw;
  const ExperimentResult u = run_experiment(uw, s);
  s.test.kind = TestKind::Biaxial;
  const ExperimentResult b = run_experiment(bw, s);
  const Metrics& mu = u.test.metrics;
  const Metrics& mb = b.test.metrics;
  EXPECT_NEAR(mb.youngs_modulus, mu.youngs_modulus, 0.01 * mu.youngs_modulus);
  EXPECT_NEAR(mb.peak_stress, mu.peak_stress, 0.02 * mu.peak_stress);
  EXPECT_NEAR(mb.poisson_ratio, mu.poisson_ratio, 0.02);
}

TEST(Biaxial, ConfinementRaisesThePeakAndIsHeldUpToIt) {
  Scenario s = builtin_scenario("small_ucs");
  s.test.kind = TestKind::Biaxial;
  World w0, w5;
  const ExperimentResult b0 = run_experiment(w0, s);
  s.test.confining_stress = 5e6;
  const ExperimentResult b5 = run_experiment(w5, s);
  EXPECT_GT(b5.test.metrics.peak_stress, b0.test.metrics.peak_stress);
  EXPECT_LT(b5.test.confinement_error_max, 0.01);
}

/// sigma_3's mean relative error over the samples up to the peak, and its largest there (the
/// test's own confinement_error_max, up to its metrics' peak_index).
std::pair<double, double> confinement_errors(const PlatenTestResult& r, double target) {
  double sum = 0.0;
  for (std::size_t k = 0; k <= r.metrics.peak_index; ++k) sum += (r.lateral_stress[k] - target) / target;
  return {sum / static_cast<double>(r.metrics.peak_index + 1), r.confinement_error_max};
}

TEST(Biaxial, TheIntegralTermRemovesTheProportionalServosLag) {
  // A specimen that widens at a steady rate as it is loaded: PFC2D's proportional servo holds
  // sigma_3 above the target by the error that moves the walls at that rate; the integral term
  // (the default) takes the mean error to nil and the worst sample closer. (This 474-particle
  // specimen has few particles on each wall, and its worst sample stays above 1 % either way; on
  // the 3,657-particle biotite_ucs at 2 MPa the integral term keeps every sample within 1 %:
  // src/lab/README.md, "Confined tests".)
  Scenario s = builtin_scenario("small_ucs");
  s.test.kind = TestKind::Biaxial;
  s.test.confining_stress = 2e6;
  World wp, wi;
  Scenario p = s;
  p.test.servo_integral = 0.0;
  const auto [p_mean, p_worst] = confinement_errors(run_experiment(wp, p).test, 2e6);
  const auto [i_mean, i_worst] = confinement_errors(run_experiment(wi, s).test, 2e6);
  EXPECT_GT(p_mean, 0.002);
  EXPECT_LT(std::fabs(i_mean), 0.0005);
  EXPECT_LT(i_worst, p_worst);
}

TEST(Biaxial, AHighlyConfinedRunStopsPastItsPeakNotWhereTheLoadingStarts) {
  // The deviatoric stress starts from what the installation left, of either sign, and a highly
  // confined specimen cracks a little at once: counted from there, a DanBa specimen at 20 MPa
  // stopped as "post-peak" after 500 steps. Peak and stops count from the end of the ramp.
  Scenario s = builtin_scenario("small_ucs");
  s.test.kind = TestKind::Biaxial;
  s.test.confining_stress = 20e6;
  s.test.stop_strain_over_peak = 1.5;
  World w;
  const ExperimentResult b = run_experiment(w, s);
  EXPECT_GT(b.test.metrics.peak_strain, s.test.ramp_strain);
  EXPECT_GT(b.test.metrics.peak_stress, 20e6);
  EXPECT_GT(b.test.series.back().axial_strain, b.test.metrics.peak_strain);
}

TEST(Biaxial, ScenarioRefusesAConfinementWithoutLateralWalls) {
  try {
    load_scenario_string("[test]\nconfining_stress_MPa = 5\n", "conf.toml");
    FAIL() << "a uniaxial test with a confining stress was accepted";
  } catch (const ScenarioError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("conf.toml:2"), std::string::npos) << what;
    EXPECT_NE(what.find("test.confining_stress_MPa"), std::string::npos) << what;
  }
  try {
    load_scenario_string("[specimen]\nshape = \"disk\"\n[test]\nkind = \"biaxial\"\n", "disk.toml");
    FAIL() << "a biaxial disk was accepted";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("\"biaxial\" needs specimen.shape = \"rectangle\""),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace bpm2d
