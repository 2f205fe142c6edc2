// `bpm2d study FILE`: a parametric study (lab/study.h) read from a study file: a base scenario,
// fixed overrides, the swept keys and their values. Every combination runs for every seed, side by
// side; the study writes runs.csv (one row per run), summary.csv (mean and standard deviation per
// combination) and one PNG per metric into captures/<name>/ (or --out).
#pragma once

#include <toml++/toml.h>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "lab/study.h"
#include "scenario/scenario.h"

namespace bpm2d {

struct StudySpec : StudyPlan {
  std::string name;
  std::string source;  ///< the study file
  Scenario base;       ///< with the [set] overrides applied
  int jobs = 2;        ///< runs at a time, one thread each (at most the cores)
  std::string x_label;
  std::string series_label;
  /// Keep every run's series.csv, cracks.csv, scenario.toml and summary.json under <out>/runs/, and draw each
  /// point's crack curves (all seeds) with their crack initiation and crack damage marked.
  bool keep_runs = false;
};

/// A base scenario named in a study or calibration file: a file beside that file, a path, or the
/// name of a built-in scenario.
Scenario load_base_scenario(const std::filesystem::path& referring_file, const std::string& base);
/// The same with the file's [set] section read onto it as scenario keys (study and calibration
/// files), each refusal placed in `file`.
Scenario load_base_with_set(const std::filesystem::path& file, const std::string& base,
                            const toml::table& root);

/// Reads and checks a study file (errors name file, line and key; throws ScenarioError).
/// Reads a study file ([study] through its key table, [set] as scenario keys onto the base); throws
/// ScenarioError listing every problem with file:line:col.
StudySpec load_study(const std::filesystem::path& file);
/// The Markdown section of a study file's [study] keys (`bpm2d keys`), with its heading.
std::string study_keys_markdown();

/// The scenario with command-line assignments "KEY=VALUE" applied (VALUE a number, true or false;
/// `bpm2d run --set`). A malformed assignment or a refused key throws ScenarioError naming it.
Scenario with_assignments(const Scenario& s, const std::vector<std::string>& assignments);

/// The base scenario with `keys` set to `value` (scenario units) and the seed given.
Scenario study_variant(const StudySpec& spec, const std::vector<std::pair<std::string, double>>& set,
                       std::uint64_t seed);

/// The number at a key (scenario units), for calibrate and loop. Throws ScenarioError when the
/// scenario has no number there.
double number_in_scenario(const Scenario& s, const std::string& key);

/// Calls fn(i) for i in [0, n) on `jobs` threads (each index once, in no set order); on_done, if
/// given, is called under a lock after each with the count done. The first exception stops the
/// rest and is rethrown as std::runtime_error with its message; an Interrupted (interrupt.h) stops
/// them too and is rethrown as Interrupted, saying how many were done.
void run_parallel(std::size_t n, int jobs, const std::function<void(std::size_t)>& fn,
                  const std::function<void(std::size_t)>& on_done = {});

/// Runs the study; prints a progress line on a terminal. Returns the output folder. With
/// keep_runs each finished run is kept under <out>/runs/<tag>/ (with the build's id, written last);
/// `resume` takes a kept run instead of running it again when it is finished, of the same scenario
/// text and from this very build (interrupt.h build_id), so a stopped study goes on where it
/// stopped and its outputs equal an uninterrupted study's. A SIGINT or SIGTERM stops the running
/// runs (unfinished runs are not kept) and throws Interrupted.
std::filesystem::path run_study(const StudySpec& spec, const std::filesystem::path& out_dir, bool progress,
                                bool resume = false);

/// Writes runs.csv, summary.csv and the figures again from a keep_runs study's kept runs (each
/// run's summary.json for the metrics, its series.csv for the crack curves) without running
/// anything. Throws ScenarioError when the study does not keep its runs or a run is missing.
std::filesystem::path replot_study(const StudySpec& spec, const std::filesystem::path& out_dir);

}  // namespace bpm2d
