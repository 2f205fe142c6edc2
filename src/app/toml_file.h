// A TOML input file (study, calibration, targets) read and parsed in one place: the file through
// read_input_file's refusals (lab/input_file.h), a syntax error as "file:line:col: TOML syntax
// error: ...". Both throw ScenarioError, so `bpm2d` exits 2 for either.
#pragma once

#include <toml++/toml.h>

#include <filesystem>
#include <string>
#include <string_view>

namespace bpm2d {

/// The table of `file`; `what` names the kind of file in the messages ("study file").
toml::table parse_toml_file(const std::filesystem::path& file, std::string_view what);

/// "file:line:col: ", the prefix of a message about what `region` holds.
std::string toml_place(const std::string& file, const toml::source_region& region);

/// A node's TOML type in the words of an error message ("float", "table", ...; "nothing" for none).
std::string toml_type_name(const toml::node& n);

}  // namespace bpm2d
