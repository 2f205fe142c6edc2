// 2D vector type and the two products the laws need.
#pragma once

#include <Eigen/Core>

namespace bpm2d {

using Vec2 = Eigen::Vector2d;

/// z-component of the 3D cross product of two in-plane vectors.
inline double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }
/// The vector rotated by +90 degrees: the tangent t of a contact with normal n (cross(n, t) = 1).
inline Vec2 perp(const Vec2& a) { return {-a.y(), a.x()}; }

}  // namespace bpm2d
