#include "golden.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>

namespace bpm2d::testing {

void set_mesa_env() {
  setenv("GALLIUM_DRIVER", "llvmpipe", 1);  // softpipe would rasterise differently
  setenv("LP_NUM_THREADS", "2", 0);
}

std::string ImageDiff::describe() const {
  if (!same_size) return "image sizes differ";
  char buf[160];
  std::snprintf(buf, sizeof(buf), "%zu pixels differ (%.4f%%), max channel difference %d", differing,
                100.0 * fraction, max_channel_diff);
  return buf;
}

ImageDiff compare_images(const RgbImage& e, const RgbImage& a, int tol, double max_fraction) {
  ImageDiff d;
  d.same_size = e.width == a.width && e.height == a.height && e.rgb.size() == a.rgb.size() &&
                e.rgb.size() == static_cast<std::size_t>(e.width) * e.height * 3;
  if (!d.same_size) return d;
  const std::size_t n = static_cast<std::size_t>(e.width) * e.height;
  for (std::size_t i = 0; i < n; ++i) {
    int m = 0;
    for (int c = 0; c < 3; ++c) m = std::max(m, std::abs(e.rgb[3 * i + c] - a.rgb[3 * i + c]));
    d.max_channel_diff = std::max(d.max_channel_diff, m);
    if (m > tol) ++d.differing;
  }
  d.fraction = n ? static_cast<double>(d.differing) / static_cast<double>(n) : 0;
  d.match = d.fraction <= max_fraction;
  return d;
}

RgbImage diff_image(const RgbImage& e, const RgbImage& a, int tol) {
  RgbImage out = a;
  if (e.rgb.size() != a.rgb.size()) return out;
  const std::size_t n = a.rgb.size() / 3;
  for (std::size_t i = 0; i < n; ++i) {
    int m = 0;
    for (int c = 0; c < 3; ++c) m = std::max(m, std::abs(e.rgb[3 * i + c] - a.rgb[3 * i + c]));
    for (int c = 0; c < 3; ++c) {
      out.rgb[3 * i + c] =
          m > tol ? (c == 0 ? 255 : 0) : static_cast<std::uint8_t>(192 + a.rgb[3 * i + c] / 4);
    }
  }
  return out;
}

}  // namespace bpm2d::testing
