// Small helpers shared by the physics tests.
#pragma once

#include "core/settings.h"

namespace bpm2d::test {

/// An 8 x 16 mm box of Rmin 0.25 mm particles: about 300 particles, genesis in well under a second.
inline GenesisSettings small_box() {
  GenesisSettings g;
  g.width = 8e-3;
  g.height = 16e-3;
  g.rmin = 0.25e-3;
  return g;
}

}  // namespace bpm2d::test
