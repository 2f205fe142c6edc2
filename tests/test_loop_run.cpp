// The loop on data with an undeclared effect (issue #5): "measured" curves made by the model itself
// with an effect switched on, written as plain CSV that says nothing of it. The loop must name the
// effect, recover its parameters within a stated tolerance and cut the error; on a curve with no
// added effect it must add none. Small specimens (20 x 40 mm, about 1,900 particles) keep each
// loop to a few minutes; the full-size loops are in README.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>

#include "app/kept_runs.h"
#include "app/loop.h"
#include "app/run.h"
#include "scenario/scenario.h"
#include "test_files.h"

namespace bpm2d {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir() {
  const fs::path d = fs::temp_directory_path() / ("bpm2d_loop_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

// Table 2 biotite on a 15 x 30 mm specimen of Rmin 0.25 mm particles.
const char* kBase = R"(name = "loop_test_base"
seed = 1
[material]
density_kg_m3 = 3210
Ec_GPa = 16.9
kn_ks = 2.5
mu = 0.1
pb_Ec_GPa = 16.9
pb_kn_ks = 2.5
pb_tensile_MPa = 30
pb_tensile_std_MPa = 8
pb_shear_MPa = 30
pb_shear_std_MPa = 8
[specimen]
width_mm = 20
height_mm = 40
Rmin_mm = 0.25
[test]
kind = "uniaxial"
platen_velocity_m_s = 0.02
)";

/// Writes the base scenario and a "measured" curve from it with the given [flaws] lines (seed 1).
struct Synthetic {
  fs::path base, data;
  Synthetic(const std::string& tag, const std::string& flaws) {
    const fs::path d = temp_dir();
    base = d / "loop_test_base.toml";
    std::ofstream(base) << kBase;
    const Scenario s = load_scenario_string(std::string(kBase) + (flaws.empty() ? "" : "[flaws]\n" + flaws),
                                            "synthetic " + tag);
    World w;
    build_specimen(w, s);
    data = d / (tag + ".csv");
    write_curve_csv(data, run_platen_test(w, s.test).series);
  }
};

nlohmann::json loop_on(const Synthetic& syn, const std::string& tag) {
  LoopOptions opt;
  opt.data = syn.data;
  opt.scenario = syn.base.string();
  opt.out_dir = temp_dir() / ("out_" + tag);
  opt.seeds = 2;
  opt.max_runs = 60;
  opt.fit_iterations = 6;
  opt.progress = false;
  const nlohmann::json r = run_loop(opt);
  EXPECT_TRUE(fs::exists(opt.out_dir / "loop-report.json"));
  for (const char* k : {"error_before", "error_after", "peak_error_before", "peak_error_after",
                        "residual_region", "effect_added", "effect_parameters", "runs", "wall_time_s"})
    EXPECT_TRUE(r.contains(k)) << k;
  std::printf("%s: %s, error %.2f -> %.2f %%, peak error %+.2f -> %+.2f %%, %d runs; parameters %s\n",
              tag.c_str(), r["effect_added"].get<std::string>().c_str(), r["error_before"].get<double>(),
              r["error_after"].get<double>(), r["peak_error_before"].get<double>(),
              r["peak_error_after"].get<double>(), r["runs"].get<int>(),
              r["effect_parameters"].dump().c_str());
  return r;
}

TEST(LoopUndeclared, FindsCrackClosureAndRecoversItsApertureAndFraction) {
  // Truth: 15 % of the bonds open, apertures uniform in [0, 1 um], normals about the loading axis
  // (concentration 4: cracks across the load, the ones that close first).
  const Synthetic syn("closure", "open_fraction = 0.15\naperture_max_um = 1.0\nconcentration = 4\n");
  const nlohmann::json r = loop_on(syn, "closure");
  ASSERT_EQ(r["effect_added"], "initial_crack_closure");
  const auto& p = r["effect_parameters"];
  // Tolerances: aperture within 35 %, fraction within a factor 1.6 (the two trade off a little).
  EXPECT_NEAR(p["aperture_max_um"].get<double>(), 1.0, 0.35);
  EXPECT_GT(p["open_fraction"].get<double>(), 0.15 / 1.6);
  EXPECT_LT(p["open_fraction"].get<double>(), 0.15 * 1.6);
  EXPECT_LE(r["error_after"].get<double>(), 0.5 * r["error_before"].get<double>());
  EXPECT_LT(std::fabs(r["peak_error_after"].get<double>()), 5.0);
}

TEST(LoopUndeclared, FindsPreExistingDamage) {
  // Truth: 25 % of the bonds broken at random, no aperture.
  const Synthetic syn("damage", "damage_fraction = 0.25\n");
  const nlohmann::json r = loop_on(syn, "damage");
  ASSERT_EQ(r["effect_added"], "pre_existing_random_damage");
  EXPECT_NEAR(r["effect_parameters"]["damage_fraction"].get<double>(), 0.25, 0.12);
  EXPECT_LT(r["error_after"].get<double>(), r["error_before"].get<double>());
}

TEST(LoopUndeclared, AddsNothingWhenThereIsNothingToAdd) {
  const Synthetic syn("plain", "");
  const nlohmann::json r = loop_on(syn, "plain");
  EXPECT_EQ(r["effect_added"], "none");
  EXPECT_EQ(r["error_after"], r["error_before"]);
}

/// `f` must throw, naming `where` (a file, and its line where it has one).
void expect_refused_at(const std::function<void()>& f, const std::string& where, const char* what) {
  try {
    f();
    ADD_FAILURE() << what << " was accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find(where), std::string::npos) << e.what();
  }
}

// --- key-value targets files ------------------------------------------------------------------

KeyTargets targets_of(const std::string& text) {
  // In this process's own folder: ctest runs the tests side by side as separate processes, and
  // two of them writing one file in /tmp made each read the other's text now and then.
  const fs::path p = temp_dir() / "bpm2d_targets_t.toml";
  std::ofstream(p) << text;
  return read_key_targets(p);
}

TEST(LoopTargets, DanbaSample1) {
  const KeyTargets t = targets_of(
      "name = \"d\"\npeak_strength_MPa = 26.05\ncrack_initiation_MPa = 10.1\ncrack_damage_MPa = 18.47\n"
      "closure_strain_pct = 0.172\n");
  EXPECT_NEAR(t.peak_stress, 26.05e6, 1e-6);
  EXPECT_NEAR(t.crack_initiation_stress, 10.1e6, 1e-6);
  EXPECT_NEAR(t.crack_damage_stress, 18.47e6, 1e-6);
  EXPECT_NEAR(t.closure_strain, 0.172e-2, 1e-15);
  EXPECT_TRUE(std::isnan(t.youngs_modulus));
  // Other units are aliases; the report notes each value as the file gave it.
  const KeyTargets u =
      targets_of("peak_strength_kPa = 26050\nyoungs_modulus_MPa = 20000\npeak_strain = 0.003\n");
  EXPECT_DOUBLE_EQ(u.peak_stress, 26.05e6);
  EXPECT_DOUBLE_EQ(u.youngs_modulus, 20e9);
  EXPECT_DOUBLE_EQ(u.peak_strain, 0.003);
  ASSERT_EQ(u.notes.size(), 3u);
  EXPECT_EQ(u.notes[0], "peak_strain = 0.003 (fraction)");
  EXPECT_EQ(u.notes[1], "peak_strength_kPa = 26050 (kPa)");
}

TEST(LoopTargets, Errors) {
  const auto refusal = [](const std::string& text) -> std::string {
    try {
      targets_of(text);
    } catch (const ScenarioError& e) {
      return e.what();
    }
    return {};
  };
  EXPECT_NE(refusal("\n\n\n\n\n\npeak_MPa = 1.0\n").find("bpm2d_targets_t.toml:7:1: unknown key 'peak_MPa'"),
            std::string::npos);
  EXPECT_NE(refusal("\n\npeak_strength = 1.0\n")
                .find(":3:1: unknown key 'peak_strength' \xE2\x80\x94 did you mean"),
            std::string::npos);
  EXPECT_NE(refusal("peak_strength_MPa = 1.0\npeak_strength_kPa = 1000\n").find("given twice"),
            std::string::npos);
  EXPECT_NE(
      refusal("\n\n\ncrack_damage_MPa = -1.0\n").find(":4:20: key 'crack_damage_MPa' must be > 0, got -1"),
      std::string::npos);
  EXPECT_NE(refusal("name = \"x\"\n").find("no target keys"), std::string::npos);
}

TEST(Loop, RefusesBadInputNamingFileAndLine) {
  LoopOptions opt;
  opt.progress = false;
  EXPECT_THROW(run_loop(opt), ScenarioError);  // neither --data nor --targets
  // Each refusal must name the file and line.
  const fs::path t = temp_dir() / "bad_targets.toml";
  std::ofstream(t) << "name = \"x\"\npeak_strength_MPa = 26\ncrack_initation_MPa = 10\n";
  expect_refused_at([&] { read_key_targets(t); }, "bad_targets.toml:3", "a misspelt key");
  const fs::path u = temp_dir() / "bad_targets2.toml";
  std::ofstream(u) << "peak_strength_MPa = \"high\"\n";
  expect_refused_at([&] { read_key_targets(u); }, "bad_targets2.toml:1", "a string value");
  const fs::path csv = temp_dir() / "bad.csv";
  std::ofstream(csv) << "axial_strain,axial_stress_MPa\n0.001,1\n0.002,x\n";
  opt.data = csv;
  expect_refused_at([&] { run_loop(opt); }, "bad.csv:3", "a malformed CSV");
}

}  // namespace
}  // namespace bpm2d

