#include "core/world.h"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include "core/random.h"
#include "core/smooth_joint.h"

namespace bpm2d {

namespace {
constexpr double kPi = std::numbers::pi;

}  // namespace

std::size_t Bonds::count_intact() const {
  return static_cast<std::size_t>(std::count(intact.begin(), intact.end(), std::uint8_t{1}));
}

namespace {
std::size_t count_set(const std::vector<std::uint8_t>& v) {
  return static_cast<std::size_t>(std::count_if(v.begin(), v.end(), [](std::uint8_t x) { return x != 0; }));
}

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

std::size_t World::intact_bond_count() const {
  return bonds.count_intact() + count_set(smooth_joints.intact) + count_set(flat_joints.intact);
}

std::int32_t World::bond_a(BondRef r) const {
  switch (r.law) {
    case BondLaw::Parallel: return bonds.a[r.k];
    case BondLaw::Smooth: return smooth_joints.a[r.k];
    case BondLaw::Flat: return flat_joints.a[r.k];
  }
  return -1;
}

std::int32_t World::bond_b(BondRef r) const {
  switch (r.law) {
    case BondLaw::Parallel: return bonds.b[r.k];
    case BondLaw::Smooth: return smooth_joints.b[r.k];
    case BondLaw::Flat: return flat_joints.b[r.k];
  }
  return -1;
}

BondedPair World::bonded_pair(BondRef r) const {
  BondedPair q;
  const std::int32_t k = r.k;
  switch (r.law) {
    case BondLaw::Parallel:
      q = {bonds.a[k],
           bonds.b[k],
           bonds.kind[k],
           bonds.intact[k] != 0,
           bonds.intact[k] ? bonds.state[k].fn : 0.0,
           bonds.contact_fn[k],
           slot_force(bond_slot_, k)};
      break;
    case BondLaw::Smooth:
      // fn = -kn A U_n carries both signs: its compression is contact_fn, so tension is its
      // positive part only.
      q = {smooth_joints.a[k],
           smooth_joints.b[k],
           ContactKind::Joint,
           smooth_joints.intact[k] != 0,
           smooth_joints.intact[k] ? std::max(smooth_joints.state[k].fn, 0.0) : 0.0,
           smooth_joints.contact_fn[k],
           slot_force(smooth_slot_, k)};
      break;
    case BondLaw::Flat:
      q = {flat_joints.a[k],
           flat_joints.b[k],
           flat_joints.kind[k],
           flat_joints.intact[k] != 0,
           flat_joints.intact[k] ? flat_joints.net[k].fn : 0.0,
           flat_joints.contact_fn[k],
           slot_force(flat_slot_, k)};
      break;
  }
  return q;
}

const std::vector<std::int32_t>& World::slots_of(BondLaw law) const {
  switch (law) {
    case BondLaw::Smooth: return smooth_slot_;
    case BondLaw::Flat: return flat_slot_;
    case BondLaw::Parallel: break;
  }
  return bond_slot_;
}

PairForce World::slot_force(const std::vector<std::int32_t>& slot_of, std::size_t k) const {
  if (2 * k + 1 >= slot_of.size()) return PairForce{};
  const Slot& sa = slots_[static_cast<std::size_t>(slot_of[2 * k])];
  const Slot& sb = slots_[static_cast<std::size_t>(slot_of[2 * k + 1])];
  return PairForce{sb.f, sa.m, sb.m};
}

PairForce World::bond_force(BondRef r) const {
  return slot_force(slots_of(r.law), static_cast<std::size_t>(r.k));
}

void World::set_bond_force(BondRef r, const PairForce& f) {
  const std::vector<std::int32_t>& slot_of = slots_of(r.law);
  if (2 * static_cast<std::size_t>(r.k) + 1 >= slot_of.size())
    throw std::logic_error("set_bond_force: the pair has no slots yet (rebuild the neighbours first)");
  scatter(slot_of.data(), r.k, f);
}

void World::order_bonds() {
  // The lists change: the slots of the old ones mean nothing for the new (forces read zero until
  // the next step builds them again).
  bond_slot_.clear();
  smooth_slot_.clear();
  flat_slot_.clear();
  bond_order_.clear();
  bond_order_.reserve(bonds.size() + smooth_joints.size() + flat_joints.size());
  for (std::size_t k = 0; k < bonds.size(); ++k)
    bond_order_.push_back({BondLaw::Parallel, static_cast<std::int32_t>(k)});
  for (std::size_t k = 0; k < smooth_joints.size(); ++k)
    bond_order_.push_back({BondLaw::Smooth, static_cast<std::int32_t>(k)});
  for (std::size_t k = 0; k < flat_joints.size(); ++k)
    bond_order_.push_back({BondLaw::Flat, static_cast<std::int32_t>(k)});
  // Each array is sorted by (a, b) and no pair is in two: a stable sort by the ends merges them.
  std::stable_sort(bond_order_.begin(), bond_order_.end(), [this](BondRef u, BondRef v) {
    const std::int32_t ua = bond_a(u), va = bond_a(v);
    return ua < va || (ua == va && bond_b(u) < bond_b(v));
  });
  bond_adj_dirty_ = true;
}

void Adjacency::build(std::size_t n, const std::vector<std::int32_t>& a, const std::vector<std::int32_t>& b) {
  offset.assign(n + 1, 0);
  for (std::size_t k = 0; k < a.size(); ++k) {
    ++offset[a[k] + 1];
    ++offset[b[k] + 1];
  }
  for (std::size_t i = 0; i < n; ++i) offset[i + 1] += offset[i];
  entry.resize(offset[n]);
  std::vector<std::int32_t> fill(offset.begin(), offset.end() - 1);
  // Interactions are visited in index order, so each particle's list is in ascending order:
  // the gather sums in a fixed order whatever the thread count.
  for (std::size_t k = 0; k < a.size(); ++k) {
    const auto kk = static_cast<std::int32_t>(k);
    entry[fill[a[k]]++] = kk << 1;
    entry[fill[b[k]]++] = (kk << 1) | 1;
  }
}

std::int32_t World::add_material(const MaterialSettings& m) {
  rules.materials.push_back(m);
  return static_cast<std::int32_t>(rules.materials.size() - 1);
}

std::int32_t World::add_wall(const Wall& w) {
  walls.push_back(w);
  need_rebuild_ = true;
  return static_cast<std::int32_t>(walls.size() - 1);
}

std::int32_t World::add_particle(const Vec2& x, double r, std::int32_t material) {
  p.x.push_back(x);
  p.v.emplace_back(0.0, 0.0);
  p.f.emplace_back(0.0, 0.0);
  p.w.push_back(0.0);
  p.moment.push_back(0.0);
  p.rot.push_back(0.0);
  p.r.push_back(0.0);
  p.mass.push_back(0.0);
  p.inertia.push_back(0.0);
  p.scale_t.push_back(1.0);
  p.scale_r.push_back(1.0);
  const MaterialSettings& m = rules.materials.at(static_cast<std::size_t>(material));
  p.kn.push_back(particle_kn(m));
  p.ks.push_back(particle_ks(m));
  p.mu.push_back(m.mu);
  p.material.push_back(material);
  p.fixed.push_back(0);
  p.x_ref.push_back(x);
  p.clump.push_back(-1);
  p.layer.push_back(-1);
  const auto i = static_cast<std::int32_t>(p.x.size() - 1);
  set_radius(i, r);
  bond_adj_dirty_ = true;
  return i;
}

void World::set_radius(std::int32_t i, double r) {
  const double rho = rules.materials[static_cast<std::size_t>(p.material[i])].density * step_.mass_scale;
  p.r[i] = r;
  p.mass[i] = rho * kPi * r * r * kThickness;
  p.inertia[i] = 0.5 * p.mass[i] * r * r;
  rmax_ = std::max(rmax_, r);
  need_rebuild_ = true;
}

void World::set_material(std::int32_t i, std::int32_t material) {
  const MaterialSettings& m = rules.materials.at(static_cast<std::size_t>(material));
  p.material[i] = material;
  p.kn[i] = particle_kn(m);
  p.ks[i] = particle_ks(m);
  p.mu[i] = m.mu;
  set_radius(i, p.r[i]);
}

void World::build_clumps() {
  clumps = Clumps{};
  const std::size_t n = p.size();
  std::vector<std::vector<std::int32_t>> members;
  std::vector<std::int32_t> old_to_new;
  for (std::size_t i = 0; i < n; ++i) {
    const std::int32_t c = p.clump[i];
    if (c < 0) continue;
    if (static_cast<std::size_t>(c) >= old_to_new.size()) old_to_new.resize(c + 1, -1);
    if (old_to_new[c] < 0) {
      old_to_new[c] = static_cast<std::int32_t>(members.size());
      members.emplace_back();
    }
    p.clump[i] = old_to_new[c];
    members[old_to_new[c]].push_back(static_cast<std::int32_t>(i));
  }
  const std::size_t nc = members.size();
  clumps.x.resize(nc);
  clumps.v.assign(nc, Vec2(0, 0));
  clumps.w.assign(nc, 0.0);
  clumps.q.assign(nc, Vec2(1, 0));
  clumps.mass.resize(nc);
  clumps.inertia.resize(nc);
  clumps.scale_t.assign(nc, 1.0);
  clumps.scale_r.assign(nc, 1.0);
  clumps.offset.assign(1, 0);
  for (std::size_t c = 0; c < nc; ++c) {
    for (auto j : members[c]) {
      clumps.members.push_back(j);
      p.v[j].setZero();
      p.w[j] = 0.0;
    }
    clumps.offset.push_back(static_cast<std::int32_t>(clumps.members.size()));
  }
  clumps.rel0.resize(clumps.members.size());
  update_clump_mass();
  need_rebuild_ = true;
}

void World::update_clump_mass() {
  for (std::size_t c = 0; c < clumps.size(); ++c) {
    double m = 0.0;
    Vec2 xm(0, 0);
    for (std::int32_t s = clumps.offset[c]; s < clumps.offset[c + 1]; ++s) {
      const auto j = clumps.members[s];
      m += p.mass[j];
      xm += p.mass[j] * p.x[j];
    }
    const Vec2 centre = xm / m;
    double inertia = 0.0;
    for (std::int32_t s = clumps.offset[c]; s < clumps.offset[c + 1]; ++s) {
      const auto j = clumps.members[s];
      const Vec2 r = p.x[j] - centre;
      inertia += p.inertia[j] + p.mass[j] * r.squaredNorm();
      // offsets in the body frame: rotate the world offset back by the current orientation
      const Vec2& q = clumps.q[c];
      clumps.rel0[s] = Vec2(q.x() * r.x() + q.y() * r.y(), -q.y() * r.x() + q.x() * r.y());
    }
    clumps.x[c] = centre;
    clumps.mass[c] = m;
    clumps.inertia[c] = inertia;
  }
}

double World::clumped_fraction() const {
  double all = 0.0, in = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double a = p.r[i] * p.r[i];
    all += a;
    if (p.clump[i] >= 0) in += a;
  }
  return all > 0.0 ? in / all : 0.0;
}

void World::set_step_settings(const SolverSettings& s) {
  step_ = s;
  for (std::size_t i = 0; i < p.size(); ++i) set_radius(static_cast<std::int32_t>(i), p.r[i]);
  update_clump_mass();
}

void World::set_friction_override(double mu) {
  friction_override_ = mu;
  // Contact laws take their friction when the list is built: rebuild now so it applies at once.
  need_rebuild_ = true;
  if (!p.x.empty()) rebuild_neighbours();
}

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
  order_bonds();
  contacts = Contacts{};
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

std::size_t World::install_bonds(double gap_ratio, std::uint64_t seed) {
  remove_all_bonds();
  rebuild_neighbours();
  Random rng(seed ^ 0xb0d5b0d5ULL);
  // The pair rule routes each pair to its law: joint-plane pairs to the smooth joints when the
  // joint set asks for them, every other pair to the parallel bonds.
  const bool smooth = rules.joints.enabled && rules.joints.smooth;
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    const std::int32_t a = contacts.a[k], b = contacts.b[k];
    const double ra = p.r[a], rb = p.r[b];
    const double gap = (p.x[b] - p.x[a]).norm() - ra - rb;
    if (gap >= gap_ratio * std::min(ra, rb)) continue;
    const ParallelBond law = rules.bond(ends(a, b), rng);
    const ContactKind kind = rules.kind(ends(a, b));
    if (smooth && kind == ContactKind::Joint) {
      SmoothJoints& d = smooth_joints;
      d.a.push_back(a);
      d.b.push_back(b);
      d.law.push_back(law);
      d.contact.push_back(contacts.law[k]);
      d.state.emplace_back();
      d.contact_fn.push_back(contacts.fn[k]);
      d.intact.push_back(1);
      d.side.push_back(p.layer[b] > p.layer[a] ? 1 : -1);
      continue;
    }
    bonds.a.push_back(a);
    bonds.b.push_back(b);
    bonds.law.push_back(law);
    bonds.state.emplace_back();
    bonds.contact.push_back(contacts.law[k]);
    bonds.contact_fs.push_back(contacts.fs[k]);
    bonds.contact_fn.push_back(contacts.fn[k]);
    bonds.intact.push_back(1);
    bonds.kind.push_back(kind);
  }
  bonds.broke.assign(bonds.size(), CrackMode::None);
  smooth_joints.broke.assign(smooth_joints.size(), CrackMode::None);
  order_bonds();
  need_rebuild_ = true;  // the bonded pairs leave the contact list
  return bond_count();
}

