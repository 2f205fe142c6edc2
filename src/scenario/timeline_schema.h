// The [[timeline]] events of a scenario file (timeline_schema.cpp), read with the key engine of
// key_table.h. The scenario schema leaves the `timeline` root to this reader, which adds its issues
// to the same list, so a refused scenario lists every problem in file order with file:line:col, the
// key and a near miss.
#pragma once

#include <toml++/toml.h>

#include <string>
#include <string_view>
#include <vector>

#include "scenario/key_table.h"
#include "scenario/timeline.h"

namespace bpm2d {

/// Reads root["timeline"] (when present) into `timeline`, in file order; every problem is appended
/// to `issues` (never throws).
void read_timeline(const toml::table& root, std::vector<TimelineEvent>& timeline,
                   std::vector<ScenarioIssue>& issues);

/// One [[timeline]] table per event, reloadable as it is.
std::string timeline_to_toml(const std::vector<TimelineEvent>& timeline);

/// The Markdown table of the timeline keys (triggers, actions, parameters).
std::string timeline_keys_markdown();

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

/// The file extension an action writes (".png", ".mp4", ".vtp"), or null for one that writes none.
const char* extension_of(ActionKind a);

/// Checks shared by the schema and the live commands.
std::string check_output_file(const std::string& file, const char* extension, bool repeating);
std::string check_layer_names(const std::vector<std::string>& names);
/// The layer names, quoted, as a list ("clumps", "forces", ...).
std::string layer_names_text();

}  // namespace bpm2d
