// A World's state as bytes and back: what a checkpoint holds, so that a run stopped after any
// step goes on bit for bit (the step reads nothing that is not in these bytes, the rules aside).
// No I/O here: the file around the bytes (header, checksum, atomic rename) is the caller's.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

#include "core/bytes.h"
#include "core/world.h"

namespace bpm2d {

/// Bumped whenever a field is added to, removed from or reordered in the bytes.
constexpr std::uint32_t kWorldBytesVersion = 3;  ///< 3: the walls' radii as a trailer

/// Every piece of state the step reads or advances: particles, clumps, contacts and the three
/// bond arrays with their forces and histories, walls, the crack log, joint planes, the time,
/// step count and time step, the step and wall settings, and the neighbour bookkeeping (the
/// contact list as built, the displacement since the build, the gather's slots), so that the
/// next neighbour rebuild falls on the same step. Not in the bytes: World::rules (the materials
/// and pair rules come from the scenario) and the thread governor (it chooses a thread count,
/// which changes no result).
std::string serialize_world(const World& w);

/// Overwrites w's state with bytes from serialize_world. w must already hold the rules the saved
/// World had (World::rules); its settings and state are replaced. Throws CheckpointError (and
/// leaves w unchanged) when the bytes are truncated, have bytes left over, or hold sizes and
/// indices that do not fit together.
void deserialize_world(std::string_view bytes, World& w);

}  // namespace bpm2d