std::size_t World::install_flat_joints(const FlatJointSettings& s) {
  if (s.scope == FlatJointScope::None || bonds.size() == 0) return 0;
  if (s.elements < 1 || s.elements > kMaxFlatJointElements)
    throw std::invalid_argument("flat joints take 1 to " + std::to_string(kMaxFlatJointElements) +
                                " elements, not " + std::to_string(s.elements));
  // Smooth-joint pairs are in their own array and keep their law; a parallel-bonded pair that
  // the scope takes moves from the bonds to the flat joints.
  Bonds keep;
  FlatJoints& fj = flat_joints;
  std::size_t installed = 0;
  for (std::size_t k = 0; k < bonds.size(); ++k) {
    const ContactKind kind = bonds.kind[k];
    bool take = false;
    switch (s.scope) {
      case FlatJointScope::None: break;
      case FlatJointScope::Matrix: take = kind == ContactKind::Matrix; break;
      case FlatJointScope::MatrixInterface:
        take = kind == ContactKind::Matrix || kind == ContactKind::ClumpInterface;
        break;
      case FlatJointScope::All: take = true; break;
    }
    // Broken bonds and flaws (open or bridged: their contact waits for an aperture to close)
    // stay point contacts.
    if (!bonds.intact[k] || bonds.contact[k].gap != 0.0) take = false;
    if (!take) {
      keep.a.push_back(bonds.a[k]);
      keep.b.push_back(bonds.b[k]);
      keep.law.push_back(bonds.law[k]);
      keep.state.push_back(bonds.state[k]);
      keep.contact.push_back(bonds.contact[k]);
      keep.contact_fs.push_back(bonds.contact_fs[k]);
      keep.contact_fn.push_back(bonds.contact_fn[k]);
      keep.intact.push_back(bonds.intact[k]);
      keep.kind.push_back(kind);
      keep.broke.push_back(bonds.broke[k]);
      continue;
    }
    const FlatJoint f = flat_joint_from(bonds.law[k], bonds.contact[k], s.elements);
    const ParallelBondState& st = bonds.state[k];
    // The contact's normal force at the current positions (its stored one is a step old); its
    // shear force and the bond's forces are incremental and current.
    const std::int32_t a = bonds.a[k], b = bonds.b[k];
    const double u = p.r[a] + p.r[b] - (p.x[b] - p.x[a]).norm() - bonds.contact[k].gap;
    const double fc = u > 0.0 ? bonds.contact[k].kn * u : 0.0;
    fj.a.push_back(a);
    fj.b.push_back(b);
    fj.joint.push_back(f);
    fj.state.push_back(
        flat_joint_state_from(f, st.fn - fc, st.fs + (u > 0.0 ? bonds.contact_fs[k] : 0.0), st.m));
    fj.broke.emplace_back();
    fj.intact.push_back(1);
    fj.kind.push_back(kind);
    fj.net.push_back(st);
    fj.contact_fn.push_back(bonds.contact_fn[k]);
    fj.bond.push_back(bonds.law[k]);
    fj.contact.push_back(bonds.contact[k]);
    ++installed;
  }
  bonds = std::move(keep);
  order_bonds();
  return installed;
}

