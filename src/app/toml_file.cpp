#include "app/toml_file.h"

#include <string>

#include "app/scenario.h"
#include "lab/input_file.h"

namespace bpm2d {

toml::table parse_toml_file(const std::filesystem::path& file, std::string_view what) {
  std::string text;
  try {
    text = read_input_file(file, what);
  } catch (const InputError& e) {
    throw ScenarioError(e.what());
  }
  try {
    return toml::parse(text, file.string());
  } catch (const toml::parse_error& e) {
    throw ScenarioError(file.string() + ":" + std::to_string(e.source().begin.line) + ":" +
                        std::to_string(e.source().begin.column) +
                        ": TOML syntax error: " + std::string(e.description()));
  }
}

}  // namespace bpm2d
