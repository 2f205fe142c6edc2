// The whole chain on a small specimen: scenario -> genesis -> UCS -> measurements -> files, and the
// command line's handling of a refused scenario.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "app/run.h"
#include "app/subprocess.h"
#include "test_files.h"

namespace bpm2d {
namespace {

namespace fs = std::filesystem;

using test::slurp;
fs::path fresh_dir(const std::string& name) { return test::fresh_dir("e2e_" + name); }

RunReport run_small(const fs::path& dir, int threads = 2) {
  Scenario s = builtin_scenario("small_ucs");
  s.solver.threads = threads;
  s.reference.paper_crack_damage_over_peak = 0.5;  // compared in summary.json; the rest not given
  s.reference.lab_crack_damage_over_peak = 0.6;
  RunOptions opt;
  opt.out_dir = dir;
  opt.progress = false;
  opt.figures = false;
  return run_scenario(s, opt);
}

class SmallUcs : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fresh_dir("a"));
    report_ = new RunReport(run_small(*dir_));
  }
  static void TearDownTestSuite() {
    delete dir_;
    delete report_;
  }
  static fs::path* dir_;
  static RunReport* report_;
};
fs::path* SmallUcs::dir_ = nullptr;
RunReport* SmallUcs::report_ = nullptr;

TEST_F(SmallUcs, WritesEveryOutputWithTheDefinedKeys) {
  for (const char* f : {"series.csv", "cracks.csv", "summary.json", "scenario.toml", "timing.json"})
    EXPECT_TRUE(fs::exists(*dir_ / f)) << f;
  const auto j = nlohmann::json::parse(slurp(*dir_ / "summary.json"));
  for (const char* k :
       {"particles", "youngs_modulus_GPa", "poisson_ratio", "peak_strength_MPa", "crack_initiation_MPa",
        "crack_damage_MPa", "crack_damage_two_segment_MPa", "cracks_tension", "cracks_shear"})
    EXPECT_TRUE(j.contains(k)) << k;
  for (const auto& e : fs::directory_iterator(*dir_))
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << "left a temporary file";
}

TEST_F(SmallUcs, SummaryComparesTheCrackCountWithThePaperAndTheReversalWithTheLaboratory) {
  const auto j = nlohmann::json::parse(slurp(*dir_ / "summary.json"));
  ASSERT_TRUE(j.contains("compared_with_reference")) << j.dump(1);
  const auto& c = j["compared_with_reference"];
  EXPECT_EQ(c.size(), 2u) << c.dump(1);  // only the references given
  const auto& paper = c["paper_crack_damage_over_peak"];
  EXPECT_EQ(paper["reference"].get<double>(), 0.5);
  EXPECT_EQ(paper["crack_damage_over_peak"].get<double>(), j["crack_damage_over_peak"].get<double>());
  EXPECT_NEAR(paper["difference"].get<double>(), j["crack_damage_over_peak"].get<double>() - 0.5, 1e-12);
  const auto& lab = c["laboratory_crack_damage_over_peak"];
  const double reversal =
      j["crack_damage_volumetric_MPa"].get<double>() / j["peak_strength_MPa"].get<double>();
  EXPECT_NEAR(lab["volumetric_reversal_over_peak"].get<double>(), reversal, 1e-12);
  EXPECT_NEAR(lab["difference"].get<double>(), reversal - 0.6, 1e-12);
  // The estimator range holds crack damage; the verdict is there, and its stress only with it.
  const auto range = j["crack_damage_estimator_range_MPa"];
  EXPECT_LE(range[0].get<double>(), j["crack_damage_MPa"].get<double>());
  EXPECT_GE(range[1].get<double>(), j["crack_damage_MPa"].get<double>());
  EXPECT_EQ(j["crack_damage_spread"]["onset_MPa"].is_null(), !j["crack_damage_single_onset"].get<bool>());
  EXPECT_FALSE(j.contains("implausible")) << j["implausible"].dump();
}

