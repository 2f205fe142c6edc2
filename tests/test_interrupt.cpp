// Interrupts and reused folders (#19): a run stopped by SIGINT keeps the test so far and says so; a
// new run into a folder removes the previous run's files first; a stopped study goes on with
// --resume and ends with the same tables as one that was never stopped.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/interrupt.h"
#include "app/output.h"
#include "app/run.h"
#include "app/study.h"
#include "core/bytes.h"
#include "scenario/scenario_schema.h"
#include "test_files.h"

extern char** environ;

namespace bpm2d {
namespace {

namespace fs = std::filesystem;

using test::slurp;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = test::fresh_dir("interrupt_" + name);
  fs::create_directories(d);
  return d;
}

/// small_ucs as a scenario file with extra TOML (a timeline) appended; `slow`: platens at a tenth of
/// the speed, so that the test outlasts a signal's round trip (210,950 steps to its post-peak stop).
fs::path small_scenario(const fs::path& dir, const std::string& name, const std::string& timeline,
                        bool slow) {
  Scenario s = builtin_scenario("small_ucs");
  if (slow) s.test.platen_velocity = 0.002;
  const fs::path f = dir / (name + ".toml");
  std::ofstream(f) << scenario_to_toml(s) << "\n" << timeline;
  return f;
}

struct Child {
  int status = 0;          ///< as waitpid gives it
  bool signalled = false;  ///< the marker was seen and the signal sent
  std::string output;      ///< stdout and stderr
};

/// Runs bpm2d with `args`; once `marker` appears in its output, sends it `sig` (0: none).
Child run_child(const std::vector<std::string>& args, const std::string& marker = {}, int sig = 0) {
  Child c;
  c.status = test::spawn_binary(BPM2D_TEST_BINARY, args, c.output, [&](pid_t pid, const std::string& output) {
    if (!c.signalled && sig != 0 && !marker.empty() && output.find(marker) != std::string::npos) {
      c.signalled = true;
      ::kill(pid, sig);
    }
  });
  return c;
}

long last_step(const fs::path& series_csv) {
  std::ifstream in(series_csv);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#' && line[0] != 's') last = line;
  return last.empty() ? -1 : std::stol(last.substr(0, last.find(',')));
}

TEST(Interrupt, ANewRunFirstRemovesThePreviousRunsFilesAndNothingElse) {
  const fs::path d = fresh_dir("prepare");
  fs::create_directories(d / "frames");
  for (const char* f : {"series.csv", "summary.json", "timing.json", "curves.png", "frames/f001.png",
                        "old.png", "loading.mp4.tmp", "series.csv.tmp.4242", "notes.txt", "my.tmpl"})
    std::ofstream(d / f) << "x";
  std::ofstream(d / "outputs.txt") << "series.csv\nframes/f001.png\nold.png\n../../etc/passwd\n";
  prepare_run_folder(d, "started\n");
  for (const char* gone : {"series.csv", "summary.json", "timing.json", "curves.png", "frames/f001.png",
                           "old.png", "loading.mp4.tmp", "series.csv.tmp.4242", "outputs.txt"})
    EXPECT_FALSE(fs::exists(d / gone)) << gone;
  // Files the run did not write stay.
  EXPECT_TRUE(fs::exists(d / "notes.txt"));
  EXPECT_TRUE(fs::exists(d / "my.tmpl"));
  EXPECT_EQ(slurp(d / "PARTIAL"), "started\n");
  finish_run_folder(d, {"series.csv", "outputs.txt"}, "");
  EXPECT_FALSE(fs::exists(d / "PARTIAL"));
  EXPECT_EQ(slurp(d / "outputs.txt"), "series.csv\noutputs.txt\n");
}

TEST(Interrupt, ASignalDuringGenesisOrARefusedStepWritesNothingAndLeavesTheFolderAsItWas) {
  const fs::path d = fresh_dir("genesis");
  Scenario s = builtin_scenario("small_ucs");
  RunOptions opt;
  opt.out_dir = d / "out";
  opt.progress = false;
  opt.figures = false;
  run_scenario(s, opt);
  const std::string before = slurp(d / "out" / "summary.json");
  ASSERT_FALSE(before.empty());
  EXPECT_TRUE(nlohmann::json::parse(before).at("complete").get<bool>());
  EXPECT_FALSE(fs::exists(d / "out" / "PARTIAL"));
  request_interrupt(SIGTERM);
  int signal = 0;
  std::string what;
  try {
    run_scenario(s, opt);
  } catch (const Interrupted& e) {
    signal = e.signal;
    what = e.what();
  }
  clear_interrupt();
  EXPECT_EQ(signal, SIGTERM);
  EXPECT_NE(what.find("interrupted by SIGTERM during genesis"), std::string::npos) << what;
  EXPECT_EQ(slurp(d / "out" / "summary.json"), before);
  EXPECT_FALSE(fs::exists(d / "out" / "PARTIAL"));
  // A time step refused once the specimen exists leaves the folder as it was too.
  Scenario unstable = s;
  unstable.solver.dt = 1e-3;
  EXPECT_THROW(run_scenario(unstable, opt), ScenarioError);
  EXPECT_EQ(slurp(d / "out" / "summary.json"), before);
  EXPECT_FALSE(fs::exists(d / "out" / "PARTIAL"));
}

TEST(Interrupt, SigintDuringLoadingKeepsTheTestSoFarMarksItPartialAndExits130) {
  const fs::path d = fresh_dir("loading");
  // First a finished run with a capture into the folder.
  RunOptions opt;
  opt.out_dir = d / "out";
  opt.progress = false;
  opt.figures = false;
  const Scenario first = load_scenario_file(small_scenario(
      d, "first", "[[timeline]]\nstep = 100\naction = \"capture\"\nfile = \"old.png\"\n", false));
  run_scenario(first, opt);
  ASSERT_TRUE(fs::exists(d / "out" / "old.png"));
  EXPECT_NE(slurp(d / "out" / "outputs.txt").find("old.png\n"), std::string::npos);

  // Then the same test in a child process, which prints READY at step 3000 and gets SIGINT then.
  const fs::path scenario =
      small_scenario(d, "second", "[[timeline]]\nstep = 3000\naction = \"print\"\ntext = \"READY\"\n", true);
  const Child c = run_child(
      {"run", scenario.string(), "--out", (d / "out").string(), "--quiet", "--no-figures", "--threads", "1"},
      "READY", SIGINT);
  const std::string& output = c.output;
  ASSERT_TRUE(c.signalled) << output;
  ASSERT_TRUE(WIFEXITED(c.status)) << output;
  EXPECT_EQ(WEXITSTATUS(c.status), 130) << output;
  EXPECT_NE(output.find("interrupted by SIGINT"), std::string::npos) << output;
  EXPECT_NE(output.find("bpm2d resume " + (d / "out").string()), std::string::npos) << output;

  const nlohmann::json j = nlohmann::json::parse(slurp(d / "out" / "summary.json"));
  EXPECT_FALSE(j.at("complete").get<bool>());
  EXPECT_EQ(j.at("stop_reason").get<std::string>(), "SIGINT");
  const long stopped = last_step(d / "out" / "series.csv");
  // It stops at the next sample or so after the signal, far from the 210,950 steps of a finished run.
  EXPECT_GE(stopped, 3000);
  EXPECT_LT(stopped, 30000);
  const std::string partial = slurp(d / "out" / "PARTIAL");
  EXPECT_NE(partial.find("interrupted by SIGINT at step " + std::to_string(stopped)), std::string::npos)
      << partial;
  // The first run's capture went before the second run wrote anything; no temporary file is left.
  EXPECT_FALSE(fs::exists(d / "out" / "old.png"));
  for (const auto& e : fs::directory_iterator(d / "out"))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  for (const char* f : {"series.csv", "cracks.csv", "scenario.toml", "summary.json"})
    EXPECT_NE(slurp(d / "out" / "outputs.txt").find(std::string(f) + "\n"), std::string::npos) << f;
}

TEST(Interrupt, AStoppedStudyGoesOnWithResumeAndEndsWithTheSameTables) {
  const fs::path d = fresh_dir("study");
  const fs::path f = d / "s.toml";
  std::ofstream(f)
      << "[study]\nname = \"s\"\nbase = \"small_ucs\"\nseeds = 3\njobs = 2\nkeep_runs = true\n"
         "metrics = [\"peak_strength_MPa\", \"youngs_modulus_GPa\"]\nx_keys = [\"material.Ec_GPa\"]\n"
         "x_values = [10]\n[set]\n\"specimen.width_mm\" = 6\n\"specimen.height_mm\" = 12\n";
  const StudySpec spec = load_study(f);
  const fs::path out = d / "out";
  run_study(spec, out, false);
  const std::string runs = slurp(out / "runs.csv"), summary = slurp(out / "summary.csv");
  ASSERT_FALSE(runs.empty());

  // A signal stops every run; the error says how to go on.
  request_interrupt(SIGINT);
  std::string what;
  try {
    run_study(spec, d / "stopped", false);
  } catch (const Interrupted& e) {
    what = e.what();
  }
  clear_interrupt();
  EXPECT_NE(what.find("interrupted by SIGINT (study s, after 0 of 3 runs)"), std::string::npos) << what;
  EXPECT_NE(what.find("--resume"), std::string::npos) << what;
  EXPECT_FALSE(fs::exists(d / "stopped" / "runs" / "x10_seed1" / "summary.json"));

  // As a stop leaves it: seed 1 finished (its peak marked, to see that it is taken, not rerun),
  // seed 2 never started, seed 3 stopped before its build id was written.
  const fs::path s1 = out / "runs" / "x10_seed1" / "summary.json";
  nlohmann::json j1 = nlohmann::json::parse(slurp(s1));
  j1["peak_strength_MPa"] = 999.0;
  write_file_atomic(s1, j1.dump(2) + "\n");
  fs::remove_all(out / "runs" / "x10_seed2");
  fs::remove(out / "runs" / "x10_seed3" / "build_id");
  run_study(spec, out, false, true);
  const std::string resumed = slurp(out / "runs.csv");
  EXPECT_NE(resumed.find(",999,"), std::string::npos) << resumed;
  // The others were run again and agree with the first study to the last digit.
  auto row_of = [](const std::string& csv, int seed) {
    std::istringstream in(csv);
    std::string line;
    while (std::getline(in, line))
      if (line.rfind("0,10," + std::to_string(seed) + ",", 0) == 0) return line;
    return std::string();
  };
  EXPECT_EQ(row_of(resumed, 2), row_of(runs, 2));
  EXPECT_EQ(row_of(resumed, 3), row_of(runs, 3));
  ASSERT_FALSE(row_of(runs, 3).empty()) << runs;

  // A kept run of another scenario text is not taken; without --resume nothing is.
  std::ofstream(out / "runs" / "x10_seed1" / "scenario.toml", std::ios::app) << "# edited\n";
  run_study(spec, out, false, true);
  EXPECT_EQ(slurp(out / "runs.csv"), runs);
  EXPECT_EQ(slurp(out / "summary.csv"), summary);
  write_file_atomic(s1, j1.dump(2) + "\n");
  run_study(spec, out, false);
  EXPECT_EQ(slurp(out / "runs.csv"), runs);
}

/// small_ucs at a fifth of its speed (105,600 steps to its post-peak stop), with a video from the start, a
/// capture once cracks appear and two markers (early in the loading, and past the peak) for a signal to be
/// sent at.
fs::path resume_scenario(const fs::path& dir) {
  Scenario s = builtin_scenario("small_ucs");
  s.test.platen_velocity = 0.004;
  s.render.width = 160;
  s.render.height = 120;
  s.render.fps = 10;
  const fs::path f = dir / "resume.toml";
  std::ofstream(f)
      << scenario_to_toml(s) << "\n"
      << "[[timeline]]\nstep = 0\naction = \"video_start\"\nfile = \"v.mp4\"\nevery_strain = 2e-4\n"
         "[[timeline]]\ncracks = 3\naction = \"capture\"\nfile = \"cracks3.png\"\n"
         "[[timeline]]\nstep = 20000\naction = \"print\"\ntext = \"EARLY\"\n"
         "[[timeline]]\npost_peak = 0.97\naction = \"print\"\ntext = \"PAST_PEAK\"\n";
  return f;
}

TEST(Resume, KilledAndInterruptedRunsResumedEndBitForBitAsARunNeverStopped) {
  const fs::path d = fresh_dir("resume");
  const fs::path scenario = resume_scenario(d);
  const Child ref = run_child(
      {"run", scenario.string(), "--out", (d / "ref").string(), "--quiet", "--no-figures", "--threads", "2"});
  ASSERT_TRUE(WIFEXITED(ref.status) && WEXITSTATUS(ref.status) == 0) << ref.output;
  EXPECT_FALSE(fs::exists(d / "ref" / "checkpoint.bpm2d"));  // a finished run leaves none
  struct Trial {
    const char* marker;
    int signal;
    const char* threads;         ///< of the first part
    const char* resume_threads;  ///< of the resumed part
  };
  int trial = 0;
  for (const Trial t : {Trial{"EARLY", SIGKILL, "1", "2"}, Trial{"PAST_PEAK", SIGKILL, "2", "1"},
                        Trial{"EARLY", SIGINT, "2", "2"}}) {
    SCOPED_TRACE(std::string(t.marker) + " signal " + std::to_string(t.signal));
    const fs::path out = d / ("t" + std::to_string(++trial));
    // A checkpoint every 50 ms: the kill lands wherever it lands, after one.
    const Child first = run_child({"run", scenario.string(), "--out", out.string(), "--quiet", "--no-figures",
                                   "--threads", t.threads, "--checkpoint-every", "0.05"},
                                  t.marker, t.signal);
    ASSERT_TRUE(first.signalled) << first.output;
    if (t.signal == SIGKILL)
      ASSERT_TRUE(WIFSIGNALED(first.status)) << first.output;
    else
      ASSERT_TRUE(WIFEXITED(first.status) && WEXITSTATUS(first.status) == 130) << first.output;
    ASSERT_TRUE(fs::exists(out / "checkpoint.bpm2d"));
    ASSERT_TRUE(fs::exists(out / "PARTIAL"));
    const Child resumed = run_child({"resume", out.string(), "--quiet", "--threads", t.resume_threads});
    ASSERT_TRUE(WIFEXITED(resumed.status) && WEXITSTATUS(resumed.status) == 0) << resumed.output;
    const auto at = resumed.output.find("resumed at test step ");
    ASSERT_NE(at, std::string::npos) << resumed.output;
    const long from = std::stol(resumed.output.substr(at + 21));
    EXPECT_GT(from, 0);
    for (const char* f : {"series.csv", "cracks.csv", "summary.json"})
      EXPECT_EQ(slurp(out / f), slurp(d / "ref" / f)) << f;
    EXPECT_FALSE(fs::exists(out / "PARTIAL"));
    EXPECT_FALSE(fs::exists(out / "checkpoint.bpm2d"));
    for (const auto& e : fs::directory_iterator(out))
      EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
    // The video open at the checkpoint goes on in a second file, listed with the capture.
    const std::string list = slurp(out / "outputs.txt");
    const std::string second = "v.from-step-" + std::to_string(from) + ".mp4";
    EXPECT_TRUE(fs::exists(out / second)) << list;
    EXPECT_NE(list.find(second + "\n"), std::string::npos) << list;
    EXPECT_TRUE(fs::exists(out / "cracks3.png"));
    EXPECT_NE(list.find("cracks3.png\n"), std::string::npos) << list;
    // SIGINT closed the first part's video; SIGKILL left it unfinished, and resume removed that.
    EXPECT_EQ(fs::exists(out / "v.mp4"), t.signal == SIGINT) << list;
  }
}

TEST(Resume, ARunKilledDuringGenesisGoesOnFromItsGenesisCheckpoint) {
  const fs::path d = fresh_dir("resume_genesis");
  // biotite_ucs: 3.6 s of genesis here, with a checkpoint at each of its stage ends (every 0 s).
  const std::vector<std::string> common = {"--quiet", "--no-figures", "--set",
                                           "test.max_axial_strain=0.0005"};
  std::vector<std::string> ref = {"run", "biotite_ucs", "--out", (d / "ref").string()};
  ref.insert(ref.end(), common.begin(), common.end());
  const Child r = run_child(ref);
  ASSERT_TRUE(WIFEXITED(r.status) && WEXITSTATUS(r.status) == 0) << r.output;
  // A finished run in the folder first: a genesis checkpoint goes beside it and clears nothing.
  const fs::path out = d / "k";
  std::vector<std::string> args = {"run", "small_ucs", "--out", out.string(), "--quiet", "--no-figures"};
  ASSERT_EQ(WEXITSTATUS(run_child(args).status), 0);
  const std::string old_summary = slurp(out / "summary.json");
  args = {"run", "biotite_ucs", "--out", out.string(), "--checkpoint-every", "0"};
  args.insert(args.end(), common.begin(), common.end());
  std::vector<std::string> all = {BPM2D_TEST_BINARY};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, all[0].c_str(), &fa, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&fa);
  while (!fs::exists(out / "checkpoint.bpm2d")) ::usleep(1000);  // the first stage end
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_FALSE(fs::exists(out / "PARTIAL"));  // killed in genesis: the test had not begun
  EXPECT_EQ(slurp(out / "summary.json"), old_summary);
  const Child resumed = run_child({"resume", out.string(), "--quiet", "--threads", "1"});
  ASSERT_TRUE(WIFEXITED(resumed.status) && WEXITSTATUS(resumed.status) == 0) << resumed.output;
  for (const char* f : {"series.csv", "cracks.csv", "summary.json"})
    EXPECT_EQ(slurp(out / f), slurp(d / "ref" / f)) << f;
  EXPECT_FALSE(fs::exists(out / "checkpoint.bpm2d"));
  EXPECT_FALSE(fs::exists(out / "PARTIAL"));
}

