#include "lab/measurement.h"

#include <numbers>

#include "core/world.h"

namespace bpm2d {

PlaneStress measurement_circle_stress(const World& w, const Vec2& centre, double radius) {
  PlaneStress s;
  double xx = 0.0, yy = 0.0, xy = 0.0, yx = 0.0;
  auto add = [&](std::int32_t a, std::int32_t b, const Vec2& fb) {
    const Vec2 l = w.p.x[b] - w.p.x[a];
    const double d = l.norm();
    if (!(d > 0.0)) return;
    const double overlap = w.p.r[a] + w.p.r[b] - d;
    const Vec2 contact = w.p.x[a] + (w.p.r[a] - 0.5 * overlap) / d * l;
    if ((contact - centre).squaredNorm() > radius * radius) return;
    xx += fb.x() * l.x();
    yy += fb.y() * l.y();
    xy += fb.x() * l.y();
    yx += fb.y() * l.x();
    ++s.pairs;
  };
  for (std::size_t k = 0; k < w.contacts.size(); ++k)
    add(w.contacts.a[k], w.contacts.b[k], w.contact_force(k).force_b);
  w.for_each_bond([&](const BondedPair& bp) { add(bp.a, bp.b, bp.force.force_b); });
  const double area = std::numbers::pi * radius * radius;
  s.xx = -xx / area;
  s.yy = -yy / area;
  s.xy = -0.5 * (xy + yx) / area;
  return s;
}

}  // namespace bpm2d
