// World: the neighbour lists, the force slots, the critical time step and body scaling.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <type_traits>

#include "core/world.h"

namespace bpm2d {

int World::most_threads() const { return step_.threads > 0 ? step_.threads : omp_get_max_threads(); }

void World::rebuild_neighbours() {
  const std::size_t n = p.size();
  if (rmax_ <= 0.0) return;
  skin_ = 0.2 * rmax_;
  rmin_ = rmax_;
  for (double r : p.r) rmin_ = std::min(rmin_, r);
  // Candidates that are bonded pairs are swept with their bond; the rest are merged with the old
  // list (all sorted by (a, b)) so that existing contacts keep their shear force.
  Contacts next;
  const int threads = rebuild_threads();
  grid_.find_pairs(p.x, p.r, rmax_, skin_, pair_a_, pair_b_, threads);
  // The lists' order: pair (a0, b0) before (a1, b1).
  const auto before = [](std::int32_t a0, std::int32_t b0, std::int32_t a1, std::int32_t b1) {
    return a0 < a1 || (a0 == a1 && b0 < b1);
  };
  {
    std::size_t q = 0;
    const std::size_t nbond = bond_order_.size();
    for (std::size_t k = 0; k < pair_a_.size(); ++k) {
      const std::int32_t a = pair_a_[k], b = pair_b_[k];
      while (q < nbond && before(bond_a(bond_order_[q]), bond_b(bond_order_[q]), a, b)) ++q;
      if (q < nbond && bond_a(bond_order_[q]) == a && bond_b(bond_order_[q]) == b) continue;
      if (p.clump[a] >= 0 && p.clump[a] == p.clump[b]) continue;  // members of one rigid clump
      next.a.push_back(a);
      next.b.push_back(b);
    }
  }
  // Existing contacts keep their shear force: each range of the new list walks the old one from
  // its own first pair on (both sorted by (a, b)), so the ranges run side by side.
  const std::size_t m = next.a.size();
  next.law.resize(m);
  next.fs.assign(m, 0.0);
  next.fn.assign(m, 0.0);
  const auto ranges = static_cast<std::int64_t>(threads);
#pragma omp parallel for num_threads(threads) schedule(static, 1) if (threads > 1)
  for (std::int64_t t = 0; t < ranges; ++t) {
    const auto [r0, r1] = even_range(static_cast<std::int64_t>(m), static_cast<int>(t), threads);
    const auto k0 = static_cast<std::size_t>(r0), k1 = static_cast<std::size_t>(r1);
    if (k0 >= k1) continue;
    std::size_t lo = 0, hi = contacts.size();  // the first old pair not before pair k0
    while (lo < hi) {
      const std::size_t mid = lo + (hi - lo) / 2;
      if (before(contacts.a[mid], contacts.b[mid], next.a[k0], next.b[k0]))
        lo = mid + 1;
      else
        hi = mid;
    }
    std::size_t o = lo;
    for (std::size_t k = k0; k < k1; ++k) {
      const std::int32_t a = next.a[k], b = next.b[k];
      while (o < contacts.size() && before(contacts.a[o], contacts.b[o], a, b)) ++o;
      if (o < contacts.size() && contacts.a[o] == a && contacts.b[o] == b) {
        next.fs[k] = contacts.fs[o];
        next.fn[k] = contacts.fn[o];
      }
      LinearContact& law = next.law[k];
      law = rules.contact(ends(a, b), p.kn[a], p.kn[b], p.ks[a], p.ks[b]);
      if (friction_override_ >= 0.0) law.mu = friction_override_;
    }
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
  wall_candidates_.resize(nw);  // each list cleared, its capacity kept
  wall_mask_.assign(n, 0);
  wall_fn_.assign(nw * n, 0.0);
  // Wall shear forces persist for the particles that stay candidates; the array is new when the
  // particles or walls changed.
  std::vector<double> fs(nw * n, 0.0);
  const bool keep_fs = wall_fs_.size() == nw * n;
  const Vec2* x = p.x.data();
  const double* r = p.r.data();
  for (std::size_t w = 0; w < nw; ++w) {
    std::vector<std::int32_t>& cand = wall_candidates_[w];
    cand.clear();
    if (!walls[w].active) continue;
    const Wall wall = walls[w];
    for (std::size_t i = 0; i < n; ++i) {
      Vec2 dir;
      if (wall.penetration(x[i], r[i], dir) > -skin_) cand.push_back(static_cast<std::int32_t>(i));
    }
    for (const std::int32_t i : cand) {
      wall_mask_[static_cast<std::size_t>(i)] |= static_cast<std::uint8_t>(1u << w);
      if (keep_fs) fs[w * n + static_cast<std::size_t>(i)] = wall_fs_[w * n + static_cast<std::size_t>(i)];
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
    // Without friction the shear spring carries no force (linear_contact caps it at mu fn); the
    // bound keeps it except in genesis's dynamic relaxation (the specimens before it, bit for bit).
    const bool inert = dynamic_relaxation_ && contacts.law[k].mu == 0.0;
    const double ks = inert ? 0.0 : contacts.law[k].ks;
    const double kk = contacts.law[k].kn + ks;
    ktran[a] += kk;
    ktran[b] += kk;
    krot[a] += ks * p.r[a] * p.r[a];
    krot[b] += ks * p.r[b] * p.r[b];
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
  std::vector<std::int32_t>* of[3] = {&bond_slot_, &smooth_slot_, &flat_slot_};
  const std::size_t count[3] = {2 * bonds.size(), 2 * smooth_joints.size(), 2 * flat_joints.size()};
  // The bonded pairs' slots, law by law in their order, where a law's list is unchanged (not
  // renumbered by order_bonds): kept aside while the slots are laid out again in their own buffer
  // (a fresh buffer each rebuild, faulted in page by page, made this three times as slow).
  bool keep[3];
  std::vector<Slot> kept;
  for (int l = 0; l < 3; ++l) {
    keep[l] = of[l]->size() == count[l];
    if (keep[l])
      for (const std::int32_t s : *of[l]) kept.push_back(slots_[static_cast<std::size_t>(s)]);
  }
  // Particle i's slots start after every earlier particle's contacts and bonded pairs, so each
  // thread lays out its own range of particles, and zeroes its share of the slots.
  const std::size_t n = p.size();
  slot_offset_.resize(n + 1);
  contact_slot_.resize(2 * contacts.size());
  for (int l = 0; l < 3; ++l) of[l]->resize(count[l]);
  std::int32_t* law_slot[3] = {bond_slot_.data(), smooth_slot_.data(), flat_slot_.data()};
  slot_offset_[n] = contact_adj_.offset[n] + bond_adj_.offset[n];
  static_assert(std::is_standard_layout_v<Slot> && std::is_trivially_destructible_v<Slot>);
  slots_.resize(static_cast<std::size_t>(slot_offset_[n]));
  const int threads = rebuild_threads();
#pragma omp parallel num_threads(threads) if (threads > 1)
  {
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
    const auto [i0, i1] = even_range(static_cast<std::int64_t>(n), t, nt);
    for (auto i = static_cast<std::size_t>(i0); i < static_cast<std::size_t>(i1); ++i) {
      std::int32_t pos = contact_adj_.offset[i] + bond_adj_.offset[i];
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
    const auto [s0, s1] = even_range(static_cast<std::int64_t>(slots_.size()), t, nt);
    if (s1 > s0)
      std::memset(static_cast<void*>(slots_.data() + s0), 0,
                  static_cast<std::size_t>(s1 - s0) * sizeof(Slot));
  }
  std::size_t q = 0;
  for (int l = 0; l < 3; ++l)
    if (keep[l])
      for (const std::int32_t s : *of[l]) slots_[static_cast<std::size_t>(s)] = kept[q++];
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
  // Scale s = (ref / own step)^2 = ref^2 k / m where above 1, so that sqrt(s m / k) = ref; in
  // the dynamic relaxation below 1 as well (lighter), so that every body has that step.
  const double ref2 = any ? ref * ref : 0.0;
  const double least = dynamic_relaxation_ ? 0.0 : 1.0;
  auto scale = [ref2, least](double inertia, double k) {
    return k > 0.0 ? std::max(least, ref2 * k / inertia) : 1.0;
  };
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
  if (step_.body_scaling || dynamic_relaxation_) {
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

}  // namespace bpm2d
