// A larger block of the same material: copies of a specimen side by side, for timing (the bench's
// scaling table, the ESyS export's scaling runs). Not a material: nothing is bonded across the
// seams.
#pragma once

#include "core/world.h"

namespace bpm2d {

/// A block of nx x ny copies of a specimen side by side: particles, clumps, layers and bonds
/// copied, nothing bonded across the seams. Throws std::invalid_argument for smooth or flat joints.
World tiled(const World& base, int nx, int ny);

}  // namespace bpm2d
