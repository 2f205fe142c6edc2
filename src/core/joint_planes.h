// Joint planes (paper section 3; PHYSICS.md "Joint planes"): parallel lines at dip theta from the
// platens, normal n = (-sin theta, cos theta), spacing s +/- ds. A particle's layer is the number
// of planes below it along n; a pair is on a joint when its two particles lie in different layers,
// i.e. when a plane separates their centres.
#pragma once

#include "core/random.h"
#include "core/settings.h"
#include "core/world.h"

namespace bpm2d {

/// Places the planes across the particles' extent (first offset random within one spacing) and
/// sets p.layer and world.joint_planes. Returns the number of planes.
std::size_t assign_joint_layers(World& world, const JointSettings& settings, Random& rng);

}  // namespace bpm2d