TEST(Resume, RefusesAFolderWithNothingToResumeADamagedCheckpointAndAnotherBuilds) {
  const fs::path d = fresh_dir("resume_refused");
  const fs::path scenario = resume_scenario(d);
  const auto refusal = [](const fs::path& dir) {
    const Child c = run_child({"resume", dir.string(), "--quiet"});
    EXPECT_TRUE(WIFEXITED(c.status) && WEXITSTATUS(c.status) != 0) << c.output;
    return c.output;
  };
  EXPECT_NE(refusal(d / "nowhere").find("is not a run's output folder"), std::string::npos);
  const Child killed = run_child({"run", scenario.string(), "--out", (d / "k").string(), "--quiet",
                                  "--no-figures", "--checkpoint-every", "0"},
                                 "EARLY", SIGKILL);
  ASSERT_TRUE(killed.signalled && fs::exists(d / "k" / "checkpoint.bpm2d")) << killed.output;
  // This test binary is another build than the bpm2d that wrote the checkpoint.
  std::string what;
  try {
    resume_run(d / "k", RunOptions{});
  } catch (const CheckpointError& e) {
    what = e.what();
  }
  EXPECT_NE(what.find("was written by build"), std::string::npos) << what;
  EXPECT_NE(what.find("resume it with the build that wrote it"), std::string::npos) << what;
  // A flipped byte.
  std::string bytes = slurp(d / "k" / "checkpoint.bpm2d");
  bytes[bytes.size() / 2] ^= 0x10;
  std::ofstream(d / "k" / "checkpoint.bpm2d", std::ios::binary) << bytes;
  EXPECT_NE(refusal(d / "k").find("checksum"), std::string::npos);
  // A finished run, and one without checkpoints.
  const Child done =
      run_child({"run", "small_ucs", "--out", (d / "done").string(), "--quiet", "--no-figures"});
  ASSERT_TRUE(WIFEXITED(done.status) && WEXITSTATUS(done.status) == 0) << done.output;
  EXPECT_NE(refusal(d / "done").find("is complete (no PARTIAL marker): nothing to resume"),
            std::string::npos);
  const Child none = run_child({"run", scenario.string(), "--out", (d / "none").string(), "--quiet",
                                "--no-figures", "--no-checkpoints"},
                               "EARLY", SIGKILL);
  ASSERT_TRUE(none.signalled) << none.output;
  EXPECT_FALSE(fs::exists(d / "none" / "checkpoint.bpm2d"));
  EXPECT_NE(refusal(d / "none").find("has no checkpoint.bpm2d"), std::string::npos);
}

}  // namespace
}  // namespace bpm2d
