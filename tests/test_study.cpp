// Parametric studies and the calibration file: parsing errors and a tiny study end to end.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/calibrate.h"
#include "app/loop.h"
#include "app/output.h"
#include "app/plot.h"
#include "app/run.h"
#include "app/study.h"
#include "core/world.h"
#include "lab/platen_test.h"
#include "lab/summary.h"
#include "lab/summary_metrics.h"
#include "scenario/scenario.h"
#include "scenario/scenario_schema.h"

namespace bpm2d {
namespace {

namespace fs = std::filesystem;

fs::path write_file(const std::string& name, const std::string& text) {
  const fs::path d = fs::temp_directory_path() / ("bpm2d_study_" + std::to_string(::getpid()));
  fs::create_directories(d);
  std::ofstream(d / name) << text;
  return d / name;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return {};
}

TEST(Study, BadKeysAreRefusedWithFileAndLine) {
  const fs::path f =
      write_file("bad.toml",
                 "[study]\nname = \"s\"\nbase = \"small_ucs\"\nmetrics = [\"peak_strength_MPa\"]\n"
                 "x_keys = [\"material.Ec_Gpa\"]\nx_values = [1, 2]\n");
  const std::string e = error_of([&] { load_study(f); });
  EXPECT_NE(e.find("bad.toml:5"), std::string::npos) << e;
  EXPECT_NE(e.find("material.Ec_Gpa"), std::string::npos) << e;
  const fs::path g = write_file("bad2.toml",
                                "[study]\nname = \"s\"\nbase = \"small_ucs\"\nmetrics = [\"peak\"]\n"
                                "x_keys = [\"material.Ec_GPa\"]\nx_values = [1, 2]\n");
  EXPECT_NE(error_of([&] { load_study(g); }).find("unknown metric 'peak'"), std::string::npos);
  const fs::path h = write_file("bad3.toml", "[study]\nname = \"s\"\nbase = \"small_ucs\"\nseeds = 0\n");
  EXPECT_NE(error_of([&] { load_study(h); }).find("bad3.toml:4"), std::string::npos);
}

bool is_biaxial_metric(std::string_view name) {
  return name == "confining_stress_MPa" || name == "confinement_error_max" ||
         name == "peak_axial_stress_MPa" || name == "residual_strength_MPa";
}

TEST(Study, EveryMetricIsReadFromTheSummaryARunWrites) {
  // A small uniaxial run's summary.json gives every metric but the Brazilian ones a number; a
  // Brazilian disk's gives those too. The derived ones are what their definitions say.
  Scenario s = builtin_scenario("small_ucs");
  World w;
  build_specimen(w, s);
  const nlohmann::json j = summary_json(w, run_platen_test(w, s.test));
  for (const SummaryMetric& m : summary_metrics()) {
    SCOPED_TRACE(std::string(m.name));
    EXPECT_FALSE(m.what.empty());
    EXPECT_FALSE(m.unit.empty());
    const bool brazilian =
        m.name.find("brazilian") != std::string_view::npos || m.name == "tensile_strength_MPa";
    EXPECT_EQ(std::isfinite(m.of(j)), !brazilian && !is_biaxial_metric(m.name));
    if (j.contains(std::string(m.name)) && j[std::string(m.name)].is_number()) {
      EXPECT_EQ(m.of(j), j[std::string(m.name)].get<double>());
    }
  }
  const double t = j["cracks_tension"].get<double>(), sh = j["cracks_shear"].get<double>();
  ASSERT_GT(t + sh, 0.0);
  EXPECT_EQ(find_summary_metric("tension_crack_fraction")->of(j), t / (t + sh));
  EXPECT_EQ(find_summary_metric("crack_damage_volumetric_over_peak")->of(j),
            j["crack_damage_volumetric_MPa"].get<double>() / j["peak_strength_MPa"].get<double>());
  EXPECT_EQ(find_summary_metric("crack_damage_estimator_high_over_peak")->of(j),
            j["crack_damage_estimator_range_over_peak"][1].get<double>());
  EXPECT_EQ(find_summary_metric("crack_damage_single_onset")->of(j),
            j["crack_damage_single_onset"].get<bool>() ? 1.0 : 0.0);
  // The summary's definitions of these metrics are the table's.
  EXPECT_EQ(j["definitions"]["youngs_modulus_GPa"].get<std::string>(),
            summary_metric_what("youngs_modulus_GPa"));
  nlohmann::json disk = j;
  disk["brazilian_split"] = {{"band_fraction", 0.75}, {"through_centre", true}};
  EXPECT_EQ(find_summary_metric("brazilian_split_band_fraction")->of(disk), 0.75);
  EXPECT_EQ(find_summary_metric("brazilian_split_through_centre")->of(disk), 1.0);
  EXPECT_EQ(find_summary_metric("no_such_metric"), nullptr);
  EXPECT_NE(unknown_summary_metric("peak_strength_mpa").find("did you mean 'peak_strength_MPa'?"),
            std::string::npos);
  EXPECT_NE(unknown_summary_metric("zzz").find("the metrics are youngs_modulus_GPa, "), std::string::npos);
  // A biaxial run's summary gives its own metrics a number too: sigma_1 at the peak is the
  // deviatoric peak plus sigma_3 there, and the confinement is the one asked for.
  s.test.kind = TestKind::Biaxial;
  s.test.confining_stress = 2e6;
  World bw;
  build_specimen(bw, s);
  const nlohmann::json b = summary_json(bw, run_platen_test(bw, s.test));
  for (const SummaryMetric& m : summary_metrics())
    if (is_biaxial_metric(m.name)) {
      EXPECT_TRUE(std::isfinite(m.of(b))) << m.name;
    }
  EXPECT_EQ(find_summary_metric("confining_stress_MPa")->of(b), 2.0);
  EXPECT_NEAR(b["peak_axial_stress_MPa"].get<double>(),
              b["peak_strength_MPa"].get<double>() + b["lateral_stress_at_peak_MPa"].get<double>(), 1e-9);
  EXPECT_EQ(b["definitions"]["confinement_error_max"].get<std::string>(),
            summary_metric_what("confinement_error_max"));
}

TEST(Study, OverridesKeepTheKeyTypeAndAreValidated) {
  const fs::path f =
      write_file("ok.toml",
                 "[study]\nname = \"s\"\nbase = \"small_ucs\"\nmetrics = [\"peak_strength_MPa\"]\n"
                 "x_keys = [\"solver.fix_rotation\", \"specimen.min_contacts\"]\nx_values = [1]\n"
                 "[set]\n\"material.Ec_GPa\" = 12.5\n");
  const StudySpec spec = load_study(f);
  EXPECT_DOUBLE_EQ(spec.base.material.Ec, 12.5e9);
  const Scenario v = study_variant(spec, {{"solver.fix_rotation", 1.0}, {"specimen.min_contacts", 2.0}}, 9);
  EXPECT_TRUE(v.solver.fix_rotation);
  EXPECT_EQ(v.specimen.min_contacts, 2);
  EXPECT_EQ(v.seed, 9u);
  // An override out of range is refused like a scenario file would be.
  EXPECT_NE(error_of([&] {
              study_variant(spec, {{"specimen.porosity", 1.5}}, 1);
            }).find("porosity"),
            std::string::npos);
}

TEST(Study, TypedOverridesEqualTheScenarioFileWithThoseValues) {
  // The typed path (with_overrides on a Scenario) gives, field by field, the scenario a file with
  // the same keys would: a real in its key's units (and an alias in its own), an integer, a boolean.
  const Scenario base = builtin_scenario("danba_calibrated_sample1_ucs");
  const std::vector<std::pair<std::string, double>> set = {{"material.pb_tensile_MPa", 27.3},
                                                           {"joint_material.pb_kn_Pa_m", 4.1e12},
                                                           {"specimen.min_contacts", 2.0},
                                                           {"solver.body_scaling", 0.0},
                                                           {"clump_material.emod", 40e9}};
  const Scenario typed = with_overrides(base, set, "typed");
  const Scenario by_file = with_assignments(
      base, {"material.pb_tensile_MPa=27.3", "joint_material.pb_kn_Pa_m=4.1e12", "specimen.min_contacts=2",
             "solver.body_scaling=false", "clump_material.Ec_GPa=40"});
  EXPECT_EQ(scenario_to_toml(typed), scenario_to_toml(by_file));
  EXPECT_EQ(typed.material.pb_tensile.mean, 27.3e6);
  EXPECT_EQ(typed.clump_material.Ec, 40e9);
  EXPECT_EQ(typed.source, "typed");
  // The number read back is the one set, in the key's units (an alias in its own).
  EXPECT_EQ(number_in_scenario(typed, "material.pb_tensile_MPa"), 27.3);
  EXPECT_EQ(number_in_scenario(typed, "clump_material.emod"), 40e9);
  EXPECT_EQ(number_in_scenario(typed, "solver.body_scaling"), 0.0);
  // Refused as a file would be: a value out of range, a key that is none, a text key, and the
  // whole-scenario checks (a specimen narrower than its particles).
  const auto refusal = [&](const std::vector<std::pair<std::string, double>>& set) {
    return error_of([&] { with_overrides(base, set, "t"); });
  };
  EXPECT_NE(refusal({{"specimen.porosity", 1.5}}).find("specimen.porosity"), std::string::npos);
  EXPECT_NE(refusal({{"specimen.widht_mm", 7}}).find("unknown key"), std::string::npos);
  EXPECT_NE(refusal({{"test.kind", 1}}).find("takes text"), std::string::npos);
  EXPECT_NE(refusal({{"specimen.width_mm", 0.5}}).find("t: "), std::string::npos);
  EXPECT_THROW(number_in_scenario(base, "test.kind"), ScenarioError);
}

TEST(Study, CommandLineAssignmentsSetKeysOrNameWhatIsWrong) {
  const Scenario base = builtin_scenario("small_ucs");
  const Scenario s = with_assignments(
      base, {"specimen.remove_loose_grains=true", "specimen.width_mm=7.5", "specimen.min_contacts=2"});
  EXPECT_TRUE(s.specimen.remove_loose_grains);
  EXPECT_DOUBLE_EQ(s.specimen.width, 7.5e-3);
  EXPECT_EQ(s.specimen.min_contacts, 2);
  EXPECT_EQ(s.name, base.name);
  EXPECT_NE(s.source.find("--set"), std::string::npos) << s.source;
  EXPECT_NE(error_of([&] {
              with_assignments(base, {"specimen.widht_mm=7"});
            }).find("did you mean 'specimen.width_mm'"),
            std::string::npos);
  EXPECT_NE(error_of([&] { with_assignments(base, {"specimen.width_mm=7mm"}); }).find("must be a number"),
            std::string::npos);
  EXPECT_NE(error_of([&] { with_assignments(base, {"specimen.width_mm"}); }).find("expected KEY=VALUE"),
            std::string::npos);
  EXPECT_NE(error_of([&] { with_assignments(base, {"specimen.porosity=1.5"}); }).find("porosity"),
            std::string::npos);
  // Text values, and a PFC alias in place of its key (in its own unit, Pa).
  const Scenario t = with_assignments(base, {"flat_joint.scope=matrix", "material.emod=20e9", "seed=11"});
  EXPECT_EQ(t.flat_joint.scope, FlatJointScope::Matrix);
  EXPECT_DOUBLE_EQ(t.material.Ec, 20e9);
  EXPECT_EQ(t.seed, 11u);
}

TEST(Study, FiguresThatCannotBeDrawnAreAnErrorAfterTheResultsAreWritten) {
  const fs::path f =
      write_file("nofig.toml",
                 "[study]\nname = \"nofig\"\nbase = \"small_ucs\"\nseeds = 1\njobs = 1\n"
                 "metrics = [\"youngs_modulus_GPa\"]\nx_keys = [\"material.Ec_GPa\"]\n"
                 "x_values = [10]\n[set]\n\"specimen.width_mm\" = 6\n\"specimen.height_mm\" = 12\n");
  const fs::path out = f.parent_path() / "nofig_out";
  fs::remove_all(out);
  // No gnuplot on the PATH while the study runs.
  const std::string path = std::getenv("PATH") ? std::getenv("PATH") : "";
  ::setenv("PATH", "/nonexistent", 1);
  std::string error;
  try {
    run_study(load_study(f), out, false);
  } catch (const FigureFailed& e) {
    error = e.what();
  }
  ::setenv("PATH", path.c_str(), 1);
  EXPECT_NE(error.find("1 figure(s) not drawn"), std::string::npos) << error;
  EXPECT_TRUE(fs::exists(out / "runs.csv"));
  EXPECT_TRUE(fs::exists(out / "summary.csv"));
  EXPECT_FALSE(fs::exists(out / "youngs_modulus_GPa.png"));
}

TEST(Study, TinySweepWritesRunsSummaryAndFigure) {
  const fs::path f = write_file(
      "tiny.toml",
      "[study]\nname = \"tiny\"\nbase = \"small_ucs\"\nseeds = 2\njobs = 2\n"
      "metrics = [\"youngs_modulus_GPa\"]\nx_keys = [\"material.Ec_GPa\", \"material.pb_Ec_GPa\"]\n"
      "x_values = [10, 20]\n[set]\n\"specimen.width_mm\" = 6\n\"specimen.height_mm\" = 12\n");
  const fs::path out = f.parent_path() / "tiny_out";
  run_study(load_study(f), out, false);
  std::ifstream runs(out / "runs.csv");
  std::string line;
  int n = 0;
  while (std::getline(runs, line)) ++n;
  EXPECT_EQ(n, 1 + 2 * 2);
  std::ifstream sum(out / "summary.csv");
  std::getline(sum, line);
  double e10 = 0, e20 = 0;
  for (double* e : {&e10, &e20}) {
    std::getline(sum, line);
    std::stringstream ss(line);
    std::string cell;
    for (int c = 0; c < 4; ++c) std::getline(ss, cell, ',');
    *e = std::stod(cell);
  }
  EXPECT_NEAR(e20 / e10, 2.0, 0.1);  // the assembly modulus is proportional to the micro moduli
  EXPECT_TRUE(fs::exists(out / "youngs_modulus_GPa.png"));
}

TEST(Study, XRowsGiveEachPointOneValuePerKey) {
  const std::string head =
      "[study]\nname = \"rows\"\nbase = \"small_ucs\"\nseeds = 1\njobs = 2\nkeep_runs = true\n"
      "metrics = [\"peak_strength_MPa\"]\nx_keys = [\"material.Ec_GPa\", \"material.pb_tensile_MPa\"]\n";
  const std::string set = "[set]\n\"specimen.width_mm\" = 6\n\"specimen.height_mm\" = 12\n";
  EXPECT_NE(error_of([&] {
              load_study(write_file("rows_both.toml", head + "x_values = [1]\nx_rows = [[10, 20]]\n"));
            }).find("rows_both.toml:9:12: give either 'study.x_values' or 'study.x_rows', not both"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              load_study(write_file("rows_short.toml", head + "x_rows = [[10, 20], [12]]\n"));
            }).find("rows_short.toml:9:21: each row of 'study.x_rows' must hold one number per x key (2)"),
            std::string::npos);
  const fs::path f = write_file("rows.toml", head + "x_rows = [[10, 20], [12, 30]]\n" + set);
  const StudySpec spec = load_study(f);
  ASSERT_EQ(spec.x_values, (std::vector<double>{10, 12}));
  const fs::path out = f.parent_path() / "rows_out";
  fs::remove_all(out);
  run_study(spec, out, false);
  // Each point's run carries its own pair; the x axis (and the folder name) is the first column.
  for (const auto& [x, strength] : {std::pair<int, double>{10, 20e6}, {12, 30e6}}) {
    const Scenario s =
        load_scenario_file(out / "runs" / ("x" + std::to_string(x) + "_seed1") / "scenario.toml");
    EXPECT_DOUBLE_EQ(s.material.Ec, x * 1e9);
    EXPECT_DOUBLE_EQ(s.material.pb_tensile.mean, strength);
  }
}

TEST(Study, KeepRunsWritesEachRunAndItsCrackCurves) {
  const fs::path bad =
      write_file("keep_bad.toml",
                 "[study]\nname = \"k\"\nbase = \"small_ucs\"\nmetrics = [\"peak_strength_MPa\"]\n"
                 "x_keys = [\"material.Ec_GPa\"]\nx_values = [10]\nkeep_runs = \"yes\"\n");
  EXPECT_NE(error_of([&] {
              load_study(bad);
            }).find("keep_bad.toml:7:1: key 'study.keep_runs' must be a boolean (true or false), got"),
            std::string::npos);
  const fs::path f =
      write_file("keep.toml",
                 "[study]\nname = \"keep\"\nbase = \"small_ucs\"\nseeds = 2\njobs = 2\nkeep_runs = true\n"
                 "metrics = [\"peak_strength_MPa\"]\nx_keys = [\"material.Ec_GPa\"]\nx_values = [10]\n"
                 "[set]\n\"specimen.width_mm\" = 6\n\"specimen.height_mm\" = 12\n");
  const fs::path out = f.parent_path() / "keep_out";
  fs::remove_all(out);
  run_study(load_study(f), out, false);
  std::ifstream runs(out / "runs.csv");
  std::string line;
  std::getline(runs, line);
  for (int seed : {1, 2}) {
    ASSERT_TRUE(std::getline(runs, line));
    const double peak = std::stod(line.substr(line.rfind(',') + 1));
    const fs::path dir = out / "runs" / ("x10_seed" + std::to_string(seed));
    std::ifstream js(dir / "summary.json");
    const nlohmann::json j = nlohmann::json::parse(js);
    EXPECT_NEAR(j.at("peak_strength_MPa").get<double>(), peak, 1e-5 * peak) << "seed " << seed;
    EXPECT_EQ(j.at("seed").get<int>(), seed);
    std::ifstream series(dir / "series.csv");
    int rows = 0;
    while (std::getline(series, line)) ++rows;
    EXPECT_GT(rows, 50);
    EXPECT_TRUE(fs::exists(dir / "cracks.csv"));
  }
  // The curve file: a curve block per seed, each ending at (1, 1), the peak.
  std::ifstream dat(out / "runs" / "crack_curves_x10.dat");
  std::string previous;
  int seeds = 0, ends_at_peak = 0;
  while (std::getline(dat, line)) {
    if (line.rfind("# seed", 0) == 0) ++seeds;
    if (line.empty() && previous == "1 1") ++ends_at_peak;
    previous = line;
  }
  EXPECT_EQ(seeds, 2);
  EXPECT_EQ(ends_at_peak, 2);
  EXPECT_TRUE(fs::exists(out / "runs" / "crack_curves_x10.png"));
  // A kept run is replayed bit for bit from its own scenario.toml (with its figures this time).
  RunOptions opt;
  opt.out_dir = out / "replay";
  opt.progress = false;
  opt.figures = true;
  opt.captures = false;
  run_scenario(load_scenario_file(out / "runs" / "x10_seed2" / "scenario.toml"), opt);
  auto text_of = [](const fs::path& p) {
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  EXPECT_EQ(text_of(out / "replay" / "summary.json"), text_of(out / "runs" / "x10_seed2" / "summary.json"));

  // Cracks by kind per tenth of the peak: every crack up to the peak, once (the study sums both
  // seeds; the replayed run, with figures, writes its own).
  auto kinds_total = [&](const fs::path& csv, int& tenths) {
    std::ifstream kinds(csv);
    long total = 0;
    tenths = 0;
    while (std::getline(kinds, line)) {
      if (line.empty() || line[0] == '#' || line.rfind("stress_from", 0) == 0) continue;
      ++tenths;
      total += std::stol(line.substr(line.rfind(',') + 1));
    }
    return total;
  };
  auto at_peak_of = [&](int seed) {
    std::ifstream js(out / "runs" / ("x10_seed" + std::to_string(seed)) / "summary.json");
    return nlohmann::json::parse(js).at("cracks_at_peak").get<long>();
  };
  int tenths = 0;
  EXPECT_EQ(kinds_total(out / "runs" / "crack_kinds_x10.csv", tenths), at_peak_of(1) + at_peak_of(2));
  EXPECT_EQ(tenths, 10);
  EXPECT_GT(at_peak_of(2), 0);
  EXPECT_TRUE(fs::exists(out / "runs" / "crack_kinds_x10.png"));
  EXPECT_EQ(kinds_total(out / "replay" / "crack_kinds.csv", tenths), at_peak_of(2));
  EXPECT_TRUE(fs::exists(out / "replay" / "crack_kinds.png"));
  // --replot writes the same tables again from the kept runs, and the curves from their series.
  const std::string runs_csv = text_of(out / "runs.csv"), summary_csv = text_of(out / "summary.csv");
  const std::string curves = text_of(out / "runs" / "crack_curves_x10.dat");
  fs::remove(out / "runs.csv");
  fs::remove(out / "summary.csv");
  fs::remove(out / "runs" / "crack_curves_x10.dat");
  fs::remove(out / "runs" / "crack_curves_x10.png");
  replot_study(load_study(f), out);
  EXPECT_EQ(text_of(out / "runs.csv"), runs_csv);
  EXPECT_EQ(text_of(out / "summary.csv"), summary_csv);
  EXPECT_TRUE(fs::exists(out / "runs" / "crack_curves_x10.png"));
  // The series are read back from 9 significant digits: the curves keep their points.
  auto lines = [](const std::string& t) { return std::count(t.begin(), t.end(), '\n'); };
  EXPECT_EQ(lines(text_of(out / "runs" / "crack_curves_x10.dat")), lines(curves));
  // A missing run, a malformed series and a study without kept runs are named.
  fs::remove(out / "runs" / "x10_seed2" / "summary.json");
  EXPECT_NE(error_of([&] { replot_study(load_study(f), out); }).find("x10_seed2/summary.json"),
            std::string::npos);
  {
    std::ofstream bad(out / "runs" / "x10_seed1" / "series.csv", std::ios::app);
    bad << "12,0.5,oops\n";
  }
  const int bad_line = static_cast<int>(lines(text_of(out / "runs" / "x10_seed1" / "series.csv")));
  std::string bad_series;
  try {
    read_series_csv(out / "runs" / "x10_seed1" / "series.csv");
  } catch (const std::runtime_error& e) {
    bad_series = e.what();
  }
  EXPECT_NE(bad_series.find("series.csv:" + std::to_string(bad_line) + ": expected 11 numbers"),
            std::string::npos)
      << bad_series;
  {
    std::ofstream bad(out / "runs" / "x10_seed1" / "cracks.csv", std::ios::app);
    bad << "1,2,3\n";
  }
  fs::copy_file(out / "runs" / "x10_seed1" / "summary.json", out / "runs" / "x10_seed2" / "summary.json");
  fs::copy_file(out / "runs" / "x10_seed2" / "series.csv", out / "runs" / "x10_seed1" / "series.csv",
                fs::copy_options::overwrite_existing);
  std::string bad_cracks;
  try {
    replot_study(load_study(f), out);
  } catch (const std::runtime_error& e) {
    bad_cracks = e.what();
  }
  EXPECT_NE(bad_cracks.find("x10_seed1/cracks.csv:"), std::string::npos) << bad_cracks;
  EXPECT_NE(bad_cracks.find(": expected a crack row"), std::string::npos) << bad_cracks;
  const fs::path unkept =
      write_file("unkept.toml",
                 "[study]\nname = \"u\"\nbase = \"small_ucs\"\nmetrics = [\"peak_strength_MPa\"]\n"
                 "x_keys = [\"material.Ec_GPa\"]\nx_values = [10]\n");
  EXPECT_NE(error_of([&] {
              replot_study(load_study(unkept), out);
            }).find("unkept.toml: --replot needs the kept runs"),
            std::string::npos);
}

TEST(Calibration, FileErrorsNameFileLineKey) {
  const fs::path f =
      write_file("cal.toml",
                 "[calibrate]\nname = \"c\"\nbase = \"small_ucs\"\nmodulus_keys = [\"material.Ec\"]\n"
                 "ratio_keys = []\nstrength_keys = []\nstd_keys = []\n[targets]\nyoungs_modulus_GPa = 20\n");
  const std::string e = error_of([&] { load_calibration(f); });
  EXPECT_NE(e.find("cal.toml:4"), std::string::npos) << e;
  const fs::path g =
      write_file("cal2.toml",
                 "[calibrate]\nname = \"c\"\nbase = \"small_ucs\"\nmodulus_keys = []\n"
                 "ratio_keys = []\nstrength_keys = []\nstd_keys = []\n[targets]\nstrength = 20\n");
  EXPECT_NE(error_of([&] { load_calibration(g); }).find("cal2.toml:9:1: unknown key 'targets.strength'"),
            std::string::npos);
  const fs::path h = write_file("cal3.toml",
                                "[calibrate]\nname = \"c\"\nbase = \"small_ucs\"\nmodulus_keys = []\n"
                                "ratio_keys = []\nstrength_keys = []\nstd_keys = []\n[targets]\n"
                                "peak_strength_MPa = 20\n[tolerance]\npeak_strength_mpa = 0.1\n");
  EXPECT_NE(error_of([&] { load_calibration(h); })
                .find("cal3.toml:11:1: unknown key 'tolerance.peak_strength_mpa' \xE2\x80\x94 did you mean "
                      "'tolerance.peak_strength_MPa'?"),
            std::string::npos);
}

TEST(Calibration, ASecondOrientationIsReadAndItsMistakesPlaced) {
  const std::string head =
      "[calibrate]\nname = \"c\"\nbase = \"biotite_joints_ucs\"\nmodulus_keys = "
      "[\"joint_material.pb_kn_Pa_m\"]\n"
      "ratio_keys = []\nstrength_keys = [\"material.pb_tensile_MPa\"]\nstd_keys = []\n[targets]\n"
      "youngs_modulus_GPa = 20\npeak_strength_MPa = 27\n";
  const fs::path ok =
      write_file("two.toml", head +
                                 "[second]\ndip_deg = 90\nmodulus_keys = [\"material.Ec_GPa\"]\n"
                                 "strength_keys = [\"joint_material.pb_tensile_MPa\"]\n"
                                 "[second_targets]\nyoungs_modulus_GPa = 24\npeak_strength_MPa = 21\n"
                                 "[second_tolerance]\npeak_strength_MPa = 0.03\n");
  const CalibrationSpec spec = load_calibration(ok);
  ASSERT_EQ(spec.second.at.size(), 1u);
  EXPECT_EQ(spec.second.at[0].first, "joint.dip_deg");
  EXPECT_EQ(spec.second.at[0].second, 90.0);
  EXPECT_EQ(spec.second.targets.at("peak_strength_MPa"), 21.0);
  EXPECT_EQ(spec.second.tolerance.at("peak_strength_MPa"), 0.03);
  EXPECT_EQ(spec.second.tolerance.at("youngs_modulus_GPa"), 0.05);  // the default
  // No angle, a target without its keys, and one key in two groups: all three, placed.
  const fs::path bad =
      write_file("two_bad.toml", head +
                                     "[second]\nmodulus_keys = [\"material.pb_tensile_MPa\"]\n"
                                     "[second_targets]\nyoungs_modulus_GPa = 24\npeak_strength_MPa = 21\n");
  const std::string e = error_of([&] { load_calibration(bad); });
  EXPECT_NE(e.find("[second] needs dip_deg"), std::string::npos) << e;
  EXPECT_NE(e.find("two_bad.toml:15:21: the target peak_strength_MPa needs its keys: second.strength_keys"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("two_bad.toml:12:16: 'material.pb_tensile_MPa' is in calibrate.strength_keys and "
                   "second.modulus_keys"),
            std::string::npos)
      << e;
  // A second target is reached together with the same one at the base: alone it is refused.
  const fs::path alone =
      write_file("two_alone.toml",
                 "[calibrate]\nname = \"c\"\nbase = \"biotite_joints_ucs\"\nmodulus_keys = []\n"
                 "ratio_keys = []\nstrength_keys = [\"material.pb_tensile_MPa\"]\nstd_keys = []\n"
                 "[targets]\npeak_strength_MPa = 27\n[second]\ndip_deg = 90\n"
                 "modulus_keys = [\"material.Ec_GPa\"]\n[second_targets]\nyoungs_modulus_GPa = 24\n");
  EXPECT_NE(
      error_of([&] { load_calibration(alone); })
          .find("two_alone.toml:14:22: the target youngs_modulus_GPa is reached together with the same one "
                "at the base: it needs [targets] youngs_modulus_GPa and calibrate.modulus_keys"),
      std::string::npos)
      << error_of([&] { load_calibration(alone); });
  // A second orientation's target that is not one of its two is a typo.
  const fs::path typo =
      write_file("two_typo.toml", head + "[second]\ndip_deg = 90\n[second_targets]\npoisson_ratio = 0.3\n");
  EXPECT_NE(error_of([&] {
              load_calibration(typo);
            }).find("two_typo.toml:14:1: unknown key 'second_targets.poisson_ratio'"),
            std::string::npos);
}

// A study file is read by the scenario's key engine: every problem at once, in file order, each
// with file:line:col and a near miss; [set] is read as scenario keys, its refusals placed in the
// study file.
TEST(Study, EveryProblemOfAStudyFileIsListedWithItsPlace) {
  const fs::path f = write_file("many.toml",
                                "[study]\nname = \"s\"\nbase = \"small_ucs\"\nseeds = 0\n"  // line 4
                                "metrics = [\"peak_strength_MPa\"]\nx_keys = [\"material.Ec_GPa\"]\n"
                                "x_values = [1, 2]\nkeep_rns = true\n"  // line 8
                                "[set]\n\"material.mu\" = -1\n\"test.kind\" = \"ucs\"\n");
  const std::string e = error_of([&] { load_study(f); });
  EXPECT_NE(e.find("many.toml:4:9: key 'study.seeds' must be >= 1, got 0"), std::string::npos) << e;
  EXPECT_NE(
      e.find("many.toml:8:1: unknown key 'study.keep_rns' \xE2\x80\x94 did you mean 'study.keep_runs'?"),
      std::string::npos)
      << e;
  EXPECT_LT(e.find("many.toml:4:9"), e.find("many.toml:8:1")) << e;
  // A study's name names its output folder: the scenario's rule keeps it inside captures/.
  const fs::path n =
      write_file("name.toml",
                 "[study]\nname = \"../out\"\nbase = \"small_ucs\"\n"
                 "metrics = [\"peak_strength_MPa\"]\nx_keys = [\"material.Ec_GPa\"]\nx_values = [1]\n");
  EXPECT_NE(
      error_of([&] {
        load_study(n);
      }).find("name.toml:2:8: key 'study.name' may only hold letters, digits, '_' and '-', got \"../out\""),
      std::string::npos);
  // Once [study] reads, [set] is read onto the base: both of its refusals, in the study file.
  const fs::path g = write_file("set.toml",
                                "[study]\nname = \"s\"\nbase = \"small_ucs\"\n"
                                "metrics = [\"peak_strength_MPa\"]\nx_keys = [\"material.Ec_GPa\"]\n"
                                "x_values = [1, 2]\n[set]\n\"material.mu\" = -1\n\"test.kind\" = \"ucs\"\n");
  const std::string s = error_of([&] { load_study(g); });
  EXPECT_NE(s.find("set.toml:8:17: key 'material.mu' must be >= 0, got -1"), std::string::npos) << s;
  EXPECT_NE(s.find("set.toml:9:15: key 'test.kind' must be one of"), std::string::npos) << s;
  // `bpm2d keys` documents the study and calibration keys from the same tables.
  EXPECT_NE(study_keys_markdown().find("| `study.keep_runs` | boolean |"), std::string::npos);
  EXPECT_NE(calibration_keys_markdown().find("| `calibrate.name` | string |  | (required) |"),
            std::string::npos);
}

}  // namespace
// Every study, calibration and targets file in assets/ reads: its keys, metrics and base scenario
// are checked as `bpm2d study`, `calibrate` and `loop` check them, before anything runs.
TEST(AssetFiles, EveryStudyCalibrationAndTargetsFileReads) {
  const std::filesystem::path assets = std::filesystem::path(BPM2D_SOURCE_DIR) / "assets";
  std::size_t studies = 0, calibrations = 0, targets = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(assets / "studies")) {
    if (e.path().extension() != ".toml") continue;
    EXPECT_NO_THROW(load_study(e.path())) << e.path();
    ++studies;
  }
  for (const auto& e : std::filesystem::directory_iterator(assets / "calibration")) {
    EXPECT_NO_THROW(load_calibration(e.path())) << e.path();
    ++calibrations;
  }
  for (const auto& e : std::filesystem::directory_iterator(assets / "targets")) {
    EXPECT_NO_THROW(read_key_targets(e.path())) << e.path();
    ++targets;
  }
  EXPECT_GE(studies, 30u);
  EXPECT_GE(calibrations, 2u);
  EXPECT_GE(targets, 2u);
}

}  // namespace bpm2d
