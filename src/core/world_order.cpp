// World: the particles renumbered (compact, permute, sort_spatially): every array that
// names a particle or a pair follows the new order.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "core/world.h"

namespace bpm2d {

namespace {
template <class T>
void pick_entries(std::vector<T>& v, const std::vector<std::size_t>& from) {
  std::vector<T> out(from.size());
  for (std::size_t u = 0; u < from.size(); ++u) out[u] = v[from[u]];
  v = std::move(out);
}

/// How permute renumbers one law's pairs: new entry u is old entry from[u], with ends a[u] < b[u]
/// sorted by (a, b); flip[u] is set when the old A became the new B.
struct PairRenumber {
  std::vector<std::size_t> from;
  std::vector<std::int32_t> a, b;
  std::vector<std::uint8_t> flip;
  /// Takes each of the law's per-pair arrays in the new order.
  template <class... V>
  void pick(V&... arrays) const {
    (pick_entries(arrays, from), ...);
  }
};

PairRenumber renumber_pairs(const std::vector<std::int32_t>& a, const std::vector<std::int32_t>& b,
                            const std::vector<std::int32_t>& remap) {
  std::vector<std::size_t> kept;
  std::vector<std::pair<std::int32_t, std::int32_t>> ends;
  for (std::size_t k = 0; k < a.size(); ++k) {
    const std::int32_t na = remap[a[k]], nb = remap[b[k]];
    if (na < 0 || nb < 0) continue;
    kept.push_back(k);
    ends.emplace_back(std::min(na, nb), std::max(na, nb));
  }
  std::vector<std::size_t> idx(kept.size());
  for (std::size_t k = 0; k < idx.size(); ++k) idx[k] = k;
  std::sort(idx.begin(), idx.end(), [&](std::size_t u, std::size_t v) { return ends[u] < ends[v]; });
  PairRenumber r;
  for (std::size_t u : idx) {
    const std::size_t k = kept[u];
    r.from.push_back(k);
    r.a.push_back(ends[u].first);
    r.b.push_back(ends[u].second);
    r.flip.push_back(remap[a[k]] > remap[b[k]] ? 1 : 0);
  }
  return r;
}

}  // namespace

void World::compact(const std::vector<std::uint8_t>& keep) {
  std::vector<std::int32_t> order;
  for (std::size_t i = 0; i < keep.size(); ++i)
    if (keep[i]) order.push_back(static_cast<std::int32_t>(i));
  permute(order);
}

void World::permute(const std::vector<std::int32_t>& order) {
  const std::size_t n = p.size();
  std::vector<std::int32_t> remap(n, -1);
  for (std::size_t k = 0; k < order.size(); ++k) remap[order[k]] = static_cast<std::int32_t>(k);
  auto pick = [&](auto& vec) {
    std::remove_reference_t<decltype(vec)> out(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) out[k] = vec[order[k]];
    vec = std::move(out);
  };
  pick(p.x);
  pick(p.v);
  pick(p.f);
  pick(p.w);
  pick(p.moment);
  pick(p.rot);
  pick(p.r);
  pick(p.mass);
  pick(p.inertia);
  pick(p.scale_t);
  pick(p.scale_r);
  pick(p.kn);
  pick(p.ks);
  pick(p.mu);
  pick(p.material);
  pick(p.fixed);
  pick(p.x_ref);
  pick(p.clump);
  pick(p.layer);
  // Each particle's stored wall shear forces go with it ([w * N + i]; the next rebuild keeps them
  // for the particles still within reach of each wall).
  if (wall_fs_.size() == walls.size() * n) {
    std::vector<double> fs(walls.size() * order.size());
    for (std::size_t w = 0; w < walls.size(); ++w)
      for (std::size_t k = 0; k < order.size(); ++k)
        fs[w * order.size() + k] = wall_fs_[w * n + static_cast<std::size_t>(order[k])];
    wall_fs_ = std::move(fs);
  }
  // Bonded pairs keep their state; renumbered pairs are re-sorted by (a, b) with a < b.
  {
    const PairRenumber r = renumber_pairs(bonds.a, bonds.b, remap);
    Bonds& d = bonds;
    d.a = r.a;
    d.b = r.b;
    r.pick(d.law, d.state, d.contact, d.contact_fs, d.contact_fn, d.intact, d.kind);
    // If the pair's direction flipped (n -> -n, t -> -t), the shear force on the new B is minus
    // that on the old B along -t, so fs is unchanged; the couple on the new B is minus the old one.
    for (std::size_t u = 0; u < r.from.size(); ++u)
      if (r.flip[u]) d.state[u].m = -d.state[u].m;
    d.broke.assign(d.size(), CrackMode::None);
  }
  {
    // A flipped smooth joint sees n_j -> -n_j and du -> -du: U_n and fs are unchanged; its side
    // follows the (renumbered) bands.
    const PairRenumber r = renumber_pairs(smooth_joints.a, smooth_joints.b, remap);
    SmoothJoints& d = smooth_joints;
    d.a = r.a;
    d.b = r.b;
    r.pick(d.law, d.contact, d.state, d.contact_fn, d.intact);
    d.side.resize(d.size());
    for (std::size_t u = 0; u < d.size(); ++u) d.side[u] = p.layer[d.b[u]] > p.layer[d.a[u]] ? 1 : -1;
    d.broke.assign(d.size(), CrackMode::None);
  }
  {
    const PairRenumber r = renumber_pairs(flat_joints.a, flat_joints.b, remap);
    FlatJoints& d = flat_joints;
    d.a = r.a;
    d.b = r.b;
    r.pick(d.joint, d.state, d.intact, d.kind, d.net, d.contact_fn, d.bond, d.contact);
    for (std::size_t u = 0; u < d.size(); ++u) {
      if (!r.flip[u]) continue;
      // A flipped pair sees its interface from the other side: s_e -> -s_e, the elements in
      // reverse order (gaps and shear stresses belong to the element, not to the side).
      FlatJointState& fs = d.state[u];
      const int ne = d.joint[u].elements;
      std::uint8_t bonded = 0;
      for (int e = 0; e < ne; ++e)
        if (fs.bonded & (1u << e)) bonded = static_cast<std::uint8_t>(bonded | (1u << (ne - 1 - e)));
      std::reverse(fs.g.begin(), fs.g.begin() + ne);
      std::reverse(fs.tau.begin(), fs.tau.begin() + ne);
      fs.bonded = bonded;
      d.net[u].m = -d.net[u].m;
    }
    d.broke.assign(d.size(), FlatJointBreaks{});
  }
  {
    // Unbonded contacts keep their shear force as bonded pairs do (a flipped pair's fs is unchanged,
    // as above); the next rebuild merges them with the candidates it finds.
    const PairRenumber r = renumber_pairs(contacts.a, contacts.b, remap);
    contacts.a = r.a;
    contacts.b = r.b;
    r.pick(contacts.law, contacts.fs, contacts.fn);
  }
  order_bonds();
  contact_slot_.clear();
  cracks.clear();
  need_rebuild_ = true;
  rmax_ = 0.0;
  for (double r : p.r) rmax_ = std::max(rmax_, r);
  if (clumps.size() > 0) build_clumps();
}

void World::sort_spatially() {
  const std::size_t n = p.size();
  if (n < 2) return;
  double xmin = p.x[0].x(), ymin = p.x[0].y();
  for (const auto& x : p.x) {
    xmin = std::min(xmin, x.x());
    ymin = std::min(ymin, x.y());
  }
  // Morton (Z-order) code of each particle's cell: neighbours in space become neighbours in memory.
  const double cell = 2.0 * rmax_;
  auto spread = [](std::uint32_t v) {
    std::uint64_t x = v;
    x = (x | (x << 16)) & 0x0000FFFF0000FFFFULL;
    x = (x | (x << 8)) & 0x00FF00FF00FF00FFULL;
    x = (x | (x << 4)) & 0x0F0F0F0F0F0F0F0FULL;
    x = (x | (x << 2)) & 0x3333333333333333ULL;
    x = (x | (x << 1)) & 0x5555555555555555ULL;
    return x;
  };
  std::vector<std::uint64_t> code(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto cx = static_cast<std::uint32_t>((p.x[i].x() - xmin) / cell);
    const auto cy = static_cast<std::uint32_t>((p.x[i].y() - ymin) / cell);
    code[i] = spread(cx) | (spread(cy) << 1);
  }
  std::vector<std::int32_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<std::int32_t>(i);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::int32_t a, std::int32_t b) { return code[a] < code[b]; });
  permute(order);
}

}  // namespace bpm2d
