#include "render/colormap.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace bpm2d::colormap {
namespace {

template <std::size_t N>
Rgb lerp_stops(const std::array<Rgb, N>& stops, float t) {
  if (!std::isfinite(t)) t = 0;
  t = std::clamp(t, 0.0f, 1.0f) * static_cast<float>(N - 1);
  const std::size_t i = std::min(static_cast<std::size_t>(t), N - 2);
  const float f = t - static_cast<float>(i);
  auto mix = [f](std::uint8_t a, std::uint8_t b) {
    return static_cast<std::uint8_t>(std::lround(a + (static_cast<float>(b) - a) * f));
  };
  const Rgb& a = stops[i];
  const Rgb& b = stops[i + 1];
  return Rgb{mix(a.r, b.r), mix(a.g, b.g), mix(a.b, b.b)};
}

// Viridis sampled at 9 evenly spaced points.
constexpr std::array<Rgb, 9> kSequential{{{68, 1, 84},
                                          {71, 44, 122},
                                          {59, 81, 139},
                                          {44, 113, 142},
                                          {33, 144, 141},
                                          {39, 173, 129},
                                          {92, 200, 99},
                                          {170, 220, 50},
                                          {253, 231, 37}}};

constexpr std::array<Rgb, 5> kDiverging{
    {{33, 102, 172}, {146, 197, 222}, {225, 225, 225}, {244, 165, 130}, {178, 24, 43}}};

}  // namespace

Rgb sequential(float t) { return lerp_stops(kSequential, t); }
Rgb diverging(float t) { return lerp_stops(kDiverging, 0.5f * (t + 1.0f)); }

}  // namespace bpm2d::colormap

namespace bpm2d {

std::vector<Rgb> default_clump_palette() {
  static constexpr std::uint8_t kColours[12][3] = {
      {255, 127, 14}, {44, 160, 44},  {214, 39, 40},   {148, 103, 189}, {140, 86, 75},   {227, 119, 194},
      {188, 189, 34}, {23, 190, 207}, {255, 187, 120}, {152, 223, 138}, {197, 176, 213}, {127, 127, 127}};
  std::vector<Rgb> out;
  for (const auto& c : kColours) out.push_back(Rgb{c[0], c[1], c[2]});
  return out;
}

}  // namespace bpm2d