namespace bpm2d {
namespace {

/// A loop of one evaluation per step on an 8 x 16 mm specimen, quiet, into temp_dir()/out.
LoopOptions tiny_loop(const Synthetic& syn, const std::string& out, int max_runs) {
  LoopOptions opt;
  opt.data = syn.data;
  opt.scenario = syn.base.string();
  opt.out_dir = temp_dir() / out;
  opt.seeds = 2;
  opt.max_runs = max_runs;
  opt.fit_iterations = 1;
  opt.before_iterations = 1;
  opt.width_mm = 8;
  opt.height_mm = 16;
  opt.progress = false;
  return opt;
}

TEST(LoopResume, AStoppedLoopGoesOnFromItsKeptRunsToTheSameReport) {
  const Synthetic syn("resume", "open_fraction = 0.15\naperture_max_um = 1.0\n");
  LoopOptions opt = tiny_loop(syn, "out_resume", 12);
  nlohmann::json first = run_loop(opt);
  // The loop's runs and its calibration's.
  const auto kept_files = [&] {
    std::vector<fs::path> files;
    for (const auto& e : fs::recursive_directory_iterator(opt.out_dir))
      if (e.path().extension() == ".run") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    return files;
  };
  const std::vector<fs::path> files = kept_files();
  const fs::path kept = opt.out_dir / "kept_runs";
  ASSERT_TRUE(fs::exists(opt.out_dir / "calibration" / "kept_runs"));
  ASSERT_GE(files.size(), 6u);
  // As a stop leaves it: some runs never finished (gone), one file damaged (a flipped byte).
  for (std::size_t i = 0; i < files.size(); i += 2) fs::remove(files[i]);
  {
    std::string bytes = test::slurp(files[1]);
    bytes[bytes.size() - 3] ^= 0x01;
    std::ofstream(files[1], std::ios::binary) << bytes;
  }
  std::vector<fs::file_time_type> stamps;
  for (std::size_t i = 3; i < files.size(); i += 2) stamps.push_back(fs::last_write_time(files[i]));
  ASSERT_FALSE(stamps.empty());
  opt.resume = true;
  nlohmann::json resumed = run_loop(opt);
  // The intact kept runs were taken, not run again (a run is kept, rewritten, when it has run).
  for (std::size_t i = 3, k = 0; i < files.size(); i += 2, ++k)
    EXPECT_EQ(fs::last_write_time(files[i]), stamps[k]) << files[i];
  first.erase("wall_time_s");
  resumed.erase("wall_time_s");
  EXPECT_EQ(resumed.dump(), first.dump());
  EXPECT_EQ(kept_files(), files);  // the missing and the damaged ones were run again and kept
  // Without --resume nothing is taken: the folder starts empty.
  opt.resume = false;
  const KeptRuns fresh(kept, false);
  EXPECT_TRUE(fs::is_empty(kept));
}

TEST(LoopReplot, RedrawsTheFigureFromTheFolderAndRefusesWhatIsMissing) {
  const Synthetic syn("replot", "open_fraction = 0.15\naperture_max_um = 1.0\n");
  const LoopOptions opt = tiny_loop(syn, "out_replot", 8);
  run_loop(opt);
  const fs::path png = opt.out_dir / "loop.png";
  ASSERT_TRUE(fs::exists(png)) << "the loop drew no figure";
  fs::remove(png);
  replot_loop(opt.out_dir);
  ASSERT_TRUE(fs::exists(png));
  EXPECT_EQ(test::slurp(png).substr(1, 3), "PNG");
  expect_refused_at([&] { replot_loop(temp_dir() / "no_such_loop"); }, "loop-report.json",
                    "a folder with no report");
  {  // a curve cut short
    std::ofstream(opt.out_dir / "after_seed1.csv")
        << "axial_strain,lateral_strain,axial_stress_MPa\n0.001,x\n";
  }
  expect_refused_at([&] { replot_loop(opt.out_dir); }, "after_seed1.csv:2", "a malformed curve");
}

}  // namespace
}  // namespace bpm2d
