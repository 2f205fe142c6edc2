// Four free particles, or four clumps, at once in AVX2 lanes (World::sweep_bodies). A free
// particle sums its slots, is damped and integrated; a clump sums its members' slots and forces,
// its pose is damped and integrated in the lanes, and its members are placed from it. Each does
// exactly the scalar operations of the body sweep in the same order (the slot sums lane by lane in
// slot order, the same divisions), so every result is the scalar one bit for bit. A particle near
// a wall adds the walls' forces to its slot sum through the World's own scalar function, as the
// scalar sweep does. A group with a free particle with a fixed degree of freedom is handed back
// untouched to the scalar sweep; so are all groups when the step fixes rotations
// (SolverSettings::fix_rotation). Chosen as pair_lanes.h: AVX2 and BPM2D_SIMD not "0".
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
  /// Adds the forces of the walls particle i is near (wall_mask[i] != 0) to f and m: World's
  /// wall_forces, called with `world`.
  void (*wall_forces)(void* world, std::int32_t i, Vec2& f, double& m) = nullptr;
  void* world = nullptr;
};

/// Largest squared displacement since the last neighbour build, and whether one is not a number
/// (either order of adding gives the same: a maximum and an or).
struct Displacement {
  double max2 = 0.0;
  int nonfinite = 0;
  void add(double d2) {
    if (!(d2 <= max2)) {  // larger, or not a number
      if (d2 > max2)
        max2 = d2;
      else
        nonfinite = 1;
    }
  }
};

/// The free particles bodies[4 g .. 4 g + 3] for groups g = g0 .. g1 - 1 in the lanes, their
/// displacements added to disp; returns the first group not done (g1, or a group with a fixed
/// degree of freedom, of which nothing was written).
using FreeParticlesX4 = std::int64_t (*)(const FreeParticleArrays& s, const std::int32_t* bodies,
                                         std::int64_t g0, std::int64_t g1, Displacement& disp);

/// What the clump sweep reads and writes: the members' (particles') arrays as for free particles,
/// and the clumps' own.
struct ClumpArrays {
  FreeParticleArrays p;
  Vec2* x = nullptr;  ///< centroid
  Vec2* v = nullptr;
  double* w = nullptr;
  Vec2* q = nullptr;  ///< orientation (cos, sin)
  const double* mass = nullptr;
  const double* inertia = nullptr;
  const double* scale_t = nullptr;
  const double* scale_r = nullptr;
  const std::int32_t* offset = nullptr;
  const std::int32_t* members = nullptr;
  const Vec2* rel0 = nullptr;
};

/// Clump c's net force and moment about its centroid xc from its members' forces, in member order.
inline void clump_sum(const ClumpArrays& s, std::int32_t c, const Vec2& xc, Vec2& f, double& m) {
  f = Vec2(0.0, 0.0);
  m = 0.0;
  for (std::int32_t k = s.offset[c]; k < s.offset[c + 1]; ++k) {
    const std::int32_t j = s.members[k];
    f += s.p.f[j];
    m += s.p.moment[j] + cross(s.p.x[j] - xc, s.p.f[j]);
  }
}

/// Clump c's members placed from the body's new pose: x_j = x + R(q) r_j0, v_j = v + w perp(r).
inline void place_members(const ClumpArrays& s, std::int32_t c, const Vec2& x, const Vec2& q, const Vec2& v,
                          double w, Displacement& disp) {
  for (std::int32_t k = s.offset[c]; k < s.offset[c + 1]; ++k) {
    const std::int32_t j = s.members[k];
    const Vec2& r0 = s.rel0[k];
    const Vec2 r = q.x() * r0 + q.y() * perp(r0);
    const Vec2 xj = x + r;
    s.p.x[j] = xj;
    s.p.v[j] = v + w * perp(r);
    s.p.w[j] = w;
    s.p.rot[j] += w * s.p.dt;
    disp.add((xj - s.p.x_build[j]).squaredNorm());
  }
}

/// Clumps ~bodies[0..3] in the lanes (members' slot sums and walls, the four poses in lanes, the
/// members placed), their displacements added to disp. Not for steps that fix rotations.
using ClumpsX4 = void (*)(const ClumpArrays& s, const std::int32_t* bodies, Displacement& disp);

/// The lanes' kernels when this CPU has AVX2 and BPM2D_SIMD is not "0", else nullptr.
FreeParticlesX4 free_particles_x4();
ClumpsX4 clumps_x4();

}  // namespace bpm2d
