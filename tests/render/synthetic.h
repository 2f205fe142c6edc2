// Deterministic synthetic Snapshots for the renderer's tests and benchmark: a hexagonal packing
// with clumps, bonded links carrying +/- forces, cracks, joint planes, fragments, displacement
// and stress fields, platens and a loading curve. No randomness from <random> (its distributions
// differ between standard libraries): an integer hash gives every pseudo-random choice.
#pragma once

#include "render/snapshot.h"

namespace bpm2d::testing {

struct SyntheticOptions {
  int cols = 10, rows = 20;  ///< particles per row, rows
  float radius = 1e-3f;      ///< lattice radius (m); actual radii are 85-100% of it
  int clumps = 6;            ///< clumps of ~7 particles
  int cracks = 2;
  int planes = 2;  ///< joint planes
  int curve_samples = 60;
  float link_keep = 1.0f;  ///< fraction of lattice neighbour pairs that become links
};

Snapshot make_synthetic(const SyntheticOptions& options = {});

}  // namespace bpm2d::testing