void World::remove_all_bonds() {
  bonds = Bonds{};
  smooth_joints = SmoothJoints{};
  flat_joints = FlatJoints{};
  order_bonds();
  need_rebuild_ = true;
}

void World::rebuild_neighbours() {
  const std::size_t n = p.size();
  if (rmax_ <= 0.0) return;
  skin_ = 0.2 * rmax_;
  rmin_ = rmax_;
  for (double r : p.r) rmin_ = std::min(rmin_, r);
  // Candidates that are bonded pairs are swept with their bond; the rest are merged with the old
  // list (all sorted by (a, b)) so that existing contacts keep their shear force.
  Contacts next;
  const int search_threads =
      parallel_worthwhile() ? (step_.threads > 0 ? step_.threads : omp_get_max_threads()) : 1;
  grid_.find_pairs(p.x, p.r, rmax_, skin_, pair_a_, pair_b_, search_threads);
  {
    std::size_t q = 0;
    const std::size_t nbond = bond_order_.size();
    for (std::size_t k = 0; k < pair_a_.size(); ++k) {
      const std::int32_t a = pair_a_[k], b = pair_b_[k];
      while (q < nbond &&
             (bond_a(bond_order_[q]) < a || (bond_a(bond_order_[q]) == a && bond_b(bond_order_[q]) < b)))
        ++q;
      if (q < nbond && bond_a(bond_order_[q]) == a && bond_b(bond_order_[q]) == b) continue;
      if (p.clump[a] >= 0 && p.clump[a] == p.clump[b]) continue;  // members of one rigid clump
      next.a.push_back(a);
      next.b.push_back(b);
    }
  }
  const std::size_t m = next.a.size();
  next.law.resize(m);
  next.fs.assign(m, 0.0);
  next.fn.assign(m, 0.0);
  std::size_t o = 0;
  for (std::size_t k = 0; k < m; ++k) {
    const std::int32_t a = next.a[k], b = next.b[k];
    while (o < contacts.size() && (contacts.a[o] < a || (contacts.a[o] == a && contacts.b[o] < b))) ++o;
    if (o < contacts.size() && contacts.a[o] == a && contacts.b[o] == b) {
      next.fs[k] = contacts.fs[o];
      next.fn[k] = contacts.fn[o];
    }
    LinearContact& law = next.law[k];
    law = rules.contact(ends(a, b), p.kn[a], p.kn[b], p.ks[a], p.ks[b]);
    if (friction_override_ >= 0.0) law.mu = friction_override_;
  }
  contacts = std::move(next);
  contact_adj_.build(n, contacts.a, contacts.b);
  if (bond_adj_dirty_) {
    std::vector<std::int32_t> oa(bond_order_.size()), ob(bond_order_.size());
    for (std::size_t m = 0; m < bond_order_.size(); ++m) {
      oa[m] = bond_a(bond_order_[m]);
      ob[m] = bond_b(bond_order_[m]);
    }
    bond_adj_.build(n, oa, ob);
    bond_adj_dirty_ = false;
  }
  build_slots();
  // Wall candidates: particles within reach of each wall.
  const std::size_t nw = walls.size();
  wall_candidates_.assign(nw, {});
  wall_mask_.assign(n, 0);
  wall_fn_.assign(nw * n, 0.0);
  // Wall shear forces persist for the particles that stay candidates; the array is new when the
  // particles or walls changed.
  std::vector<double> fs(nw * n, 0.0);
  const bool keep_fs = wall_fs_.size() == nw * n;
  for (std::size_t w = 0; w < nw; ++w) {
    if (!walls[w].active) continue;
    for (std::size_t i = 0; i < n; ++i) {
      Vec2 dir;
      if (walls[w].penetration(p.x[i], p.r[i], dir) > -skin_) {
        wall_candidates_[w].push_back(static_cast<std::int32_t>(i));
        wall_mask_[i] |= static_cast<std::uint8_t>(1u << w);
        if (keep_fs) fs[w * n + i] = wall_fs_[w * n + i];
      }
    }
  }
  wall_fs_ = std::move(fs);
  x_build_ = p.x;
  wall_build_.resize(nw);
  for (std::size_t w = 0; w < nw; ++w) wall_build_[w] = walls[w].point;
  max_disp2_ = 0.0;
  need_rebuild_ = false;
  bodies_dirty_ = true;
}

