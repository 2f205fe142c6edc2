// The [render] section and the [[timeline]] events of a scenario file: their own key table
// (timeline_schema.cpp) in the style of scenario_schema.cpp. The main schema leaves the `render`
// and `timeline` roots to this reader, which adds its issues to the same list, so a refused
// scenario lists every problem in file order with file:line:col, the key and a near miss.
#pragma once

#include <toml++/toml.h>

#include <string>
#include <string_view>
#include <vector>

#include "app/scenario_schema.h"

namespace bpm2d {

/// The root names this reader owns ("render", "timeline").
const std::vector<std::string>& render_root_names();
bool is_render_root(std::string_view name);

/// Reads root["render"] and root["timeline"] (when present) into s.render and s.timeline; every
/// problem is appended to `issues` (never throws).
void read_render_and_timeline(const toml::table& root, Scenario& s, std::vector<ScenarioIssue>& issues);

/// The [render] section (every key) and one [[timeline]] table per event, reloadable as they are.
std::string render_and_timeline_to_toml(const Scenario& s);

/// Markdown tables of the [render] keys and the timeline keys (triggers, actions, parameters).
std::string render_and_timeline_keys_markdown();

/// One `bpm2d live` command line in the timeline's action grammar ("capture a.png",
/// "set_velocity -0.01", "layer forces off", ...). Returns "" and fills `out`, or the problem.
struct LiveCommand {
  enum class Kind { Action, Resume, Step, Layer, Quit } kind = Kind::Action;
  TimelineEvent event;     ///< Kind::Action: the action and its parameters (no trigger)
  std::int64_t steps = 0;  ///< Kind::Step
  std::string layer;       ///< Kind::Layer
  bool on = true;          ///< Kind::Layer
};
std::string parse_live_command(const std::string& line, LiveCommand& out);

/// Checks shared by the schema and the live commands.
std::string check_output_file(const std::string& file, const char* extension, bool repeating);
std::string check_layer_names(const std::vector<std::string>& names);

}  // namespace bpm2d
