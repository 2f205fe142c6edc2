// Fuzz target: the files that drive many runs, read from one text as each kind in turn: a study
// file (bpm2d study), a calibration file (bpm2d calibrate) and a key-targets file (bpm2d loop).
// Any text is either read or refused with a ScenarioError (or InputError) naming file and line.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "app/calibrate.h"
#include "app/loop.h"
#include "app/study.h"
#include "lab/input_file.h"

namespace {
template <class Read>
void refused_or_read(Read read) {
  try {
    read();
  } catch (const bpm2d::ScenarioError&) {
  } catch (const bpm2d::InputError&) {
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = "/tmp/bpm2d_fuzz_study_" + std::to_string(getpid()) + ".toml";
  FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return 0;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  refused_or_read([] { (void)bpm2d::load_study(path); });
  refused_or_read([] { (void)bpm2d::load_calibration(path); });
  refused_or_read([] { (void)bpm2d::read_key_targets(path); });
  return 0;
}