void World::stiffness_sums(std::vector<double>& ktran, std::vector<double>& krot) const {
  const std::size_t n = p.size();
  ktran.assign(n, 0.0);
  krot.assign(n, 0.0);
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    const auto a = contacts.a[k], b = contacts.b[k];
    const double kk = contacts.law[k].kn + contacts.law[k].ks;
    ktran[a] += kk;
    ktran[b] += kk;
    krot[a] += contacts.law[k].ks * p.r[a] * p.r[a];
    krot[b] += contacts.law[k].ks * p.r[b] * p.r[b];
  }
  // In bond order (the sums' order fixes their last bits). A flat joint keeps its stiffness in
  // compression after its elements break; a smooth joint counts as the bond and contact it has
  // in place of the centre-line pair (a bound for its critical step).
  for (const BondRef& ref : bond_order_) {
    const std::int32_t k = ref.k;
    ParallelBond pb;
    LinearContact lc;
    switch (ref.law) {
      case BondLaw::Parallel:
        if (bonds.intact[k]) pb = bonds.law[k];
        lc = bonds.contact[k];
        break;
      case BondLaw::Smooth:
        if (smooth_joints.intact[k]) pb = smooth_joints.law[k];
        lc = smooth_joints.contact[k];
        break;
      case BondLaw::Flat:
        pb = flat_joints.bond[k];
        lc = flat_joints.contact[k];
        break;
    }
    const auto a = bond_a(ref), b = bond_b(ref);
    const double kk = (pb.kn + pb.ks) * pb.area + lc.kn + lc.ks;
    const double ks = pb.ks * pb.area + lc.ks;
    ktran[a] += kk;
    ktran[b] += kk;
    krot[a] += pb.kn * pb.inertia + ks * p.r[a] * p.r[a];
    krot[b] += pb.kn * pb.inertia + ks * p.r[b] * p.r[b];
  }
  for (std::size_t w = 0; w < walls.size(); ++w)
    if (walls[w].active)
      for (auto i : wall_candidates_[w]) {
        const double ks = walls[w].mu > 0.0 ? walls[w].ks : 0.0;
        ktran[i] += walls[w].kn + ks;
        krot[i] += ks * p.r[i] * p.r[i];
      }
}

namespace {
/// A clump is one body: its members' stiffnesses act on its mass; about its centroid, a member's
/// translational stiffness k at arm r adds k r^2 to the rotational one.
void clump_stiffness(const World& w, std::size_t c, const std::vector<double>& ktran,
                     const std::vector<double>& krot, double& kt, double& kr) {
  kt = 0.0;
  kr = 0.0;
  for (std::int32_t s = w.clumps.offset[c]; s < w.clumps.offset[c + 1]; ++s) {
    const auto j = w.clumps.members[s];
    const double arm = (w.p.x[j] - w.clumps.x[c]).norm() + w.p.r[j];
    kt += ktran[j];
    kr += krot[j] + ktran[j] * arm * arm;
  }
}
}  // namespace

void World::build_slots() {
  // A bonded pair keeps the force of the last step across a rebuild (its slots only move), so a
  // report between a rebuild and the next step reads it; a contact of the new list starts at zero.
  contact_skip_ = ContactSkip::Unknown;
  std::vector<Slot> old_slots = std::move(slots_);
  std::vector<std::int32_t> old_of[3] = {std::move(bond_slot_), std::move(smooth_slot_),
                                         std::move(flat_slot_)};
  const std::size_t n = p.size();
  slot_offset_.assign(n + 1, 0);
  contact_slot_.assign(2 * contacts.size(), 0);
  bond_slot_.assign(2 * bonds.size(), 0);
  smooth_slot_.assign(2 * smooth_joints.size(), 0);
  flat_slot_.assign(2 * flat_joints.size(), 0);
  std::int32_t* law_slot[3] = {bond_slot_.data(), smooth_slot_.data(), flat_slot_.data()};
  std::int32_t pos = 0;
  for (std::size_t i = 0; i < n; ++i) {
    slot_offset_[i] = pos;
    for (std::int32_t s = contact_adj_.offset[i]; s < contact_adj_.offset[i + 1]; ++s)
      contact_slot_[contact_adj_.entry[s]] = pos++;  // entry = 2k + side
    // Bonded pairs in bond order whatever their law: entry = 2 m + side, m into bond_order_.
    for (std::int32_t s = bond_adj_.offset[i]; s < bond_adj_.offset[i + 1]; ++s) {
      const std::int32_t e = bond_adj_.entry[s];
      const BondRef ref = bond_order_[static_cast<std::size_t>(e >> 1)];
      law_slot[static_cast<int>(ref.law)][2 * ref.k + (e & 1)] = pos++;
    }
  }
  slot_offset_[n] = pos;
  slots_.assign(static_cast<std::size_t>(pos), Slot{});
  const std::vector<std::int32_t>* new_of[3] = {&bond_slot_, &smooth_slot_, &flat_slot_};
  for (int l = 0; l < 3; ++l) {
    if (old_of[l].size() != new_of[l]->size()) continue;  // the lists changed (order_bonds)
    for (std::size_t j = 0; j < old_of[l].size(); ++j)
      slots_[static_cast<std::size_t>((*new_of[l])[j])] = old_slots[static_cast<std::size_t>(old_of[l][j])];
  }
}

double World::critical_dt() {
  if (need_rebuild_ || bond_adj_dirty_) rebuild_neighbours();
  return critical_dt_now();
}

double World::critical_dt_now() const {
  std::vector<double> ktran, krot;
  stiffness_sums(ktran, krot);
  double dt = 1.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.clump[i] >= 0) continue;  // members move with their clump: the body's estimate below
    if (ktran[i] > 0.0) dt = std::min(dt, std::sqrt(p.mass[i] * p.scale_t[i] / ktran[i]));
    if (krot[i] > 0.0) dt = std::min(dt, std::sqrt(p.inertia[i] * p.scale_r[i] / krot[i]));
  }
  for (std::size_t c = 0; c < clumps.size(); ++c) {
    double kt, kr;
    clump_stiffness(*this, c, ktran, krot, kt, kr);
    if (kt > 0.0) dt = std::min(dt, std::sqrt(clumps.mass[c] * clumps.scale_t[c] / kt));
    if (kr > 0.0) dt = std::min(dt, std::sqrt(clumps.inertia[c] * clumps.scale_r[c] / kr));
  }
  return dt;
}

void World::compute_body_scaling() {
  if (need_rebuild_ || bond_adj_dirty_) rebuild_neighbours();
  std::vector<double> ktran, krot;
  stiffness_sums(ktran, krot);
  // The reference: the smallest translational step of an unclumped particle (with none, nothing
  // is scaled).
  double ref = 1.0;
  bool any = false;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.clump[i] < 0 && ktran[i] > 0.0) {
      ref = std::min(ref, std::sqrt(p.mass[i] / ktran[i]));
      any = true;
    }
  // Scale s = (ref / own step)^2 = ref^2 k / m where above 1, so that sqrt(s m / k) = ref.
  const double ref2 = any ? ref * ref : 0.0;
  auto scale = [ref2](double inertia, double k) { return k > 0.0 ? std::max(1.0, ref2 * k / inertia) : 1.0; };
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.scale_t[i] = p.clump[i] < 0 ? scale(p.mass[i], ktran[i]) : 1.0;
    p.scale_r[i] = p.clump[i] < 0 ? scale(p.inertia[i], krot[i]) : 1.0;
  }
  for (std::size_t c = 0; c < clumps.size(); ++c) {
    double kt, kr;
    clump_stiffness(*this, c, ktran, krot, kt, kr);
    clumps.scale_t[c] = scale(clumps.mass[c], kt);
    clumps.scale_r[c] = scale(clumps.inertia[c], kr);
  }
}

