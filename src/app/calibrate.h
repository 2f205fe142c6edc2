// `bpm2d calibrate FILE`: the paper's calibration sequence (section 4.3; lab/calibration.h) on a
// scenario, each evaluation the mean over the file's seeds, run side by side and kept so that a
// stopped calibration goes on where it stopped. Writes calibration.json (each step) and
// calibrated.toml (the scenario with the parameters found).
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "lab/calibration.h"
#include "scenario/scenario.h"

namespace CLI {
class App;
}

namespace bpm2d {

struct CalibrationSpec : CalibrationPlan {
  std::string name, source;
  Scenario base;  ///< the base scenario
  int jobs = 2;   ///< runs at a time
  /// Each finished run is kept in OUT/kept_runs (kept_runs.h); true: runs kept there by an
  /// earlier, stopped calibration of the same scenarios are taken instead of run again.
  bool resume = false;
};

/// Reads a calibration file through its key table; throws ScenarioError listing every problem.
CalibrationSpec load_calibration(const std::filesystem::path& file);
/// The Markdown section of a calibration file's keys (`bpm2d keys`), with its heading.
std::string calibration_keys_markdown();

struct CalibrationResult {
  bool reached = false;
  std::vector<std::string> unreached;
  std::map<std::string, double> parameters;  ///< final values of every key varied
  std::map<std::string, double> achieved;    ///< final mean of every target
  int runs = 0;
  int taken = 0;  ///< of them, taken from the runs an earlier, stopped calibration kept (resume)
};

/// The command line's `bpm2d calibrate FILE [--out DIR] [--resume]`.
struct CalibrateArgs {
  std::string file, out;
  bool resume = false;
};
CLI::App* add_calibrate(CLI::App& app, CalibrateArgs& a);
int calibrate_command(const CalibrateArgs& a);

/// Runs the sequence; writes calibration.json and calibrated.toml into out_dir.
CalibrationResult run_calibration(const CalibrationSpec& spec, const std::filesystem::path& out_dir);

}  // namespace bpm2d