TEST_F(SmallUcs, TheCriticalStepIsTrackedDuringLoadingAndStaysAboveTheStep) {
  // The step is set once, at dt_safety = 0.8 times the critical step when loading starts; the
  // estimate is taken again during loading (the neighbour list changes): never below the start's.
  const PlatenTestResult& t = report_->test;
  EXPECT_GE(t.dt_over_critical_max, 0.8 * (1 - 1e-12));
  EXPECT_LT(t.dt_over_critical_max, 1.0);
  const auto j = nlohmann::json::parse(slurp(*dir_ / "summary.json"));
  EXPECT_EQ(j.at("dt_over_critical_max").get<double>(), t.dt_over_critical_max);
  EXPECT_TRUE(j.at("complete").get<bool>());
}

TEST_F(SmallUcs, StressStrainCurveHasPeakAndPostPeakDrop) {
  const PlatenTestResult& t = report_->test;
  EXPECT_EQ(t.stop_reason, "post-peak");
  EXPECT_TRUE(t.metrics.has_peak);
  EXPECT_LT(t.series.back().axial_stress, 0.85 * t.metrics.peak_stress);
  // Table 2 biotite: a plain assembly of E about 20 GPa (paper section 2.2.1); a small specimen
  // is looser at its boundaries, so only a broad band is asserted here.
  EXPECT_GT(t.metrics.youngs_modulus, 10e9);
  EXPECT_LT(t.metrics.youngs_modulus, 30e9);
  EXPECT_GT(t.metrics.poisson_ratio, 0.0);
  EXPECT_GT(t.metrics.peak_stress, 10e6);
  EXPECT_GT(t.metrics.crack_initiation, 0.0);
  EXPECT_LT(t.metrics.crack_initiation, t.metrics.peak_stress);
  EXPECT_GT(t.metrics.cracks_tension + t.metrics.cracks_shear, 0);
}

TEST_F(SmallUcs, CrackLogSharesTheSeriesClockAndCarriesTheLoad) {
  // The n-th crack in cracks.csv is counted by the first series sample whose total reaches n: the
  // same step, and that sample's axial strain and stress.
  const PlatenTestResult& t = report_->test;
  std::istringstream in(slurp(*dir_ / "cracks.csv"));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("step,time_s,axial_strain,axial_stress_MPa,", 0), 0u) << line;
  int n = 0;
  std::size_t si = 0;
  while (std::getline(in, line)) {
    ++n;
    while (si < t.series.size() && t.series[si].cracks() < n) ++si;
    ASSERT_LT(si, t.series.size()) << "crack " << n << " is not counted by any sample";
    const Sample& s = t.series[si];
    std::istringstream row(line);
    std::string step, time, strain, stress;
    std::getline(row, step, ',');
    std::getline(row, time, ',');
    std::getline(row, strain, ',');
    std::getline(row, stress, ',');
    EXPECT_LT(std::stoll(step), s.step) << "crack " << n;
    EXPECT_GE(std::stoll(step), si > 0 ? t.series[si - 1].step : 0) << "crack " << n;
    EXPECT_LE(std::stod(time), s.time * (1 + 1e-8)) << "crack " << n;
    EXPECT_NEAR(std::stod(strain), s.axial_strain, 1e-8 * std::abs(s.axial_strain) + 1e-15) << "crack " << n;
    EXPECT_NEAR(std::stod(stress), s.axial_stress / 1e6, 1e-8 * s.axial_stress / 1e6) << "crack " << n;
  }
  EXPECT_EQ(n, t.series.back().cracks());
  EXPECT_GT(n, 0);
}

TEST_F(SmallUcs, SameSeedGivesIdenticalSummaryAlsoOnOneThread) {
  const fs::path again = fresh_dir("b");
  run_small(again, 1);
  EXPECT_EQ(slurp(*dir_ / "summary.json"), slurp(again / "summary.json"));
  EXPECT_EQ(slurp(*dir_ / "series.csv"), slurp(again / "series.csv"));
}

