// A hash of everything the step advances, for determinism checks (tests/test_determinism.cpp) and
// the benchmark's "same result" column: two runs with equal hashes took the same path bit for bit.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "core/world.h"

namespace bpm2d {

/// FNV-1a over bytes.
struct Fnv1a {
  std::uint64_t h = 1469598103934665603ULL;
  void bytes(const void* data, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ULL;
  }
  template <class T>
  void array(const std::vector<T>& v) {
    bytes(v.data(), v.size() * sizeof(T));
  }
};

/// FNV-1a of a byte string (the checksums of checkpoint and kept-run files).
inline std::uint64_t fnv1a(std::string_view bytes) {
  Fnv1a h;
  h.bytes(bytes.data(), bytes.size());
  return h.h;
}

/// Positions, velocities, rotations, clump poses, bond, contact and flat-joint state and the crack
/// log (step, pair and mode of each crack).
std::uint64_t state_hash(const World& w);

}  // namespace bpm2d
