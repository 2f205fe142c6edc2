// `bpm2d loop`: closing the loop with measured data (issue #5).
//
//   1. Calibrate the model to the data (E, Poisson's ratio, peak, crack initiation; `calibrate`'s
//      sequence, on a specimen sized so the loop finishes while one waits).
//   2. Residual and error against the data (curve_error: the metric; or, for key-value
//      targets, the mean relative error over the given values), over several seeds: the scatter
//      between seeds is the yardstick for "better".
//   3. Trace it: Martin's regions of the data, the residual's region and shape, the candidate
//      effects ranked by their signatures (diagnose in lab/loop_analysis.h).
//   4. Add the best-ranked effect the particle model has (core/flaws.h: open microcracks for
//      initial crack closure; random unbonded contacts for pre-existing damage), fit its
//      parameters together with the moduli and strength scales, rerun, recompute the error.
//   5. Keep it only if it lowers the error by more than the scatter; else effect_added = none.
// Writes DIR/loop-report.json and DIR/loop.png (measured, before and after; residuals).
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "lab/loop_analysis.h"

namespace bpm2d {

struct LoopOptions {
  std::filesystem::path data;     ///< measured curve (generic CSV or a ../shared/data layout), or
  std::filesystem::path targets;  ///< key-value targets (TOML), one of the two
  std::string scenario;           ///< file or built-in; empty = the targets file's, else biotite_ucs
  std::filesystem::path out_dir;  ///< empty = captures/loop_<data or targets stem>
  int seeds = 2;                  ///< seeds per evaluation (the scatter needs two or more)
  int jobs = 2;                   ///< runs at a time
  int max_runs = 80;              ///< budget over the whole loop
  int fit_iterations = 6;         ///< evaluations of each candidate effect
  int before_iterations = 3;      ///< evaluations polishing the calibrated model's scales
  /// Specimen for the loop, mm (0 = keep the scenario's): a DanBa loop runs on a 25 x 50 mm
  /// specimen so that it takes minutes, not hours; the loop report gives the size used.
  double width_mm = 0.0, height_mm = 0.0;
  bool calibrate = true;  ///< step 1 (off: start from the scenario as it is)
  bool progress = true;   ///< lines on stdout for each evaluation
  /// Every finished run is kept in OUT/kept_runs (and OUT/calibration/kept_runs; kept_runs.h);
  /// true: the runs an earlier, stopped loop of the same input kept are taken instead of run
  /// again, so it goes on where it stopped and ends with the same report.
  bool resume = false;
};

/// Reads a key-value targets file (targets_file.cpp: numbers with their unit in the key, plus the
/// optional strings `name`, `source` and `scenario`) through the key engine; throws ScenarioError
/// listing every problem with file:line:col.
KeyTargets read_key_targets(const std::filesystem::path& file, std::string* scenario = nullptr);
/// The Markdown section of a targets file's keys (`bpm2d keys`), with its heading.
std::string targets_keys_markdown();

/// Runs the loop; returns the report (also written to DIR/loop-report.json).
nlohmann::json run_loop(const LoopOptions& opt);

/// Draws DIR/loop.png again from what a finished loop wrote there (loop-report.json, the input
/// it names, before_seed1.csv and after_seed1.csv) without running anything: the residual panel is
/// computed again from the CSVs (10 significant digits). Throws ScenarioError naming a missing or
/// malformed file.
void replot_loop(const std::filesystem::path& dir);
/// Writes a series as the loop's CSV format (axial_strain, lateral_strain, axial_stress_MPa), for
/// tests that make "measured" curves from the model itself.
void write_curve_csv(const std::filesystem::path& file, const std::vector<Sample>& series);

}  // namespace bpm2d
