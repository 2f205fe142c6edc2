// Bad input at the command line, as a table: each case is an argument list, the exit status it
// must get (2: bad input) and a piece of the message it must print; none may write an output
// folder. The cases are what a new user gives by mistake: a folder, a FIFO or an empty file as a
// scenario, a file as the output folder, a --set value the file would refuse.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "test_files.h"

namespace bpm2d {
namespace {

namespace fs = std::filesystem;
using test::fresh_dir;
using test::run_binary;

struct BadInput {
  std::vector<std::string> args;  ///< "@" in an argument is replaced by the fixtures' folder
  const char* message;            ///< must appear in the output
};

// Every case also gets "--out @/out" where the command takes one (run, study, compare, loop,
// calibrate), and that folder must not exist afterwards.
const BadInput kCases[] = {
    // A scenario that is no file, or a file without keys.
    {{"run", "@/folder"}, "scenario file '@/folder' is a directory, not a file"},
    {{"run", "@/fifo"}, "scenario file '@/fifo' is a FIFO (named pipe), not a file"},
    {{"run", "/dev/null"}, "scenario file '/dev/null' is a character device, not a file"},
    {{"run", "@/empty.toml"}, "@/empty.toml: the scenario file holds no keys"},
    {{"run", "@/comments.toml"}, "@/comments.toml: the scenario file holds no keys"},
    {{"run", "@/huge.toml"}, "an input file may have: is it the right file?"},
    {{"run", "@/missing.toml"}, "cannot open scenario file '@/missing.toml'"},
    {{"run", "no_such_scenario"}, "biotite_ucs"},
    {{"run", "@/syntax.toml"}, "@/syntax.toml:1:"},
    {{"run", "@/typo.toml"}, "@/typo.toml:2:1: unknown key 'specimen.widht_mm'"},
    // Huge inputs cost little: a 1 MB key name is cut short (it took 36 s), 100,000 unknown keys
    // print 25 problems and a count (they printed 10 MB in 11 s).
    {{"run", "@/longkey.toml"}, "...' (1000009 characters)"},
    // Geometry that cannot be built as asked.
    {{"run", "danba_calibrated_sample1_ucs", "--set", "clump.radius_spread_mm=0.64"},
     "key 'clump.radius_spread_mm' = 0.64 must be below 'clump.radius_mm' = 0.64"},
    {{"run", "danba_calibrated_sample1_ucs", "--set", "clump.radius_mm=0.2", "--set",
      "clump.radius_spread_mm=0.1"},
     "key 'clump.radius_mm' = 0.2 is below 'specimen.Rmin_mm' = 0.25"},
    {{"run", "danba_calibrated_sample1_ucs", "--set", "joint.spacing_spread_mm=2"},
     "key 'joint.spacing_spread_mm' = 2 must be below 'joint.spacing_mm' = 2"},
    {{"run", "danba_calibrated_sample1_ucs", "--set", "joint.spacing_mm=0.002"},
     "planes, more than 1000 (is it in mm?)"},
    // A PFC name takes Pa: 16.9 is a modulus written in GPa.
    {{"run", "@/emod.toml"}, "@/emod.toml:2:8: key 'material.emod' is in Pa, got 16.9 Pa, which no rock has"},
    {{"run", "small_ucs", "--set", "material.pb_ten=30"},
     "--set 'material.pb_ten=30': key 'material.pb_ten' is in Pa"},
    {{"run", "@/manykeys.toml"}, "@/manykeys.toml: and 99975 more problems (the first 25 are shown)"},
    // An output folder results could not go into (checked before genesis).
    {{"run", "small_ucs", "--out", "@/file.txt"}, "output folder '@/file.txt' is a file, not a folder"},
    {{"run", "small_ucs", "--out", "@/file.txt/sub"}, "'@/file.txt' on its path is a file, not a folder"},
    {{"run", "small_ucs", "--out", "/proc/bpm2d_out"}, "is under /proc"},
    {{"run", "small_ucs", "--out", "/sys/bpm2d_out"}, "is under /sys"},
    // --set takes exactly what a scenario file takes, and names the argument it refuses.
    {{"run", "small_ucs", "--set", "seed=7.5"}, "--set 'seed=7.5': key 'seed' must be an integer, got float"},
    {{"run", "small_ucs", "--set", "seed=true"},
     "--set 'seed=true': key 'seed' must be an integer, got boolean"},
    {{"run", "small_ucs", "--set", "joint.enabled=2"},
     "key 'joint.enabled' must be a boolean (true or false), got integer"},
    {{"run", "small_ucs", "--set", "flat_joint.elements=2.5"},
     "key 'flat_joint.elements' must be an integer, got float"},
    {{"run", "small_ucs", "--set", "specimen.width_mm=7mm"},
     "key 'specimen.width_mm' must be a number, got string"},
    {{"run", "small_ucs", "--set", "flat_joint.scope=matrx"}, "did you mean \"matrix\""},
    {{"run", "small_ucs", "--set", "specimen.widht_mm=7"}, "did you mean 'specimen.width_mm'"},
    {{"run", "small_ucs", "--set", "a b=1"}, "'a b' is not a key path"},
    {{"run", "small_ucs", "--set", "specimen..width_mm=1"}, "is not a key path"},
    {{"run", "small_ucs", "--set", "name=my test"}, "key 'name' may only hold letters"},
    {{"run", "small_ucs", "--set", "seed"}, "--set 'seed': expected KEY=VALUE"},
    {{"run", "small_ucs", "--set", "=3"}, "--set '=3': expected KEY=VALUE"},
    {{"run", "small_ucs", "--set", "seed="}, "--set 'seed=': expected KEY=VALUE"},
    {{"run", "small_ucs", "--set", "specimen.porosity=1.5"},
     "--set 'specimen.porosity=1.5': key 'specimen.porosity'"},
    {{"run", "small_ucs", "--set", "seed=1", "--set", "specimen.width_mm=-3"},
     "--set 'specimen.width_mm=-3'"},
    // The other input files go through the same reader.
    {{"study", "@/folder"}, "study file '@/folder' is a directory, not a file"},
    {{"study", "@/fifo"}, "study file '@/fifo' is a FIFO (named pipe), not a file"},
    {{"study", "@/empty.toml"}, "missing [study] section"},
    {{"study", "@/syntax.toml"}, "@/syntax.toml:1:"},
    {{"calibrate", "@/folder"}, "calibration file '@/folder' is a directory, not a file"},
    {{"calibrate", "/dev/null"}, "calibration file '/dev/null' is a character device, not a file"},
    {{"anisotropy", "--measured", "@/folder", "--predicted", "@/folder"},
     "cannot open study summary '@/folder/summary.csv'"},
    {{"anisotropy", "--measured", "@/typo.toml", "--predicted", "@/folder"},
     "@/typo.toml:1: the header has no column 'angle_deg'"},
    {{"anisotropy", "--measured", "@/angles.csv", "--predicted", "@/folder"},
     "@/angles.csv:3: column 'ucs_MPa' is not a number: \"abc\""},
    {{"compare", "--data", "@/folder", "--scenario", "small_ucs"},
     "measured curve '@/folder' is a directory, not a file"},
    {{"compare", "--data", "@/fifo", "--scenario", "small_ucs"},
     "measured curve '@/fifo' is a FIFO (named pipe), not a file"},
    {{"compare", "--data", "/dev/null", "--scenario", "small_ucs"},
     "measured curve '/dev/null' is a character device"},
    {{"compare", "--data", "@/missing.csv", "--scenario", "small_ucs"},
     "cannot open measured curve '@/missing.csv': no such file"},
    {{"loop", "--targets", "@/folder"}, "targets file '@/folder' is a directory, not a file"},
    {{"loop", "--targets", "@/fifo"}, "targets file '@/fifo' is a FIFO (named pipe), not a file"},
    // A measured curve that is no loading curve (it was compared, with "error 0.00 %").
    {{"loop", "--data", "@/zero.csv"}, "@/zero.csv:2: no positive axial stress"},
    {{"compare", "--data", "@/zero.csv", "--scenario", "small_ucs"},
     "@/zero.csv:2: no positive axial stress"},
    {{"loop", "--data", "@/empty.csv"}, "@/empty.csv:1: empty file: no header row"},
    {{"compare", "--data", "@/empty.csv", "--scenario", "small_ucs"}, "@/empty.csv:1: empty file"},
    {{"compare", "--data", "@/nan.csv", "--scenario", "small_ucs"},
     "@/nan.csv:3: column 'axial_stress_MPa': 'nan' is not finite"},
    {{"compare", "--data", "@/text.csv", "--scenario", "small_ucs"},
     "@/text.csv:3: column 'axial_stress_MPa': 'abc' is not a number"},
    {{"loop", "--data", "@/header.csv"}, "@/header.csv:1: no data rows after the header"},
    // Command-line values: one line each, exit status 2 like every bad input (CLI11 printed the
    // range up to 1.8e308 written out and exited 105).
    {{"run", "small_ucs", "--threads", "-1"}, "--threads: must not be negative, got -1"},
    {{"run", "small_ucs", "--seed", "-5"}, "--seed: must not be negative, got -5"},
    {{"run", "small_ucs", "--threads", "two"}, "Could not convert: --threads = two"},
    {{"study", "@/empty.toml", "--seeds", "0"}, "--seeds: must be positive, got 0"},
    // A specimen too large or too small for its particles, refused before genesis.
    {{"run", "small_ucs", "--set", "specimen.Rmin_mm=0.001"},
     "more than 2,000,000: raise specimen.Rmin_mm or shrink the specimen"},
    {{"run", "small_ucs", "--set", "specimen.Rmin_mm=30"},
     "key 'specimen.width_mm' must be at least 10 x Rmax"},
    {{"run", "small_ucs", "--set", "test.record_every=0"}, "key 'test.record_every' must be >= 1, got 0"},
    // What an ESyS-Particle model cannot hold yet, and an ESyS run that is not one, refused
    // before genesis.
    {{"export", "danba_calibrated_sample1_ucs", "--set", "joint.smooth=true"},
     "cannot export to ESyS-Particle: smooth joints (joint.smooth) have no mapping yet"},
    {{"export", "small_ucs", "--set", "test.kind=biaxial"},
     "key 'test.kind': only a uniaxial test is exported to ESyS-Particle yet"},
    {{"export", "small_ucs", "--set", "test.platen_friction=0.3"}, "key 'test.platen_friction'"},
    {{"import-results", "@/folder"}, "cannot open exported model '@/folder/model.json'"},
    {{"import-results", "@/badmodel"}, "@/badmodel/model.json: not an exported model"},
};

std::string expand(std::string s, const std::string& dir) {
  for (std::size_t at; (at = s.find('@')) != std::string::npos;) s.replace(at, 1, dir);
  return s;
}

class BadInputTable : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fresh_dir("bad_input");
    fs::create_directories(dir_ / "folder");
    fs::create_directories(dir_ / "badmodel");
    std::ofstream(dir_ / "badmodel" / "model.json") << "{ not json\n";
    ASSERT_EQ(::mkfifo((dir_ / "fifo").c_str(), 0600), 0);
    std::ofstream(dir_ / "empty.toml").flush();
    std::ofstream(dir_ / "empty.csv").flush();
    const char* header = "axial_strain,lateral_strain,axial_stress_MPa\n";
    std::ofstream(dir_ / "header.csv") << header;
    std::ofstream(dir_ / "nan.csv") << header << "0,0,0\n0.001,0,nan\n0.002,0,20\n0.003,0,30\n0.004,0,20\n";
    std::ofstream(dir_ / "text.csv") << header << "0,0,0\n0.001,0,abc\n0.002,0,20\n";
    std::ofstream(dir_ / "comments.toml") << "# a scenario\n\n# nothing set yet\n";
    std::ofstream(dir_ / "syntax.toml") << "specimen = [\n";
    std::ofstream(dir_ / "typo.toml") << "[specimen]\nwidht_mm = 7\n";
    std::ofstream(dir_ / "angles.csv") << "# measured\nangle_deg,ucs_MPa\n45,abc\n";
    std::ofstream(dir_ / "file.txt") << "not a folder\n";
    std::ofstream(dir_ / "emod.toml") << "[material]\nemod = 16.9\n";
    std::ofstream(dir_ / "zero.csv") << "axial_strain,lateral_strain,axial_stress_MPa\n0,0,0\n0.001,0,0\n"
                                        "0.002,0,0\n0.003,0,0\n0.004,0,0\n0.005,0,0\n";
    std::ofstream(dir_ / "longkey.toml") << "[specimen]\n" << std::string(1000000, 'k') << " = 1\n";
    {
      std::ofstream many(dir_ / "manykeys.toml");
      for (int i = 0; i < 100000; ++i) many << "key" << i << " = 1\n";
    }
    std::ofstream(dir_ / "huge.toml").flush();
    fs::resize_file(dir_ / "huge.toml", std::uintmax_t(65) << 20);  // sparse: no disk used
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(BadInputTable, EveryCaseIsRefusedWithItsMessageAndWritesNothing) {
  const std::string d = dir_.string();
  int index = 0;
  for (const BadInput& c : kCases) {
    std::vector<std::string> args;
    for (const auto& a : c.args) args.push_back(expand(a, d));
    const bool takes_out = args[0] == "run" || args[0] == "study" || args[0] == "compare" ||
                           args[0] == "loop" || args[0] == "calibrate" || args[0] == "export" ||
                           args[0] == "anisotropy";
    const bool has_out = std::find(args.begin(), args.end(), "--out") != args.end();
    const fs::path out = dir_ / ("out" + std::to_string(index++));
    if (takes_out && !has_out) {
      args.push_back("--out");
      args.push_back(out.string());
    }
    std::string output;
    const int rc = run_binary(BPM2D_TEST_BINARY, args, output);
    std::string shown;
    for (const auto& a : args) shown += a + " ";
    EXPECT_EQ(rc, 2) << shown << "\n" << output;
    EXPECT_NE(output.find(expand(c.message, d)), std::string::npos) << shown << "\n" << output;
    EXPECT_FALSE(fs::exists(out)) << shown;
    EXPECT_EQ(output.find("genesis"), std::string::npos) << shown << ": refused only after genesis\n"
                                                         << output;
  }
  EXPECT_GE(index, 71);
}

/// `bpm2d run small_ucs --set ASSIGNMENT` into `dir`, without figures or captures; its exit status.
int run_small_ucs(const std::string& assignment, const fs::path& dir, std::string& output) {
  return run_binary(BPM2D_TEST_BINARY,
                    {"run", "small_ucs", "--set", assignment, "--no-figures", "--no-captures", "--quiet",
                     "--out", dir.string()},
                    output);
}

// Legal keys that make an impossible run: the run stops with the cause instead of exiting 0 with
// impossible numbers (mass_scale 1e12 let the platens pass through each other, axial strain 423 %,
// peak 5e7 MPa; kn_ks 1e-6 gave E 72,934 GPa and a Poisson's ratio of -550).
TEST(Cli, ABlownUpTestStopsWithItsCauseKeepsTheTestSoFarAndExits5) {
  const fs::path d = fresh_dir("blown_up");
  std::string output;
  const int rc = run_small_ucs("solver.mass_scale=1e12", d, output);
  EXPECT_EQ(rc, 5) << output;
  EXPECT_NE(output.find("the assembly blew up"), std::string::npos) << output;
  const std::string summary = test::slurp(d / "summary.json");
  EXPECT_NE(summary.find("\"complete\": false"), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"failure\": \"at test step"), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"stop_reason\": \"failure\""), std::string::npos) << summary;
  EXPECT_TRUE(fs::exists(d / "series.csv"));
  EXPECT_NE(test::slurp(d / "PARTIAL").find("failed after step"), std::string::npos);
  fs::remove_all(d);
}

TEST(Cli, AnImpossiblePoissonsRatioIsFlaggedInTheSummaryAndOnTheTerminal) {
  const fs::path d = fresh_dir("implausible");
  std::string output;
  const int rc = run_small_ucs("material.kn_ks=1e-6", d, output);
  EXPECT_EQ(rc, 0) << output;
  EXPECT_NE(output.find("warning: implausible result: poisson_ratio"), std::string::npos) << output;
  EXPECT_NE(test::slurp(d / "summary.json").find("\"implausible\": ["), std::string::npos);
  fs::remove_all(d);
}

TEST(Cli, ATestThatReachesItsStepLimitStopsAsFailedWithItsSamples) {
  const fs::path d = fresh_dir("step_limit");
  std::string output;
  const int rc = run_small_ucs("test.max_steps=5000", d, output);
  EXPECT_EQ(rc, 5) << output;
  EXPECT_NE(output.find("the test reached test.max_steps = 5000 steps without its stop"), std::string::npos)
      << output;
  const std::string series = test::slurp(d / "series.csv");
  EXPECT_NE(series.find("\n5000,"), std::string::npos) << "the samples up to the limit are written";
  fs::remove_all(d);
}

}  // namespace
}  // namespace bpm2d
