// Colour maps of the figures. Internal to bpm2d_render.
#pragma once

#include "render/renderer.h"

namespace bpm2d::colormap {

/// Sequential map (viridis-like, perceptually ordered, readable in greyscale), t in [0, 1].
Rgb sequential(float t);
/// Diverging map for signed values, t in [-1, 1]: blue (tension, < 0) - light grey - red
/// (compression, > 0). The neutral is grey, not white, so zero-stress disks stay visible.
Rgb diverging(float t);

}  // namespace bpm2d::colormap
