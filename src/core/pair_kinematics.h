// Relative motion of two disks over one step: the input every pair law takes.
#pragma once

#include <cmath>

#include "core/vec2.h"

namespace bpm2d {

/// Geometry and incremental relative motion of particle B with respect to particle A.
/// n points from A to B, t = perp(n). The contact point sits in the middle of the overlap (or gap):
/// at distance la = RA - U/2 from A's centre and lb = RB - U/2 from B's, so la + lb = d.
struct PairKinematics {
  Vec2 n{1.0, 0.0};
  double overlap = 0.0;  ///< U = RA + RB - d (m), positive when the disks overlap
  double la = 0.0;       ///< m
  double lb = 0.0;       ///< m
  double dun = 0.0;      ///< normal relative displacement this step (m), positive = separating
  double dus = 0.0;      ///< tangential relative displacement this step (m), along t
  double dtheta = 0.0;   ///< relative rotation this step (rad), B minus A
};

/// Force on B and moments on both particles from one pair; A receives -force_b.
struct PairForce {
  Vec2 force_b{0.0, 0.0};  ///< N (per metre of thickness)
  double moment_a = 0.0;   ///< N m
  double moment_b = 0.0;   ///< N m
};

/// Velocities are those of the last half step, so v dt is exactly the motion from the previous
/// positions to the current ones (central difference).
inline PairKinematics pair_kinematics(const Vec2& xa, const Vec2& xb, double ra, double rb, const Vec2& va,
                                      const Vec2& vb, double wa, double wb, double dt) {
  PairKinematics k;
  const Vec2 dx = xb - xa;
  const double d = std::sqrt(dx.squaredNorm());
  k.n = d > 0.0 ? Vec2(dx / d) : Vec2(1.0, 0.0);
  const Vec2 t = perp(k.n);
  k.overlap = ra + rb - d;
  k.la = ra - 0.5 * k.overlap;
  k.lb = rb - 0.5 * k.overlap;
  // Contact-point velocity of B minus that of A: omega x r with r_A = la n and r_B = -lb n.
  const Vec2 vrel = vb - va - (wb * k.lb + wa * k.la) * t;
  k.dun = vrel.dot(k.n) * dt;
  k.dus = vrel.dot(t) * dt;
  k.dtheta = (wb - wa) * dt;
  return k;
}

}  // namespace bpm2d
