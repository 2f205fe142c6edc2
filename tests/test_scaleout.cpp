// The same specimen in bpm2d and in ESyS-Particle (Debian's esys-particle 2.3.5, under MPI with
// two workers): exported by `bpm2d export --engine esys`, run by its driver, read back by
// `bpm2d import-results`. The bounds are stated from the mapping (src/lab/README.md, "Larger
// models"), before the runs they judge.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "app/esys_export.h"
#include "app/subprocess.h"
#include "lab/experiment.h"
#include "scenario/scenario.h"

namespace bpm2d {
namespace {

namespace fs = std::filesystem;

/// About 1,000 particles: small_ucs (the paper's Table 2 biotite, 10 x 20 mm) with finer radii.
Scenario scaleout_specimen() {
  return with_overrides(builtin_scenario("small_ucs"), {{"specimen.Rmin_mm", 0.17}}, "test_scaleout");
}

/// The exported model's run with two workers (no shell: app/subprocess.h), at most 15 minutes;
/// its exit status, -1 when it could not start.
int run_esys(const fs::path& dir, const std::vector<std::string>& extra) {
  std::vector<std::string> argv = {"timeout", "900"};
  const std::vector<std::string> run = esys_run_argv(dir, 2, extra);
  argv.insert(argv.end(), run.begin(), run.end());
  const ProcessResult r = run_program(argv, dir / "esys.log");
  return r.started ? r.exit_status : -1;
}

/// An executable of that name in a folder of PATH.
bool on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::stringstream folders(path != nullptr ? path : "");
  for (std::string d; std::getline(folders, d, ':');)
    if (!d.empty() && ::access((fs::path(d) / name).c_str(), X_OK) == 0) return true;
  return false;
}

class Scaleout : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!on_path("esysparticle") || !on_path("mpirun"))
      GTEST_SKIP() << "esys-particle is not installed (assets/debian-packages.txt lists it)";
  }
};

TEST_F(Scaleout, AnExportedSpecimenStaysAtRestAndGivesBpm2dsModulusAndABoundedPeak) {
  const Scenario s = scaleout_specimen();
  World world;
  const ExperimentResult bpm = run_experiment(world, s);
  const Metrics& mb = bpm.test.metrics;
  ASSERT_GT(mb.peak_stress, 0.0);
  ASSERT_GT(mb.cracks_at_peak, 0);

  // A folder name a shell would run ("; touch ..."): mpirun and the driver get it as an argument.
  const fs::path dir = fs::temp_directory_path() / "bpm2d test scaleout; touch bpm2d_scaleout_ran_a_shell";
  fs::remove_all(dir);
  const nlohmann::json model = export_esys(s, dir, EsysExportOptions{});
  EXPECT_GT(model.at("particles").get<int>(), 800);
  EXPECT_LT(model.at("particles").get<int>(), 1300);

  // At rest: no bond is pre-stressed in bpm2d; ESyS rests its bonds at r1 + r2, so the gaps at
  // which bpm2d installed them (rms a few 1e-5 of the bond radius) relax. Bound: the largest
  // movement over 2,000 steps below 1 % of the platen travel at bpm2d's peak, and the platens'
  // stress below 1 % of the peak.
  ASSERT_EQ(run_esys(dir, {"--rest", "2000"}), 0) << "see " << (dir / "esys.log");
  nlohmann::json rest;
  std::ifstream(dir / "rest.json") >> rest;
  const double rmin = model.at("rmin").get<double>(), h0 = model.at("h0").get<double>();
  EXPECT_LT(rest.at("largest_displacement_over_rmin").get<double>() * rmin, 0.01 * mb.peak_strain * h0);
  EXPECT_LT(rest.at("platen_stress_MPa").get<double>() * 1e6, 0.01 * mb.peak_stress);

  ASSERT_EQ(run_esys(dir, {}), 0) << "see " << (dir / "esys.log");
  const nlohmann::json esys = import_esys_results(dir);
  // E: the same springs (each group the mean of its bonds' stiffnesses, rms a few % from each
  // bond's own) in the same network; what differs is ESyS's rotational-bond kinematics and the
  // rest-length relaxation above. Bound: 5 %.
  const double e_bpm = mb.youngs_modulus / 1e9, e_esys = esys.at("youngs_modulus_GPa").get<double>();
  EXPECT_NEAR(e_esys / e_bpm, 1.0, 0.05) << "bpm2d " << e_bpm << " GPa, ESyS " << e_esys << " GPa";
  // Bonds break in both.
  EXPECT_LT(esys.at("bonds_intact_at_end").get<double>(), esys.at("bonds_at_start").get<double>());
  EXPECT_TRUE(esys.at("post_peak_drop_seen").get<bool>());
  // The peak: ESyS breaks a bond when Fn/Fn_max + |Fs|/Fs_max + |M|/M_max >= 1, bpm2d (PFC) when
  // the tensile part (Fn/A + |M| R/I, the same two terms) or the shear part alone reaches its
  // strength. For the same loads on a bond in tension the sum reaches 1 no later than either part
  // and no earlier than half of the larger, so ESyS's peak is expected in [0.5, 1] of bpm2d's; 5 %
  // beyond 1 for the scatter of a specimen of a thousand particles.
  const double p_bpm = mb.peak_stress / 1e6, p_esys = esys.at("peak_strength_MPa").get<double>();
  EXPECT_GE(p_esys / p_bpm, 0.5) << "bpm2d " << p_bpm << " MPa, ESyS " << p_esys << " MPa";
  EXPECT_LE(p_esys / p_bpm, 1.05) << "bpm2d " << p_bpm << " MPa, ESyS " << p_esys << " MPa";
  EXPECT_FALSE(fs::exists(fs::current_path() / "bpm2d_scaleout_ran_a_shell"));
  EXPECT_FALSE(fs::exists(fs::temp_directory_path() / "bpm2d_scaleout_ran_a_shell"));
  std::printf(
      "E: bpm2d %.3f GPa, ESyS %.3f GPa; peak: bpm2d %.2f MPa, ESyS %.2f MPa; at rest: largest movement "
      "%.3g Rmin, platen stress %.3g MPa\n",
      e_bpm, e_esys, p_bpm, p_esys, rest.at("largest_displacement_over_rmin").get<double>(),
      rest.at("platen_stress_MPa").get<double>());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace bpm2d
