// A parametric study's design, repeated over seeds (the paper's section 2 studies and its "each
// simulation was conducted ten times ... and the results were averaged"): one swept parameter
// (x) and optionally a second that makes one curve per value (series); each value may set several
// keys at once, or x_rows give each point one value per key. Every combination runs for every
// seed. app/study.h reads study files, runs the experiments side by side and writes the results.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "lab/experiment.h"

namespace bpm2d {

struct StudyPlan {
  int seeds = 10;
  std::uint64_t first_seed = 1;
  std::vector<std::string> metrics;  ///< summary metrics (lab/summary_metrics.h)
  std::vector<std::string> x_keys;
  std::vector<double> x_values;  ///< the x axis: one value per point (x_rows: their first column)
  /// `x_rows`: per point, one value for each x key (a point that sets keys to different values,
  /// e.g. a softening factor with the strength that keeps the peak); empty: every key takes x_values.
  std::vector<std::vector<double>> x_rows;
  double x_value(std::size_t point, std::size_t key) const {
    return x_rows.empty() ? x_values[point] : x_rows[point][key];
  }
  std::vector<std::string> series_keys;
  std::vector<double> series_values;  ///< empty: a single curve
};

/// One run of a study: its point (series and x indices) and its seed.
struct StudyRun {
  std::size_t series = 0, x = 0;
  std::uint64_t seed = 0;
};

/// The series values: a single 0 when the study has no series.
std::vector<double> study_series(const StudyPlan& plan);

/// Every run, in the order runs.csv lists them: by series, then x, then seed.
std::vector<StudyRun> study_runs(const StudyPlan& plan);

/// What a run sets: each x key to its value at the run's point, then each series key to the
/// series value.
Overrides study_overrides(const StudyPlan& plan, const StudyRun& run);

/// Each metric's mean and sample standard deviation (0 for one seed) over a point's runs.
struct StudyPointStats {
  std::size_t series = 0, x = 0, runs = 0;
  std::vector<double> mean, sd;  ///< by metric, in the plan's order
};

/// The statistics of every point, by series then x. `value(i, m)` is metric m of runs[i].
std::vector<StudyPointStats> study_statistics(const StudyPlan& plan, const std::vector<StudyRun>& runs,
                                              const std::function<double(std::size_t, std::size_t)>& value);

}  // namespace bpm2d
