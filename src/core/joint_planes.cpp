#include "core/joint_planes.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace bpm2d {

std::size_t assign_joint_layers(World& w, const JointSettings& js, Random& rng) {
  w.joint_planes.clear();
  if (!js.enabled || w.p.size() == 0) return 0;
  const double th = js.dip_deg * std::numbers::pi / 180.0;
  const Vec2 n(-std::sin(th), std::cos(th));
  double smin = n.dot(w.p.x[0]), smax = smin;
  for (const auto& x : w.p.x) {
    smin = std::min(smin, n.dot(x));
    smax = std::max(smax, n.dot(x));
  }
  double d = smin + rng.uniform() * js.spacing;
  while (d < smax) {
    w.joint_planes.push_back({n, d});
    d += std::max(0.1 * js.spacing,
                  rng.uniform(js.spacing - js.spacing_spread, js.spacing + js.spacing_spread));
  }
  for (std::size_t i = 0; i < w.p.size(); ++i) {
    const double s = n.dot(w.p.x[i]);
    std::int32_t layer = 0;
    for (const auto& pl : w.joint_planes)
      if (pl.offset < s) ++layer;
    w.p.layer[i] = layer;
  }
  w.invalidate_neighbours();
  return w.joint_planes.size();
}

}  // namespace bpm2d