void World::update_dt() {
  if (step_.body_scaling) {
    compute_body_scaling();
  } else {
    std::fill(p.scale_t.begin(), p.scale_t.end(), 1.0);
    std::fill(p.scale_r.begin(), p.scale_r.end(), 1.0);
    std::fill(clumps.scale_t.begin(), clumps.scale_t.end(), 1.0);
    std::fill(clumps.scale_r.begin(), clumps.scale_r.end(), 1.0);
  }
  const double critical = critical_dt();
  if (step_.dt > 0.0 && step_.dt > critical) throw UnstableTimeStep(step_.dt, critical);
  dt_ = step_.dt > 0.0 ? step_.dt : step_.dt_safety * critical;
}

void World::step() {
  if (need_rebuild_ || bond_adj_dirty_) rebuild_neighbours();
  if (bodies_dirty_) build_bodies();
  // One parallel region per step: the interaction sweep, a barrier (the bodies need every
  // result), the body sweep, and the region's end (the next step's interactions need every
  // position). Static halves: each thread keeps the same particles' data in its cache from sweep
  // to sweep (dynamic chunks measured slower here; a thread that loses its core to another
  // process still holds the other at the barrier: README, Speed). Every result is independent of
  // which thread computed it, so the schedule changes no bit.
  const bool par = parallel_worthwhile();
  const int most = step_.threads > 0 ? step_.threads : omp_get_max_threads();
  const bool adapt = par && step_.adapt_threads && most > 1;
  const int threads = adapt ? governor_.next(most) : most;
  const auto t0 = adapt ? std::chrono::steady_clock::now() : std::chrono::steady_clock::time_point{};
  std::int64_t breaks = 0;
  int nonfinite = 0;
  double maxd2 = max_disp2_;
#pragma omp parallel num_threads(threads) if (par && threads > 1) reduction(+ : breaks) reduction(max : maxd2) reduction(| : nonfinite)
  {
    sweep_interactions(breaks);
    sweep_bodies(maxd2, nonfinite);
  }
  if (adapt) governor_.took(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  if (contact_skip_ == ContactSkip::Unknown) {  // every contact has now written its slots
    bool stiff = true;
    for (const LinearContact& law : contacts.law) stiff = stiff && law.kn >= 1.0;
    contact_skip_ = stiff ? ContactSkip::Yes : ContactSkip::No;
  }
  breaks_pending_ = breaks > 0;
  max_disp2_ = maxd2;
  for (std::size_t wi = 0; wi < walls.size(); ++wi) {
    double sum = 0.0;
    for (auto i : wall_candidates_[wi]) sum += wall_fn_[wi * p.size() + i];
    walls[wi].force = sum;
  }
  collect_breaks();
  for (auto& w : walls) w.point += w.velocity * dt_;
  // Verlet-list criterion: two particles approaching each other close the skin at twice the
  // largest displacement; a wall and a particle at the sum of the two displacements.
  const double dmax = std::sqrt(max_disp2_);
  // Every displacement was below skin / 2 when the step began (else it rebuilt): beyond that by
  // half the smallest radius, some particle moved that far in this one step.
  if (blowup_guard_ && (nonfinite != 0 || dmax > 0.5 * skin_ + 0.5 * rmin_))
    throw_blowup(nonfinite != 0, dmax);
  double wmax = 0.0;
  for (std::size_t w = 0; w < walls.size(); ++w)
    wmax = std::max(wmax, (walls[w].point - wall_build_[w]).norm());
  if (2.0 * dmax > skin_ || dmax + wmax > skin_) need_rebuild_ = true;
  ++step_count_;
  time_ += dt_;
}

void World::throw_blowup(bool nonfinite, double dmax) const {
  char buf[320];
  if (nonfinite)
    std::snprintf(buf, sizeof buf, "the assembly blew up: a particle's position is no longer a number");
  else
    std::snprintf(buf, sizeof buf,
                  "the assembly blew up: a particle moved %.3g m in one step, %.2g times the smallest radius",
                  dmax - 0.5 * skin_, (dmax - 0.5 * skin_) / rmin_);
  throw AssemblyBlewUp(std::string(buf) +
                       "; the time step is above the stability limit of these laws (a smaller "
                       "solver.dt_safety, solver.body_scaling = false, or check solver.mass_scale, the "
                       "stiffnesses and solver.damping)");
}

void World::build_bodies() {
  // The free particles in particle order, then the clumps in the order of their first members:
  // two loops without a branch between the kinds (each body's update depends on no other's).
  bodies_.clear();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const std::int32_t c = p.clump[i];
    if (c < 0)
      bodies_.push_back(static_cast<std::int32_t>(i));
    else if (static_cast<std::size_t>(c) >= clumps.size())
      throw std::logic_error("particle " + std::to_string(i) + " is in clump " + std::to_string(c) +
                             ", which has no body: World::build_clumps first");
  }
  free_bodies_ = static_cast<std::int64_t>(bodies_.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    const std::int32_t c = p.clump[i];
    if (c >= 0 && clumps.members[clumps.offset[c]] == static_cast<std::int32_t>(i)) bodies_.push_back(~c);
  }
  bodies_dirty_ = false;
}

void World::scatter(const std::int32_t* slot_of, std::int64_t k, const PairForce& f) {
  Slot& sa = slots_[slot_of[2 * k]];
  sa.f = -f.force_b;
  sa.m = f.moment_a;
  Slot& sb = slots_[slot_of[2 * k + 1]];
  sb.f = f.force_b;
  sb.m = f.moment_b;
}

