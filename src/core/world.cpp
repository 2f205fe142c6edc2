// World: building it (particles, materials, walls, clumps, bonds) and what it reports (bonded
// pairs, energies, the unbalanced-force ratio). The step is in world_step.cpp, the neighbour lists
// and time step in world_neighbours.cpp, renumbering in world_order.cpp.
#include "core/world.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/random.h"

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