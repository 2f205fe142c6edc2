// Fuzz target: a measured stress-strain curve (lab/measured_curve.h), through the same file reader
// the loop and compare use. Any file is either a curve or an InputError naming the file and line.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "lab/input_file.h"
#include "lab/measured_curve.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = "/tmp/bpm2d_fuzz_curve_" + std::to_string(getpid()) + ".csv";
  if (FILE* f = std::fopen(path.c_str(), "wb")) {
    std::fwrite(data, 1, size, f);
    std::fclose(f);
  } else {
    return 0;
  }
  try {
    (void)bpm2d::read_shared_dataset(path);
  } catch (const bpm2d::InputError&) {
  }
  return 0;
}