void World::sweep_interactions(std::int64_t& breaks) {
  const double dt = dt_;
  const auto nc = static_cast<std::int64_t>(contacts.size());
  const auto nb = static_cast<std::int64_t>(bonds.size());
  const Vec2* x = p.x.data();
  const Vec2* v = p.v.data();
  const double* w = p.w.data();
  const double* r = p.r.data();
  if (smooth_joints.size() > 0 && joint_planes.empty())
    throw std::logic_error("smooth joints without a joint plane: their normal is undefined");
  const Vec2 nj0 = joint_planes.empty() ? Vec2(0.0, 1.0) : joint_planes.front().normal;
  const PairParticles particles{x, v, w, r, dt, slots_.data()};
  const ContactArrays contact_lanes{
      particles,          contacts.a.data(),  contacts.b.data(),    contacts.law.data(),
      contacts.fs.data(), contacts.fn.data(), contact_slot_.data(), contact_skip_ == ContactSkip::Yes};
  const LinearContactsX4 contacts_x4 = contacts_x4_;
  const std::int64_t contact_groups = contacts_x4 != nullptr ? nc / 4 : 0;
#pragma omp for schedule(static) nowait
  for (std::int64_t g = 0; g < contact_groups; ++g) contacts_x4(contact_lanes, 4 * g);
#pragma omp for schedule(static) nowait
  for (std::int64_t k = 4 * contact_groups; k < nc; ++k) {
    const std::int32_t a = contacts.a[k], b = contacts.b[k];
    // Most pairs of the list are within the skin but not touching: skip them before the sqrt.
    const double reach = r[a] + r[b];
    if ((x[b] - x[a]).squaredNorm() >= reach * reach) {
      contacts.fs[k] = 0.0;
      contacts.fn[k] = 0.0;
      scatter(contact_slot_.data(), k, PairForce{});
      continue;
    }
    const PairKinematics kin = pair_kinematics(x[a], x[b], r[a], r[b], v[a], v[b], w[a], w[b], dt);
    const PairForce f = linear_contact(contacts.law[k], contacts.fs[k], kin, contacts.fn[k]);
    scatter(contact_slot_.data(), k, f);
  }
  // Smooth joints: along the plane's normal, oriented from A's band to B's, instead of contact +
  // bond along the centre line.
  const auto ns = static_cast<std::int64_t>(smooth_joints.size());
  SmoothJoints& sj = smooth_joints;
#pragma omp for schedule(static) nowait
  for (std::int64_t k = 0; k < ns; ++k) {
    const std::int32_t a = sj.a[k], b = sj.b[k];
    const PairKinematics kin = pair_kinematics(x[a], x[b], r[a], r[b], v[a], v[b], w[a], w[b], dt);
    const Vec2 nj = sj.side[k] > 0 ? nj0 : Vec2(-nj0);
    // The contact point's relative displacement, rotations included (pair_kinematics.h).
    const Vec2 du = kin.dun * kin.n + kin.dus * perp(kin.n);
    const PairForce f =
        smooth_joint(sj.law[k], sj.contact[k].mu, sj.state[k], sj.intact[k] != 0, nj, du, kin, sj.broke[k]);
    sj.contact_fn[k] = std::max(-sj.state[k].fn, 0.0);
    if (sj.broke[k] != CrackMode::None) ++breaks;
    scatter(smooth_slot_.data(), k, f);
  }
  const auto nf = static_cast<std::int64_t>(flat_joints.size());
  FlatJoints& fj = flat_joints;
#pragma omp for schedule(static) nowait
  for (std::int64_t k = 0; k < nf; ++k) {
    const std::int32_t a = fj.a[k], b = fj.b[k];
    const PairKinematics kin = pair_kinematics(x[a], x[b], r[a], r[b], v[a], v[b], w[a], w[b], dt);
    double fn = 0.0, fs = 0.0, m = 0.0;
    const PairForce f = flat_joint(fj.joint[k], fj.state[k], kin, fj.broke[k], fn, fs, m);
    if (fj.broke[k].total() > 0) ++breaks;
    fj.net[k] = ParallelBondState{std::max(fn, 0.0), fs, m};
    fj.contact_fn[k] = std::max(-fn, 0.0);
    scatter(flat_slot_.data(), k, f);
  }
  // The implicit barrier at the end of this loop covers all four.
  // Bonded pairs four at a time: the lanes when they can (pair_lanes.h), else one by one.
  // A bond's broke flag is None between steps (collect_breaks clears it), so the lanes, which
  // never break one, leave it as it is.
  const ParallelBondArrays lanes{
      particles,           bonds.a.data(),       bonds.b.data(),          bonds.law.data(),
      bonds.state.data(),  bonds.contact.data(), bonds.contact_fs.data(), bonds.contact_fn.data(),
      bonds.intact.data(), bond_slot_.data()};
  const ParallelBondsX4 x4 = bonds_x4_;
  // Blocks of kParallelBondBlock groups of four; a group the lanes hand back, and the last
  // pairs that do not fill a group, go through the scalar laws. Every pair writes only its own
  // state and slots, so the order within a block changes no bit.
  constexpr std::int64_t block = 4 * kParallelBondBlock;
  const std::int64_t blocks = (nb + block - 1) / block;
#pragma omp for schedule(static)
  for (std::int64_t bk = 0; bk < blocks; ++bk) {
    const std::int64_t k0 = bk * block, k1 = std::min(k0 + block, nb);
    const int full = x4 != nullptr ? static_cast<int>((k1 - k0) / 4) : 0;
    const std::uint32_t handed = full > 0 ? x4(lanes, k0, full) : 0;
    for (int g = 0; g < full; ++g)
      if ((handed >> g) & 1u)
        for (std::int64_t k = k0 + 4 * g; k < k0 + 4 * g + 4; ++k) parallel_bond_pair(k, breaks);
    for (std::int64_t k = k0 + 4 * full; k < k1; ++k) parallel_bond_pair(k, breaks);
  }
}

void World::parallel_bond_pair(std::int64_t k, std::int64_t& breaks) {
  const std::int32_t a = bonds.a[k], b = bonds.b[k];
  const Vec2* x = p.x.data();
  const Vec2* v = p.v.data();
  const double* w = p.w.data();
  const double* r = p.r.data();
  const PairKinematics kin = pair_kinematics(x[a], x[b], r[a], r[b], v[a], v[b], w[a], w[b], dt_);
  // The linear contact and the parallel bond act in parallel on the same relative motion.
  PairForce f = linear_contact(bonds.contact[k], bonds.contact_fs[k], kin, bonds.contact_fn[k]);
  if (bonds.intact[k]) {
    const PairForce fb = parallel_bond(bonds.law[k], bonds.state[k], kin, bonds.broke[k]);
    if (bonds.broke[k] != CrackMode::None) ++breaks;
    f.force_b += fb.force_b;
    f.moment_a += fb.moment_a;
    f.moment_b += fb.moment_b;
  }
  scatter(bond_slot_.data(), k, f);
}

namespace {
/// PFC's local non-viscous damping on one degree of freedom: the force reduced by alpha |F| against
/// the velocity (paper's PFC2D; PHYSICS.md "Time stepping"). Particles and clumps share it.
inline double damped(double force, double velocity, double alpha) {
  // Written as selects of one product (-(alpha |F|) is (-alpha) |F| bit for bit): the sign of a
  // quasi-static velocity flips from step to step, and a branch on it is mispredicted half the time.
  const double a = alpha * std::fabs(force);
  const double up = velocity > 0.0 ? -a : 0.0;
  const double down = velocity < 0.0 ? a : 0.0;
  return force + (up + down);
}

}  // namespace

void World::wall_forces(std::int64_t i, Vec2& f, double& m) {
  const std::size_t nw = walls.size();
  const double dt = dt_;
  for (std::size_t wi = 0; wi < nw; ++wi) {
    if (!(wall_mask_[i] & (1u << wi))) continue;
    const Wall& wall = walls[wi];
    Vec2 n;
    const double pen = wall.penetration(p.x[i], p.r[i], n);
    const double fn = pen > 0.0 ? wall.kn * pen : 0.0;
    // The wall's load along its own normal (a jaw's contacts push off its axis).
    wall_fn_[wi * p.size() + i] = wall.radius > 0.0 ? fn * n.dot(wall.normal) : fn;
    f += fn * n;
    if (wall.mu > 0.0) {
      // Incremental shear along t = perp(n); the contact point is r behind the centre,
      // so its slip velocity is (v - v_wall).t - w r and the force's moment is -r fs.
      double& fs = wall_fs_[wi * p.size() + i];
      if (pen > 0.0) {
        const Vec2 t = perp(n);
        const double slip = (p.v[i] - wall.velocity).dot(t) - p.w[i] * p.r[i];
        const double limit = wall.mu * fn;
        fs = std::clamp(fs - wall.ks * slip * dt, -limit, limit);
        f += fs * t;
        m -= p.r[i] * fs;
      } else {
        fs = 0.0;
      }
    }
  }
}

