// Fuzz target: the bytes of a checkpointed World (core/checkpoint.h), read into a World that holds
// the seed's rules, as a resume does. Any bytes are either restored or a CheckpointError; a World
// that is restored must also step without a crash (its consistency check is what makes that safe).
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string_view>

#include "core/checkpoint.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  bpm2d::World w;
  w.add_material(bpm2d::MaterialSettings{});  // the rules the seed's World had (make_seed.cpp)
  try {
    bpm2d::deserialize_world(bytes, w);
  } catch (const bpm2d::CheckpointError&) {
    return 0;
  }
  try {
    w.set_threads(1, false);
    w.run(2);
  } catch (const std::exception&) {  // a refused time step, a blown-up assembly: errors, not crashes
  }
  return 0;
}
