// `bpm2d run`: genesis, the laboratory test, the measurements and every output of one scenario.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "app/scenario.h"
#include "core/genesis.h"
#include "lab/platen_test.h"

namespace bpm2d {

/// The scenarios compiled into the binary (assets/scenarios/*.toml), by file stem.
const std::vector<std::pair<std::string_view, std::string_view>>& embedded_scenarios();
/// A built-in scenario by name; throws ScenarioError listing the names when there is none.
Scenario builtin_scenario(const std::string& name);

struct RunOptions {
  std::filesystem::path out_dir;  ///< empty: scenario's output.dir, else captures/<name>
  bool progress = true;           ///< progress line on a terminal
  bool figures = true;
};

struct RunReport {
  std::filesystem::path out_dir;
  GenesisReport genesis;
  PlatenTestResult test;
  double genesis_seconds = 0.0;
  double test_seconds = 0.0;
  std::string figure_note;  ///< empty when the figure was written
};

/// Builds the specimen of a scenario (genesis only).
GenesisReport build_specimen(World& world, const Scenario& s, const ProgressFn& progress = {});

/// Runs the whole scenario and writes series.csv, cracks.csv, summary.json, scenario.toml (the
/// resolved scenario) and curves.png into the output folder.
RunReport run_scenario(const Scenario& s, const RunOptions& opt);

}  // namespace bpm2d
