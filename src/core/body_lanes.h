// Four free particles at once in AVX2 lanes (World::sweep_bodies): each sums its slots, is damped
// and integrated, with exactly the scalar operations of the body sweep in the same order (the
// slot sums lane by lane in slot order, one division for 1 / m, one for the rotation), so every
// result is the scalar one bit for bit. A group with a particle near a wall or with a fixed degree
// of freedom is handed back untouched to the scalar sweep; so are all groups when the step fixes
// rotations (StepSettings::fix_rotation). Chosen as pair_lanes.h: AVX2 and BPM2D_SIMD not "0".
#pragma once

#include <cstdint>

#include "core/pair_lanes.h"
#include "core/vec2.h"

namespace bpm2d {

/// What the free-particle sweep reads and writes (World::p, its slots and its build positions).
struct FreeParticleArrays {
  Vec2* x = nullptr;
  Vec2* v = nullptr;
  Vec2* f = nullptr;
  double* w = nullptr;
  double* moment = nullptr;
  double* rot = nullptr;
  const double* mass = nullptr;
  const double* inertia = nullptr;
  const double* scale_t = nullptr;
  const double* scale_r = nullptr;
  const std::uint8_t* fixed = nullptr;
  const std::uint8_t* wall_mask = nullptr;
  const Vec2* x_build = nullptr;
  const std::int32_t* slot_offset = nullptr;
  const ForceSlot* slots = nullptr;
  double dt = 0.0;
  double alpha = 0.0;  ///< local damping
};

/// Particles idx[0..3]: true when done in the lanes, with d2[j] the squared displacement of
/// idx[j] since the build; false when nothing was written (a wall near, a fixed degree).
using FreeParticlesX4 = bool (*)(const FreeParticleArrays& s, const std::int32_t* idx, double* d2);

/// The lanes' kernel when this CPU has AVX2 and BPM2D_SIMD is not "0", else nullptr.
FreeParticlesX4 free_particles_x4();

}  // namespace bpm2d
