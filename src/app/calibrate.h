// `bpm2d calibrate FILE`: the paper's calibration sequence (section 4.3), automatic.
//   1. Young's modulus with the strengths set high, by scaling the moduli; then Poisson's ratio by
//      the stiffness ratios; repeated until both hold (they interact a little).
//   2. Peak strength by scaling the mean strengths, with their standard deviations at zero.
//   3. Crack initiation (as a fraction of peak) by the standard deviation of the unclumped
//      strengths; 2 and 3 repeat, since a wider spread lowers the peak too.
// Each evaluation is the mean over the file's seeds. It prints each step, stops when every target
// is within its tolerance or the run budget is spent, and says which target it could not reach.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "app/scenario.h"

namespace bpm2d {

struct CalibrationSpec {
  std::string name, source;
  Scenario base;  ///< the base scenario
  int seeds = 3, jobs = 2, max_runs = 60, iterations = 3;
  double elastic_strain = 1e-3;  ///< axial strain the elastic step loads to (no peak with high strengths)
  std::vector<std::string> modulus_keys, ratio_keys, strength_keys, std_keys;
  std::map<std::string, double> targets, tolerance;  ///< by summary key
  /// Each finished run is kept in OUT/kept_runs (kept_runs.h); true: runs kept there by an
  /// earlier, stopped calibration of the same scenarios are taken instead of run again.
  bool resume = false;
};

CalibrationSpec load_calibration(const std::filesystem::path& file);

struct CalibrationResult {
  bool reached = false;
  std::vector<std::string> unreached;
  std::map<std::string, double> parameters;  ///< final values of every key varied
  std::map<std::string, double> achieved;    ///< final mean of every target
  int runs = 0;
  int taken = 0;  ///< of them, taken from the runs an earlier, stopped calibration kept (resume)
};

/// Runs the sequence; writes calibration.json and calibrated.toml into out_dir.
CalibrationResult run_calibration(const CalibrationSpec& spec, const std::filesystem::path& out_dir);

}  // namespace bpm2d