int run_cli(const std::string& args, std::string& output) {
  const std::string cmd = std::string(BPM2D_TEST_BINARY) + " " + args + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) output += buf;
  const int rc = ::pclose(p);
  return WEXITSTATUS(rc);
}

TEST(Cli, MisspelledKeyIsRefusedWithFileLineKeyAndNothingIsWritten) {
  const fs::path dir = fresh_dir("bad");
  fs::create_directories(dir);
  const fs::path file = dir / "typo.toml";
  std::ofstream(file) << "name = \"typo\"\n[material]\nEc_Gpa = 16.9\n";
  std::string out;
  const int rc = run_cli("run " + file.string() + " --out " + (dir / "out").string(), out);
  EXPECT_EQ(rc, 2);
  EXPECT_NE(out.find("typo.toml:3"), std::string::npos) << out;
  EXPECT_NE(out.find("material.Ec_Gpa"), std::string::npos) << out;
  EXPECT_NE(out.find("material.Ec_GPa"), std::string::npos) << out;  // the suggestion
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(Cli, UnstableFixedTimeStepIsRefusedWithLineAndKeyAndNothingIsWritten) {
  const fs::path dir = fresh_dir("dt");
  fs::create_directories(dir);
  const fs::path file = dir / "fast.toml";
  std::ofstream(file) << "name = \"fast\"\n[specimen]\nwidth_mm = 8\nheight_mm = 16\nRmin_mm = 0.25\n"
                         "[solver]\ndt_s = 1e-5\n";
  std::string out;
  EXPECT_EQ(run_cli("run " + file.string() + " --out " + (dir / "out").string(), out), 2);
  EXPECT_NE(out.find("fast.toml:7"), std::string::npos) << out;
  EXPECT_NE(out.find("solver.dt_s"), std::string::npos) << out;
  EXPECT_NE(out.find("critical time step"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(Cli, EnvelopeFitsTheConfinedPeaksAndDrawsThem) {
  const fs::path dir = fresh_dir("envelope");
  std::string out;
  const int rc =
      run_cli("envelope small_ucs --confinement 0,5 --seeds 2 --out " + (dir / "env").string(), out);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("Mohr-Coulomb: UCS"), std::string::npos) << out;
  const nlohmann::json j = nlohmann::json::parse(slurp(dir / "env" / "envelope.json"));
  EXPECT_EQ(j["runs"].get<int>(), 4);
  // Confinement raises the peak: a positive friction angle, and sigma_ci near the unconfined peaks.
  EXPECT_TRUE(j["mohr_coulomb"]["valid"].get<bool>()) << j.dump(1);
  EXPECT_GT(j["mohr_coulomb"]["friction_angle_deg"].get<double>(), 0.0);
  EXPECT_TRUE(fs::exists(dir / "env" / "envelope.png"));
  EXPECT_TRUE(fs::exists(dir / "env" / "runs" / "x5_seed2" / "summary.json"));
  // Every run was a biaxial test at its confinement.
  const nlohmann::json r = nlohmann::json::parse(slurp(dir / "env" / "runs" / "x5_seed2" / "summary.json"));
  EXPECT_EQ(r["test"].get<std::string>(), "biaxial");
  EXPECT_EQ(r["confining_stress_MPa"].get<double>(), 5.0);
  // held to about 1 % up to the peak (1.3 % here: each wall of this 474-particle specimen touches
  // it at a dozen particles, so one crack near a wall moves its force by that much)
  EXPECT_LT(r["confinement_error_max"].get<double>(), 0.02);
  // A disk or a single confinement is refused before anything runs.
  std::string bad;
  EXPECT_EQ(run_cli("envelope small_ucs --confinement 5 --out " + (dir / "one").string(), bad), 2) << bad;
  EXPECT_NE(bad.find("at least two distinct"), std::string::npos) << bad;
  EXPECT_FALSE(fs::exists(dir / "one"));
}

TEST(Cli, CompareWritesTheResidualReportAndRefusesABadDataFile) {
  const fs::path dir = fresh_dir("compare");
  fs::create_directories(dir);
  // A "measured" curve: linear at 10 GPa with nu 0.2, peak 20 MPa, then a drop.
  {
    std::ofstream f(dir / "lab.csv");
    f << "# synthetic\naxial_strain_pct,lateral_strain_pct,axial_stress_MPa\n";
    for (int i = 0; i <= 40; ++i) f << 0.005 * i << ',' << -0.001 * i << ',' << 0.5 * i << '\n';
    f << 0.21 << ',' << -0.05 << ',' << 15 << '\n';
  }
  std::string out;
  const int rc = run_cli("compare --data " + (dir / "lab.csv").string() + " --scenario small_ucs --out " +
                             (dir / "out").string(),
                         out);
  EXPECT_EQ(rc, 0) << out;
  EXPECT_TRUE(fs::exists(dir / "out" / "residual-report.json"));
  const auto j = nlohmann::json::parse(slurp(dir / "out" / "residual-report.json"));
  EXPECT_GT(j["error_before"].get<double>(), 1.0);  // the 18 GPa model against a 10 GPa "rock"
  EXPECT_FALSE(j["candidates"].empty());
  {
    std::ofstream f(dir / "bad.csv");
    f << "axial_strain,lateral_strain,axial_stress_MPa\n0,0,0\n0.001,x,1\n";
  }
  out.clear();
  EXPECT_NE(run_cli("compare --data " + (dir / "bad.csv").string() + " --scenario small_ucs --out " +
                        (dir / "out2").string(),
                    out),
            0);
  EXPECT_NE(out.find("bad.csv:3"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "out2"));
}

TEST_F(SmallUcs, AnalyzeMeasuresAKeptRunAgainAsItsSummary) {
  std::string out;
  ASSERT_EQ(run_cli("analyze " + dir_->string(), out), 0) << out;
  std::istringstream lines(out);
  std::string header, row;
  std::getline(lines, header);
  std::getline(lines, row);
  EXPECT_EQ(header.rfind("run,peak_strength_MPa,", 0), 0u) << out;
  std::vector<double> v;
  std::istringstream cells(row.substr(row.find(',') + 1));
  for (std::string c; std::getline(cells, c, ',');) v.push_back(std::stod(c));
  ASSERT_EQ(v.size(), 16u) << row;
  // series.csv holds 9 digits and analyze prints 6: the same measurements as summary.json.
  const auto j = nlohmann::json::parse(slurp(*dir_ / "summary.json"));
  EXPECT_NEAR(v[0], j["peak_strength_MPa"].get<double>(), 1e-5 * v[0]);
  EXPECT_NEAR(v[3], j["crack_initiation_over_peak"].get<double>(), 1e-5);
  EXPECT_NEAR(v[4], j["crack_damage_over_peak"].get<double>(), 1e-5);
  EXPECT_NEAR(v[5], j["crack_damage_two_segment_over_peak"].get<double>(), 1e-5);
  // The three-segment fit's bends: the first is crack damage where its rise passes the test.
  EXPECT_LT(v[7], v[8]) << row;
  if (v[9] >= 4.0) {
    EXPECT_NEAR(v[7], v[4], 1e-5) << row;
  }
  // Crack damage's spread over estimators, as summary.json gives it.
  EXPECT_NEAR(v[10], j["crack_damage_estimator_range_over_peak"][0].get<double>(), 1e-5) << row;
  EXPECT_NEAR(v[11], j["crack_damage_estimator_range_over_peak"][1].get<double>(), 1e-5) << row;
  EXPECT_LE(v[10], v[4]);
  EXPECT_GE(v[11], v[4]);
  EXPECT_EQ(v[14] != 0.0, j["crack_damage_single_onset"].get<bool>()) << row;

  // A malformed series.csv: named with its line, and no table printed.
  const fs::path bad = fresh_dir("analyze_bad");
  fs::create_directories(bad);
  std::string text = slurp(*dir_ / "series.csv");
  const std::size_t third = text.find('\n', text.find('\n', text.find('\n') + 1) + 1);
  text.insert(third + 1, "1,2,x\n");
  std::ofstream(bad / "series.csv") << text;
  out.clear();
  EXPECT_NE(run_cli("analyze " + dir_->string() + " " + bad.string(), out), 0);
  EXPECT_NE(out.find((bad / "series.csv").string() + ":4"), std::string::npos) << out;
  EXPECT_EQ(out.find("run,peak_strength_MPa"), std::string::npos) << out;
}

TEST(Cli, UnknownBuiltinAndMissingFileAreClearErrors) {
  std::string out;
  EXPECT_EQ(run_cli("run no_such_scenario", out), 2);
  EXPECT_NE(out.find("biotite_ucs"), std::string::npos) << out;  // lists the built-ins
  out.clear();
  EXPECT_EQ(run_cli("run /nonexistent/x.toml", out), 2);
  EXPECT_NE(out.find("cannot open scenario file"), std::string::npos) << out;
}

}  // namespace
}  // namespace bpm2d

namespace bpm2d {
namespace {

/// Kinetic over strain energy before the peak, at a loading velocity (small_ucs).
double kinetic_ratio_at(double velocity) {
  Scenario s = builtin_scenario("small_ucs");
  s.test.platen_velocity = velocity;
  World w;
  build_specimen(w, s);
  const PlatenTestResult r = run_platen_test(w, s.test);
  std::printf("platen velocity %.3g m/s: kinetic / strain energy before the peak at most %.3g\n", velocity,
              r.kinetic_energy_ratio_max);
  return r.kinetic_energy_ratio_max;
}

TEST(QuasiStatic, TheDefaultLoadingIsQuasiStaticAndFiftyTimesFasterIsNot) {
  // small_ucs loads at 0.02 m/s; 1 m/s is the loading the platen-force mismatch failed to flag.
  const double slow = kinetic_ratio_at(0.02), fast = kinetic_ratio_at(1.0);
  EXPECT_LE(slow, kQuasiStaticRatio);
  EXPECT_GT(fast, kQuasiStaticRatio);
  EXPECT_GT(fast, slow);
}

TEST(Subprocess, AnArgumentIsPassedAsItIsAndNeverRunAsACommand) {
  const fs::path sentinel = fs::temp_directory_path() / "bpm2d_subprocess_ran_a_shell";
  fs::remove(sentinel);
  const std::string arg = "a b; touch " + sentinel.string() + " $(touch " + sentinel.string() + ") 'q'";
  const ProcessResult r = run_program({"printf", "%s", arg});
  ASSERT_TRUE(r.started);
  EXPECT_EQ(r.exit_status, 0);
  EXPECT_EQ(r.output, arg);
  EXPECT_FALSE(fs::exists(sentinel));
  // Into a log file, and the exit status of a program that fails.
  const fs::path log = fs::temp_directory_path() / "bpm2d_subprocess.log";
  const ProcessResult f = run_program({"sh", "-c", "echo out; echo err >&2; exit 3"}, log);
  EXPECT_EQ(f.exit_status, 3);
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), "out\nerr\n");
  fs::remove(log);
  EXPECT_FALSE(run_program({"bpm2d-no-such-program"}).started);
  // What a message shows can be pasted into a shell and means the same argument.
  EXPECT_EQ(command_line_for_display({"mpirun", "-np", "3", "/tmp/a b;c/x.py"}),
            "mpirun -np 3 '/tmp/a b;c/x.py'");
  EXPECT_EQ(command_line_for_display({"it's"}), "'it'\\''s'");
}

}  // namespace
}  // namespace bpm2d