namespace {

/// What the body sweep reads and writes, as local pointers: a store through Eigen's vector types
/// (which the compiler must assume alias anything) would otherwise make it reload every array's
/// address from the World after each store (perf: a quarter of the sweep's instructions).
struct BodyArrays {
  Vec2 *x, *v, *f;
  double *w, *moment, *rot;
  const double *mass, *inertia, *scale_t, *scale_r;
  const std::uint8_t *fixed, *wall_mask;
  const Vec2* x_build;
  const std::int32_t* slot_offset;
  const ForceSlot* slots;
};

}  // namespace

void World::sweep_bodies(double& maxd2, int& nonfinite) {
  const BodyArrays a{p.x.data(),       p.v.data(),          p.f.data(),     p.w.data(),
                     p.moment.data(),  p.rot.data(),        p.mass.data(),  p.inertia.data(),
                     p.scale_t.data(), p.scale_r.data(),    p.fixed.data(), wall_mask_.data(),
                     x_build_.data(),  slot_offset_.data(), slots_.data()};
  const double dt = dt_;
  const double alpha = step_.damping;
  const bool fix_rotation = step_.fix_rotation;
  Displacement disp{maxd2, nonfinite};
  // A particle's force and moment: its slots in order (fixed, whatever the threads), contacts'
  // then bonds', and the walls it is near.
  auto gather = [&](std::int64_t i) {
    Vec2 f(0.0, 0.0);
    double m = 0.0;
    for (std::int32_t s = a.slot_offset[i]; s < a.slot_offset[i + 1]; ++s) {
      f += a.slots[s].f;
      m += a.slots[s].m;
    }
    if (a.wall_mask[i]) wall_forces(i, f, m);
    a.f[i] = f;
    a.moment[i] = m;
  };
  const std::int64_t nfree = free_bodies_;
  const auto nbody = static_cast<std::int64_t>(bodies_.size());
  auto free_particle = [&](std::int32_t i) {
    gather(i);
    // Local non-viscous damping (PFC): each component's force reduced by alpha |F| against the
    // velocity; the central-difference update then advances v by half-steps and x by full steps.
    const Vec2 f = a.f[i];
    const double m = a.moment[i];
    // The velocity is updated in a register and stored once: writing its two components one by
    // one and reading them back as a pair stalls the store buffer (perf).
    double vx = a.v[i].x(), vy = a.v[i].y();
    const double inv_m = 1.0 / (a.mass[i] * a.scale_t[i]);
    const std::uint8_t fixed = a.fixed[i];
    if (!(fixed & 1u)) vx += damped(f.x(), vx, alpha) * inv_m * dt;
    if (!(fixed & 2u)) vy += damped(f.y(), vy, alpha) * inv_m * dt;
    const Vec2 vi(vx, vy);
    a.v[i] = vi;
    const Vec2 xi = a.x[i] + vi * dt;
    a.x[i] = xi;
    double w = a.w[i];
    if (fixed & 4u) {
      a.rot[i] += w * dt;
    } else if (!fix_rotation) {
      w += damped(m, w, alpha) / (a.inertia[i] * a.scale_r[i]) * dt;
      a.w[i] = w;
      a.rot[i] += w * dt;
    } else {
      a.w[i] = 0.0;
    }
    disp.add((xi - a.x_build[i]).squaredNorm());
  };
  // Four at a time: the lanes when they can (body_lanes.h), else one by one.
  const FreeParticleArrays lanes{a.x,       a.v,           a.f,       a.w,       a.moment, a.rot,
                                 a.mass,    a.inertia,     a.scale_t, a.scale_r, a.fixed,  a.wall_mask,
                                 a.x_build, a.slot_offset, a.slots,   dt,        alpha};
  const FreeParticlesX4 x4 = fix_rotation ? nullptr : free_x4_;
  const std::int64_t groups = (nfree + 3) / 4;
#pragma omp for schedule(static) nowait
  for (std::int64_t g = 0; g < groups; ++g) {
    const std::int64_t k0 = 4 * g, k1 = std::min(k0 + 4, nfree);
    double d2[4];
    if (x4 != nullptr && k1 - k0 == 4 && x4(lanes, &bodies_[k0], d2)) {
      for (double d : d2) disp.add(d);
      continue;
    }
    for (std::int64_t k = k0; k < k1; ++k) free_particle(bodies_[k]);
  }
  const ClumpArrays grains{lanes,
                           clumps.x.data(),
                           clumps.v.data(),
                           clumps.w.data(),
                           clumps.q.data(),
                           clumps.mass.data(),
                           clumps.inertia.data(),
                           clumps.scale_t.data(),
                           clumps.scale_r.data(),
                           clumps.offset.data(),
                           clumps.members.data(),
                           clumps.rel0.data()};
  auto clump = [&](std::int32_t c) {
    for (std::int32_t s = grains.offset[c]; s < grains.offset[c + 1]; ++s) gather(grains.members[s]);
    // Sum of the members' forces and moments about the centroid, in member order.
    const Vec2 xc = grains.x[c];
    Vec2 f;
    double m;
    clump_sum(grains, c, xc, f, m);
    const double mc = grains.mass[c] * grains.scale_t[c];
    // Both components in one vector division (each is its scalar formula bit for bit).
    const Vec2 v0 = grains.v[c];
    const Vec2 v = v0 + Vec2(damped(f.x(), v0.x(), alpha), damped(f.y(), v0.y(), alpha)) / mc * dt;
    grains.v[c] = v;
    const Vec2 xnew = xc + v * dt;
    grains.x[c] = xnew;
    double w = grains.w[c];
    if (!fix_rotation) {
      w += damped(m, w, alpha) / (grains.inertia[c] * grains.scale_r[c]) * dt;
    } else {
      w = 0.0;
    }
    grains.w[c] = w;
    // Orientation update by the Cayley transform (exactly unit length, no library trig):
    // q <- q (1 + i h/2) / (1 - i h/2), h = w dt, a rotation by 2 atan(h/2) = h (1 - h^2/12 ...).
    const double h = w * dt;
    const double den = 1.0 + 0.25 * h * h;
    const Vec2 cs = Vec2(1.0 - 0.25 * h * h, h) / den;  // one vector division
    // Rotations written as a q + b perp(q) (bit for bit the component formulas: x + (-y) is x - y,
    // and sums commute): the compiler keeps the pair in one register instead of assembling it
    // through the stack from two scalar stores, which stalls the load that follows (perf).
    Vec2 q = grains.q[c];
    q = cs.x() * q + cs.y() * perp(q);
    q /= std::sqrt(q.squaredNorm());  // rounding would otherwise let |q|, and the grain, drift
    grains.q[c] = q;
    place_members(grains, c, xnew, q, v, w, disp);
  };
  const ClumpsX4 clumps_x4 = fix_rotation ? nullptr : clumps_x4_;
  const std::int64_t clump_groups = (nbody - nfree + 3) / 4;
#pragma omp for schedule(static) nowait
  for (std::int64_t g = 0; g < clump_groups; ++g) {
    const std::int64_t k0 = nfree + 4 * g, k1 = std::min(k0 + 4, nbody);
    if (clumps_x4 != nullptr && k1 - k0 == 4 && clumps_x4(grains, &bodies_[k0], disp)) continue;
    for (std::int64_t k = k0; k < k1; ++k) clump(~bodies_[k]);
  }
  maxd2 = disp.max2;
  nonfinite = disp.nonfinite;
}

