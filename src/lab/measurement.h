// The average stress in a measurement circle (PFC's measurement circle), from the forces the
// pairs inside it carry: for a region of area A, sigma = -(1/A) sum over its pairs of
// f_b (x) (x_b - x_a), with f_b the force on B and x_b - x_a the branch vector (Love-Weber). The
// stress is per unit thickness like the forces (N/m over m^2 of section: Pa), tension positive.
#pragma once

#include "core/vec2.h"

namespace bpm2d {

class World;

/// Pa, tension positive; xy is the symmetric part (the antisymmetric one is the pairs' couples).
struct PlaneStress {
  double xx = 0.0, yy = 0.0, xy = 0.0;
  int pairs = 0;  ///< pairs whose contact point lies in the circle
};

/// The average stress of the pairs (unbonded contacts and bonded pairs of every law) whose
/// contact point, on the centre line at the first disk's radius less half the overlap, lies within
/// `radius` of `centre`, over the circle's area. The forces are those of the World's last step.
PlaneStress measurement_circle_stress(const World& w, const Vec2& centre, double radius);

}  // namespace bpm2d
