// The small enums shared by the simulation, its outputs and the renderer.
#pragma once

#include <cstdint>

namespace bpm2d {

enum class CrackMode : std::uint8_t { Tension = 0, Shear = 1 };
/// What a contact or bond joins: within the soft matrix (mica), at a clump interface, on a joint plane.
enum class ContactKind : std::uint8_t { Matrix = 0, ClumpInterface = 1, Joint = 2 };

inline const char* to_string(CrackMode m) { return m == CrackMode::Tension ? "tension" : "shear"; }
inline const char* to_string(ContactKind k) {
  switch (k) {
    case ContactKind::Matrix: return "matrix";
    case ContactKind::ClumpInterface: return "clump_interface";
    case ContactKind::Joint: return "joint";
  }
  return "?";
}

}  // namespace bpm2d
