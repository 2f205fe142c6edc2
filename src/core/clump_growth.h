// Clump growth (paper section 2.1): "each clump is grown by identifying the current particles as a
// seed particle and then adding adjacent particles to the clump until the clump size has reached
// assigned value", repeated until the clumped content is reached.
#pragma once

#include "core/random.h"
#include "core/settings.h"
#include "core/world.h"

namespace bpm2d {

/// Marks clumps in p.clump and gives their members material `clump_material`. A seed is drawn at
/// random among unclumped particles, with a radius uniform in [radius - spread, radius + spread];
/// touching unclumped particles join, nearest centre first, while their centre lies within that
/// radius of the seed's centre; seeds follow until the clumped fraction of the solid area reaches
/// the content. Returns the clumped fraction reached. Rigid bodies are made by World::build_clumps.
double grow_clumps(World& world, const ClumpSettings& settings, std::int32_t clump_material, Random& rng);

}  // namespace bpm2d
