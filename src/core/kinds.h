// The small enums shared by the simulation, its outputs and the renderer.
#pragma once

#include <cstdint>

namespace bpm2d {

/// How a bond broke: a crack's mode, and a bond's outcome in one step (None: it did not break;
/// a crack in the log is always Tension or Shear).
enum class CrackMode : std::uint8_t { None = 0, Tension = 1, Shear = 2 };
/// What a contact or bond joins: within the soft matrix (mica), at a clump interface, on a joint plane.
enum class ContactKind : std::uint8_t { Matrix = 0, ClumpInterface = 1, Joint = 2 };

inline const char* to_string(CrackMode m) {
  return m == CrackMode::Tension ? "tension" : m == CrackMode::Shear ? "shear" : "none";
}
inline const char* to_string(ContactKind k) {
  switch (k) {
    case ContactKind::Matrix: return "matrix";
    case ContactKind::ClumpInterface: return "clump_interface";
    case ContactKind::Joint: return "joint";
  }
  return "?";
}

}  // namespace bpm2d
