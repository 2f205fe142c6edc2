// The scenario schema: one table of keys (src/app/scenario_schema.cpp, read by the engine of
// key_table.h) that drives parsing, defaults, validation messages, the `bpm2d keys` documentation
// and the saved, fully-resolved scenario.
//
// Every key carries its unit in its name (Ec_GPa, Rmin_mm, platen_velocity_m_s); the table holds the
// scale to SI, so the structs in core/settings.h and lab/settings.h stay SI and hold the defaults.
// PFC users' names (emod, kratio, fric, pb_emod, ...) are accepted as aliases with their own units.
#pragma once

#include <toml++/toml.h>

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "scenario/key_table.h"
#include "scenario/scenario.h"

namespace bpm2d {

/// What reading the keys of one TOML text gave: the scenario (defaults, then the keys given), where
/// each canonical key was written (by its canonical path, aliases included), and what was refused.
/// The scenario is only meaningful when `issues` is empty.
struct ScenarioKeysRead {
  Scenario scenario;
  std::map<std::string, SourcePlace> given;
  std::vector<ScenarioIssue> issues;  ///< sorted by place
};

/// Parse TOML text and apply every key through the schema (types, ranges, enums, aliases,
/// duplicates, unknown keys with near-miss suggestions) onto `start` (the defaults, for a file;
/// a scenario, for keys set on it). Never throws for bad input; the whole-scenario checks
/// (specimen size, particle count) are checked_scenario's (scenario.h).
ScenarioKeysRead read_scenario_keys(const std::string& text, const std::string& source_name,
                                    const Scenario& start = Scenario{});

/// A scenario as keys read so far, to read or set more onto: the keys its file gave
/// (Scenario::key_lines) count as given, with no place (they are not in what is read next).
ScenarioKeysRead keys_read_from(const Scenario& start);

/// Sets keys (canonical or alias paths) to numbers in the key's units, through the same checks as
/// a file's value (type, range, scale): a boolean key takes v != 0, an integer key v rounded. The
/// keys refused come back as issues (no place: they name the key); the whole-scenario checks are
/// checked_scenario's (scenario.h). The typed path of studies, calibrations and loops.
std::vector<ScenarioIssue> set_scenario_numbers(Scenario& s,
                                                const std::vector<std::pair<std::string, double>>& set);

/// Sets keys given as a TOML table of key paths ("joint.dip_deg" = 30: a study's [set]) through the
/// same checks as a file's keys, each issue placed at its key; the keys set count as given.
std::vector<ScenarioIssue> set_scenario_keys(Scenario& s, const toml::table& set);

/// The number at a key path in the key's units (a boolean as 0 or 1); none for a text key or a
/// path that is no key.
std::optional<double> scenario_number(const Scenario& s, const std::string& path);

/// Canonical key paths ("material.Ec_GPa", "name", ...) in table order.
std::vector<std::string> scenario_keys();
/// The problem with a name that names an output folder (a scenario's, a study's, a calibration's):
/// "" when it is [A-Za-z0-9_-]+, so that it can never leave captures/ or hold a quote.
std::string check_scenario_name(const std::string& s);
/// The problem with a list of key paths (a study's x keys, a calibration's varied keys), or "" when
/// each is a canonical scenario key.
std::string check_scenario_keys(const std::vector<std::string>& keys);

/// A Markdown table of every key: key, type, unit, default, allowed range, aliases, description.
std::string scenario_keys_markdown();

/// The fully-resolved scenario as TOML: every canonical key, in scenario units (GPa, mm, ...), so
/// that load_scenario_string(scenario_to_toml(s), ...) gives back s field by field.
std::string scenario_to_toml(const Scenario& scenario);

}  // namespace bpm2d