CrackEvent World::crack_at(std::int32_t a, std::int32_t b, ContactKind kind) const {
  const Vec2 d = p.x[b] - p.x[a];
  const double len = d.norm();
  const Vec2 n = len > 0.0 ? Vec2(d / len) : Vec2(1.0, 0.0);
  const double overlap = p.r[a] + p.r[b] - len;
  CrackEvent ev;
  ev.step = step_count_;
  ev.time = time_;
  ev.a = a;
  ev.b = b;
  ev.position = p.x[a] + (p.r[a] - 0.5 * overlap) * n;
  ev.normal = n;
  ev.kind = kind;
  return ev;
}

void World::collect_breaks() {
  if (!breaks_pending_) return;  // most steps break nothing: skip the sweep over every bond
  breaks_pending_ = false;
  // In bond order, so the log lists a step's cracks by pair whatever the law.
  for (const BondRef& ref : bond_order_) {
    const std::int32_t k = ref.k;
    switch (ref.law) {
      case BondLaw::Parallel: {
        if (bonds.broke[k] == CrackMode::None) break;
        CrackEvent ev = crack_at(bonds.a[k], bonds.b[k], bonds.kind[k]);
        ev.length = 2.0 * bonds.law[k].radius;
        ev.mode = bonds.broke[k];
        cracks.push_back(ev);
        bonds.intact[k] = 0;
        bonds.broke[k] = CrackMode::None;
        break;
      }
      case BondLaw::Smooth: {
        SmoothJoints& sj = smooth_joints;
        if (sj.broke[k] == CrackMode::None) break;
        CrackEvent ev = crack_at(sj.a[k], sj.b[k], ContactKind::Joint);
        ev.length = 2.0 * sj.law[k].radius;
        ev.mode = sj.broke[k];
        cracks.push_back(ev);
        sj.intact[k] = 0;
        sj.broke[k] = CrackMode::None;
        break;
      }
      case BondLaw::Flat: {
        // One crack per broken element, of the element's length; tension ones first.
        FlatJoints& fj = flat_joints;
        FlatJointBreaks& br = fj.broke[k];
        if (br.total() == 0) break;
        CrackEvent ev = crack_at(fj.a[k], fj.b[k], fj.kind[k]);
        ev.length = fj.joint[k].element_length();
        for (int e = 0; e < br.total(); ++e) {
          ev.mode = e < br.tension ? CrackMode::Tension : CrackMode::Shear;
          cracks.push_back(ev);
        }
        br = FlatJointBreaks{};
        fj.intact[k] = fj.state[k].any_bonded() ? 1 : 0;
        break;
      }
    }
  }
}

double World::kinetic_energy() const {
  double e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    e += 0.5 * p.mass[i] * p.v[i].squaredNorm() + 0.5 * p.inertia[i] * p.w[i] * p.w[i];
  return e;
}

double World::strain_energy() const {
  double e = 0.0;
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    const LinearContact& c = contacts.law[k];
    if (c.kn > 0.0) e += 0.5 * contacts.fn[k] * contacts.fn[k] / c.kn;
    if (c.ks > 0.0) e += 0.5 * contacts.fs[k] * contacts.fs[k] / c.ks;
  }
  for (const BondRef& ref : bond_order_) {
    const std::int32_t k = ref.k;
    if (ref.law == BondLaw::Flat) {
      e += flat_joint_energy(flat_joints.joint[k], flat_joints.state[k]);
      continue;
    }
    if (ref.law == BondLaw::Smooth) {  // smooth joint: its two springs only
      const ParallelBond& b = smooth_joints.law[k];
      const ParallelBondState& s = smooth_joints.state[k];
      e += 0.5 * s.fn * s.fn / (b.kn * b.area) + 0.5 * s.fs * s.fs / (b.ks * b.area);
      continue;
    }
    const LinearContact& c = bonds.contact[k];
    if (c.kn > 0.0) e += 0.5 * bonds.contact_fn[k] * bonds.contact_fn[k] / c.kn;
    if (c.ks > 0.0) e += 0.5 * bonds.contact_fs[k] * bonds.contact_fs[k] / c.ks;
    if (!bonds.intact[k]) continue;
    const ParallelBond& b = bonds.law[k];
    const ParallelBondState& s = bonds.state[k];
    e += 0.5 * s.fn * s.fn / (b.kn * b.area) + 0.5 * s.fs * s.fs / (b.ks * b.area) +
         0.5 * s.m * s.m / (b.kn * b.inertia);
  }
  for (std::size_t w = 0; w < walls.size(); ++w)
    if (walls[w].active && walls[w].kn > 0.0)
      for (std::size_t i = 0; i < p.size(); ++i) {
        Vec2 n;
        const double pen = walls[w].penetration(p.x[i], p.r[i], n);
        if (pen > 0.0) e += 0.5 * walls[w].kn * pen * pen;
      }
  return e;
}

double World::unbalanced_force_ratio(EquilibriumMeasure measure) const {
  double fu = 0.0, fc = 0.0;
  std::size_t nbody = 0;
  const bool members_alone = measure == EquilibriumMeasure::Particles;
  for (std::size_t i = 0; i < p.size(); ++i) {
    // A member of a built clump counts with its body below (a clump id without a body yet, as
    // between clump growth and World::build_clumps, counts alone).
    if (!members_alone && p.clump[i] >= 0 && static_cast<std::size_t>(p.clump[i]) < clumps.size()) continue;
    fu += p.f[i].norm();
    ++nbody;
  }
  if (!members_alone) {
    for (std::size_t c = 0; c < clumps.size(); ++c) {
      Vec2 f(0.0, 0.0);
      for (std::int32_t s = clumps.offset[c]; s < clumps.offset[c + 1]; ++s) f += p.f[clumps.members[s]];
      fu += f.norm();
      ++nbody;
    }
  }
  std::size_t nc = 0;
  for (std::size_t k = 0; k < contacts.size(); ++k)
    if (contacts.fn[k] > 0.0) {
      fc += contact_force(k).force_b.norm();
      ++nc;
    }
  for (const BondRef& ref : bond_order_) {
    const BondedPair q = bonded_pair(ref);
    if (q.intact || q.compression > 0.0) {
      fc += q.force.force_b.norm();
      ++nc;
    }
  }
  if (nc == 0 || fc <= 0.0) return fu > 0.0 ? 1.0 : 0.0;
  return (fu / static_cast<double>(nbody)) / (fc / static_cast<double>(nc));
}

std::vector<int> World::contact_counts() const {
  std::vector<int> n(p.size(), 0);
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    const auto a = contacts.a[k], b = contacts.b[k];
    if ((p.x[b] - p.x[a]).squaredNorm() < (p.r[a] + p.r[b]) * (p.r[a] + p.r[b])) {
      ++n[a];
      ++n[b];
    }
  }
  for (const BondRef& ref : bond_order_) {
    const auto a = bond_a(ref), b = bond_b(ref);
    if ((p.x[b] - p.x[a]).squaredNorm() < (p.r[a] + p.r[b]) * (p.r[a] + p.r[b])) {
      ++n[a];
      ++n[b];
    }
  }
  for (const Wall& wall : walls)
    if (wall.active)
      for (std::size_t i = 0; i < p.size(); ++i) {
        Vec2 dir;
        if (wall.penetration(p.x[i], p.r[i], dir) > 0.0) ++n[i];
      }
  return n;
}

}  // namespace bpm2d
