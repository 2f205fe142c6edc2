// Values to bytes and back, field by field, for checkpoints (core/checkpoint.h and the platen
// test's state): one `io(archive, value)` per field serves writing and reading alike, so the two
// cannot drift apart. Vectors carry their length; a Reader refuses to read past the end or to
// allocate for a length its bytes cannot hold.
#pragma once

#include <array>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/vec2.h"

namespace bpm2d {

/// The bytes cannot be what they claim: truncated, or sizes and indices that do not fit together.
class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Appends values as their bytes.
struct ByteWriter {
  static constexpr bool reading = false;
  std::string out;
  void bytes(void* data, std::size_t n) { out.append(static_cast<const char*>(data), n); }
  std::size_t count(std::size_t n, std::size_t /*element_size*/) {
    std::uint64_t c = n;
    bytes(&c, sizeof c);
    return n;
  }
};

/// Reads them back in the same order, refusing to read past the end.
struct ByteReader {
  static constexpr bool reading = true;
  std::string_view in;
  std::size_t pos = 0;
  void bytes(void* data, std::size_t n) {
    if (in.size() - pos < n)
      throw CheckpointError("the bytes end early (" + std::to_string(in.size()) +
                            " bytes, more expected at " + std::to_string(pos) + ")");
    std::memcpy(data, in.data() + pos, n);
    pos += n;
  }
  /// An element count that cannot need more bytes than are left (a corrupt count is refused
  /// before it allocates).
  std::size_t count(std::size_t /*current*/, std::size_t element_size) {
    std::uint64_t c = 0;
    bytes(&c, sizeof c);
    if (element_size > 0 && c > (in.size() - pos) / element_size)
      throw CheckpointError("the bytes hold an array of " + std::to_string(c) +
                            " elements, more than the bytes left");
    return static_cast<std::size_t>(c);
  }
};

template <class A, class T>
requires(std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) void io(A& a, T& v) { a.bytes(&v, sizeof v); }
template <class A, class T>
requires std::is_enum_v<T>
void io(A& a, T& v) { a.bytes(&v, sizeof v); }
template <class A>
void io(A& a, bool& v) {
  std::uint8_t b = v ? 1 : 0;
  a.bytes(&b, 1);
  if (A::reading) {
    if (b > 1) throw CheckpointError("the bytes hold a flag that is neither 0 nor 1");
    v = b != 0;
  }
}
template <class A>
void io(A& a, Vec2& v) {
  io(a, v.x());
  io(a, v.y());
}
template <class A, class T, std::size_t N>
void io(A& a, std::array<T, N>& v) {
  for (T& x : v) io(a, x);
}
template <class A>
void io(A& a, std::string& v) {
  const std::size_t n = a.count(v.size(), 1);
  if (A::reading) v.assign(n, '\0');
  if (n > 0) a.bytes(v.data(), n);
}
template <class A, class T, class U>
void io(A& a, std::pair<T, U>& v) {
  io(a, v.first);
  io(a, v.second);
}
template <class A, class T>
void io(A& a, std::vector<T>& v) {
  // The smallest number of bytes one element takes, for the count's check when reading.
  constexpr std::size_t least = std::is_arithmetic_v<T> || std::is_enum_v<T> ? sizeof(T) : 1;
  const std::size_t n = a.count(v.size(), least);
  if (A::reading) v.assign(n, T{});
  if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
    if (n > 0) a.bytes(v.data(), n * sizeof(T));
  } else {
    for (T& x : v) io(a, x);
  }
}

}  // namespace bpm2d
