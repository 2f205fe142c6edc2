#include "lab/specimen_block.h"

#include <algorithm>
#include <stdexcept>

namespace bpm2d {

World tiled(const World& base, int nx, int ny) {
  if (base.smooth_joints.size() > 0 || base.flat_joints.size() > 0)
    throw std::invalid_argument("a block of tiles copies parallel bonds only");
  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
  for (std::size_t i = 0; i < base.p.size(); ++i) {
    xmin = std::min(xmin, base.p.x[i].x() - base.p.r[i]);
    xmax = std::max(xmax, base.p.x[i].x() + base.p.r[i]);
    ymin = std::min(ymin, base.p.x[i].y() - base.p.r[i]);
    ymax = std::max(ymax, base.p.x[i].y() + base.p.r[i]);
  }
  World w;
  w.rules = base.rules;
  w.set_step_settings(base.step_settings());
  w.set_wall_settings(base.wall_settings());
  w.joint_planes = base.joint_planes;
  const std::size_t n = base.p.size();
  std::int32_t clump_ids = 0;
  for (std::int32_t c : base.p.clump) clump_ids = std::max(clump_ids, c + 1);
  for (int ty = 0; ty < ny; ++ty)
    for (int tx = 0; tx < nx; ++tx) {
      const Vec2 shift(tx * (xmax - xmin), ty * (ymax - ymin));
      const auto tile = static_cast<std::int32_t>(ty * nx + tx);
      for (std::size_t i = 0; i < n; ++i) {
        const std::int32_t j = w.add_particle(base.p.x[i] + shift, base.p.r[i], base.p.material[i]);
        w.p.clump[j] = base.p.clump[i] < 0 ? -1 : base.p.clump[i] + tile * clump_ids;
        w.p.layer[j] = base.p.layer[i];
      }
      const auto off = static_cast<std::int32_t>(tile * static_cast<std::int32_t>(n));
      Bonds& b = w.bonds;
      for (std::size_t k = 0; k < base.bonds.size(); ++k) {
        b.a.push_back(base.bonds.a[k] + off);
        b.b.push_back(base.bonds.b[k] + off);
        b.law.push_back(base.bonds.law[k]);
        b.state.push_back(base.bonds.state[k]);
        b.contact.push_back(base.bonds.contact[k]);
        b.contact_fs.push_back(base.bonds.contact_fs[k]);
        b.contact_fn.push_back(base.bonds.contact_fn[k]);
        b.intact.push_back(base.bonds.intact[k]);
        b.kind.push_back(base.bonds.kind[k]);
      }
    }
  w.bonds.broke.assign(w.bonds.size(), CrackMode::None);
  w.order_bonds();
  if (base.clumps.size() > 0) w.build_clumps();
  w.invalidate_neighbours();
  return w;
}

}  // namespace bpm2d
