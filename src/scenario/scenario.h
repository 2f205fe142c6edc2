// A scenario file as read: an experiment and how its run is shown and kept, read from a TOML file by
// the schema in scenario_schema.cpp.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "lab/experiment.h"
#include "scenario/key_table.h"
#include "scenario/timeline.h"

namespace bpm2d {

struct OutputSettings {
  std::string dir;  ///< empty = captures/<name>
};

/// A scenario: an experiment (lab/experiment.h: the specimen, materials, solver and test) and how
/// its run is shown and kept: the output folder, the pictures and the timeline.
struct Scenario : Experiment {
  OutputSettings output;
  RenderScenario render;                ///< [render] (timeline_schema.cpp)
  std::vector<TimelineEvent> timeline;  ///< [[timeline]], in file order
  std::string source;                   ///< file the scenario came from ("<embedded:...>" for built-ins)
  /// Line of each key the file gave, by canonical key, so that errors found while running (an
  /// unstable fixed time step) can still name the line.
  std::map<std::string, std::uint32_t> key_lines;
};

/// Parse and validate. Throws ScenarioError; never returns a half-read scenario.
Scenario load_scenario_file(const std::filesystem::path& file);
struct ScenarioKeysRead;
/// The whole-scenario checks (specimen size against the radii, the test against the shape, ...)
/// on keys that passed their own: adds an issue for each failure, placed at a key given.
void check_whole_scenario(ScenarioKeysRead& r);
/// The whole-scenario checks (specimen size, test against shape, ...) on keys read or set
/// (scenario_schema.h), after their own: throws ScenarioError listing every issue with
/// `source_name`; else the scenario, its source `source_name`.
Scenario checked_scenario(ScenarioKeysRead r, const std::string& source_name);
/// The scenario with keys set to numbers in the keys' units (scenario_schema.h set_scenario_numbers:
/// each checked as a file's value would be), then the whole-scenario checks; its source is
/// `source_name`. Throws ScenarioError naming the source and the key refused.
Scenario with_overrides(const Scenario& base, const std::vector<std::pair<std::string, double>>& set,
                        const std::string& source_name);
Scenario load_scenario_string(const std::string& text, const std::string& source_name);

/// The scenarios compiled into the binary (assets/scenarios/*.toml), by file stem.
const std::vector<std::pair<std::string_view, std::string_view>>& embedded_scenarios();
/// A built-in scenario by name; throws ScenarioError listing the names when there is none.
Scenario builtin_scenario(const std::string& name);

/// A path to a scenario file, or the name of a built-in one (empty: danba_calibrated_sample1_ucs).
Scenario resolve_scenario(const std::string& arg);

}  // namespace bpm2d
