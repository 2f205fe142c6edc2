// Image comparison for the visual regression tests.
#pragma once

#include <cstddef>
#include <string>

#include "render/png_io.h"

namespace bpm2d::testing {

/// Sets the Mesa settings every render test relies on; call before the first Renderer. llvmpipe
/// reads them when the first context is created. LP_NUM_THREADS is only defaulted (not forced)
/// so the determinism test can vary it in child processes.
void set_mesa_env();

struct ImageDiff {
  bool same_size = false;
  std::size_t differing = 0;  ///< pixels with some channel differing by more than the tolerance
  double fraction = 0;        ///< differing / pixel count
  int max_channel_diff = 0;
  bool match = false;  ///< same size and fraction <= the allowed fraction
  std::string describe() const;
};

/// A pixel differs when any channel differs by more than `channel_tolerance`; the images match
/// when at most `max_fraction` of the pixels differ.
ImageDiff compare_images(const RgbImage& expected, const RgbImage& actual, int channel_tolerance,
                         double max_fraction);

/// Differing pixels in red, matching pixels as a faded copy of `actual`.
RgbImage diff_image(const RgbImage& expected, const RgbImage& actual, int channel_tolerance);

}  // namespace bpm2d::testing
