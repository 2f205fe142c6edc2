// `bpm2d run`: genesis, the laboratory test, the measurements and every output of one scenario.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/genesis.h"
#include "lab/platen_test.h"
#include "scenario/scenario.h"

namespace bpm2d {

struct RunOptions {
  std::filesystem::path out_dir;  ///< empty: scenario's output.dir, else captures/<name>
  bool progress = true;           ///< progress line on a terminal
  bool figures = true;
  /// false: the timeline's captures, videos and VTK files are skipped (its loading control and
  /// prints still apply, so the test is the same).
  bool captures = true;
  /// `bpm2d live`: commands from stdin (live.h), live.png in the output folder.
  bool live = false;
  /// checkpoint.bpm2d in the output folder (a batch run only): when the test begins, after the
  /// timeline's first pass, every checkpoint_every_s of wall time at a sample, once the stress has
  /// fallen below 90 % of the peak, and on SIGINT/SIGTERM. `bpm2d resume DIR` goes on from it.
  bool checkpoints = true;
  double checkpoint_every_s = 120.0;  ///< 0: at every sample
};

/// Exit status of `bpm2d run` when its test failed (RunReport::failure).
constexpr int kTestFailed = 5;

struct RunReport {
  std::filesystem::path out_dir;
  GenesisReport genesis;
  PlatenTestResult test;
  double genesis_seconds = 0.0;
  double test_seconds = 0.0;
  std::string figure_note;  ///< empty when the figure was written
  int passes = 1;           ///< 2 when a retrospective trigger needed a first pass (timeline_runner.h)
  double first_pass_seconds = 0.0;
  double render_seconds = 0.0;              ///< render thread busy time (rendering, encoding, writing)
  std::vector<std::string> captures;        ///< files the timeline wrote, relative to out_dir
  std::map<std::string, int> video_frames;  ///< per video file
  /// The signal that ended the test early (interrupt.h), 0 when it ran to its stop.
  int interrupt_signal = 0;
  /// Why the test could not go on (lab/platen_test.h TestFailed: a blow-up, the platens past each
  /// other), empty when it ran to its stop. The test so far is written, marked incomplete.
  std::string failure;
  /// A resumed run: the test step of the checkpoint it went on from (0 for a fresh run).
  std::int64_t resumed_from_step = 0;
  /// After an interrupt: how to go on (the resume command, or to run again).
  std::string resume_hint;
};

/// Refuses (ScenarioError, file:line:col) timeline events the mode cannot run: pause and click
/// need `bpm2d live`; retrospective triggers need `bpm2d run` (two passes).
void check_timeline_for_mode(const Scenario& s, bool live);

/// The folder a run writes into: RunOptions::out_dir, else the scenario's output.dir, else
/// captures/<name>.
std::filesystem::path run_folder(const Scenario& s, const RunOptions& opt);

/// A run's result files under fixed names (the timeline's captures are listed in outputs.txt).
std::span<const char* const> run_file_names();

/// Removes what a writer killed mid-write left in `dir`: "x.tmp" or "x.tmp.<pid>".
void remove_temporary_files(const std::filesystem::path& dir);

/// Makes `dir` ready for a new run (run_scenario calls it at the test's first sample, before any
/// new file): removes the previous run's result files (the fixed names,
/// every file its outputs.txt lists, and temporary files left by a killed writer), so old and new
/// results never mix, and writes the PARTIAL marker with `started`.
void prepare_run_folder(const std::filesystem::path& dir, const std::string& started);
/// Lists the run's files in outputs.txt; removes PARTIAL when `partial_note` is empty, else writes
/// the note into it (the run was interrupted).
void finish_run_folder(const std::filesystem::path& dir, const std::vector<std::string>& written,
                       const std::string& partial_note);

/// Writes a run's series.csv, cracks.csv, scenario.toml (the resolved scenario) and summary.json
/// into `dir` (created), each atomically.
void write_run_files(const std::filesystem::path& dir, const World& world, const Scenario& s,
                     const nlohmann::json& summary, const PlatenTestResult& test);

/// Runs the whole scenario and writes series.csv, cracks.csv, summary.json, scenario.toml (the
/// resolved scenario), curves.png, the timeline's captures and outputs.txt (their list) into the
/// output folder. A SIGINT or SIGTERM (interrupt.h) ends the test at its next sample and the same
/// files are written for the test so far, with PARTIAL left in the folder and interrupt_signal
/// set; one during genesis throws Interrupted. Rendering
/// runs on its own thread and only reads copies (Snapshots), so the results are the same with or
/// without captures. Throws ScenarioError (refused timeline), CaptureError (render thread).
RunReport run_scenario(const Scenario& s, const RunOptions& opt);

/// `bpm2d resume DIR`: goes on from the checkpoint a run left in its output folder (interrupted
/// or killed) with the scenario it holds, and writes the same files as run_scenario. series.csv,
/// cracks.csv and summary.json equal those of a run never stopped, bit for bit, at any thread
/// count (`threads` >= 0 replaces the scenario's). The timeline's captures after the checkpoint
/// are made again; a video open at the checkpoint goes on in a second file (TimelineDriver::resume).
/// Refuses (CheckpointError, std::runtime_error) a folder with no checkpoint, a damaged one, and
/// one written by another build.
RunReport resume_run(const std::filesystem::path& dir, const RunOptions& opt, int threads = -1);

}  // namespace bpm2d
