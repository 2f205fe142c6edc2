// Fuzz target: one `bpm2d live` command line (timeline_schema.h parse_live_command). Any line is
// either a command or a message saying what is wrong with it; nothing is thrown.
#include <cstddef>
#include <cstdint>
#include <string>

#include "scenario/timeline_schema.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  bpm2d::LiveCommand out;
  (void)bpm2d::parse_live_command(std::string(reinterpret_cast<const char*>(data), size), out);
  return 0;
}
