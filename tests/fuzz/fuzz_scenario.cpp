// Fuzz target: a scenario file (every table, the timeline included). Any text is either a
// scenario or a ScenarioError naming the file, line and key; anything else escaping is a defect.
#include <cstddef>
#include <cstdint>
#include <string>

#include "scenario/scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    (void)bpm2d::load_scenario_string(text, "fuzz.toml");
  } catch (const bpm2d::ScenarioError&) {
  }
  return 0;
}
