#include "core/flaws.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>
#include <vector>

#include "core/random.h"

namespace bpm2d {

FlawReport apply_flaws(World& world, const FlawSettings& f, std::uint64_t seed) {
  if (!(f.open_fraction >= 0.0 && f.open_fraction < 1.0) ||
      !(f.damage_fraction >= 0.0 && f.damage_fraction < 1.0) || f.open_fraction + f.damage_fraction >= 1.0)
    throw std::invalid_argument("flaws: open_fraction and damage_fraction must be in [0, 1) and sum below 1");
  if (!(f.aperture_max >= 0.0) || !(f.concentration >= 0.0))
    throw std::invalid_argument("flaws: aperture_max and concentration must be >= 0");
  if (!(f.bridged_normal_ratio >= 0.0 && f.bridged_normal_ratio <= 1.0))
    throw std::invalid_argument("flaws: bridged_normal_ratio must be in [0, 1]");
  FlawReport rep;
  const Particles& p = world.p;
  // Parallel bonds and smooth joints, in bond order (the draws' order); flat joints are made
  // after the flaws and have none.
  const std::vector<BondRef>& order = world.bond_order();
  std::vector<std::size_t> eligible;  // into order
  for (std::size_t m = 0; m < order.size(); ++m) {
    const BondRef ref = order[m];
    if (ref.law == BondLaw::Flat) continue;
    const bool intact = ref.law == BondLaw::Parallel ? world.bonds.intact[ref.k] != 0
                                                     : world.smooth_joints.intact[ref.k] != 0;
    if (!intact) continue;
    const auto ca = p.clump[world.bond_a(ref)], cb = p.clump[world.bond_b(ref)];
    if (ca >= 0 && ca == cb) continue;
    eligible.push_back(m);
  }
  // The fields a flaw edits, whatever the pair's law.
  struct Edit {
    ParallelBond* law;
    ParallelBondState* state;
    std::uint8_t* intact;
    LinearContact* contact;
    double* contact_fs;  // nullptr: a smooth joint stores no contact shear force
  };
  const auto edit = [&world, &order](std::size_t m) {
    const BondRef ref = order[m];
    const auto k = static_cast<std::size_t>(ref.k);
    if (ref.law == BondLaw::Parallel) {
      Bonds& b = world.bonds;
      return Edit{&b.law[k], &b.state[k], &b.intact[k], &b.contact[k], &b.contact_fs[k]};
    }
    SmoothJoints& j = world.smooth_joints;
    return Edit{&j.law[k], &j.state[k], &j.intact[k], &j.contact[k], nullptr};
  };
  const auto ends = [&world, &order](std::size_t m) {
    return std::pair{world.bond_a(order[m]), world.bond_b(order[m])};
  };
  rep.eligible = eligible.size();
  if (!f.any() || eligible.empty()) return rep;

  Random rng(seed ^ 0xf1a3ULL);
  const double n0 = f.normal_deg * 3.14159265358979323846 / 180.0;
  const Vec2 pref(std::sin(n0), std::cos(n0));    // angle measured from the y (loading) axis
  const Vec2 pref2(-std::sin(n0), std::cos(n0));  // its mirror about the axis (conjugate sets)
  // Weighted sampling without replacement (Efraimidis & Spirakis): key = u^(1/w), largest first;
  // in logs, log(u) / w. A pair with weight 0 (perpendicular to the preference) is never drawn.
  struct Keyed {
    double key;
    std::size_t k;
  };
  std::vector<Keyed> keyed;
  keyed.reserve(eligible.size());
  for (std::size_t k : eligible) {
    const auto [ka, kb] = ends(k);
    const Vec2 d = p.x[kb] - p.x[ka];
    const double len = d.norm();
    double c = len > 0.0 ? std::fabs(d.dot(pref)) / len : 1.0;
    if (f.conjugate && len > 0.0) c = std::max(c, std::fabs(d.dot(pref2)) / len);
    const double w = f.concentration > 0.0 ? std::pow(c, f.concentration) : 1.0;
    double u = rng.uniform();
    while (u <= 0.0) u = rng.uniform();
    keyed.push_back({w > 0.0 ? std::log(u) / w : -HUGE_VAL, k});
  }
  std::stable_sort(keyed.begin(), keyed.end(), [](const Keyed& x, const Keyed& y) { return x.key > y.key; });
  const auto n_open =
      static_cast<std::size_t>(std::llround(f.open_fraction * static_cast<double>(eligible.size())));
  std::vector<std::uint8_t> taken(order.size(), 0);
  double sum_ap = 0.0;
  for (std::size_t i = 0; i < n_open && i < keyed.size(); ++i) {
    if (keyed[i].key == -HUGE_VAL) break;
    const std::size_t k = keyed[i].k;
    const auto [ka, kb] = ends(k);
    const Vec2 d = p.x[kb] - p.x[ka];
    const double overlap = p.r[ka] + p.r[kb] - d.norm();
    const double ap = f.aperture_max * rng.uniform();
    const Edit e = edit(k);
    if (f.bridged_normal_ratio > 0.0) {
      e.law->kn *= f.bridged_normal_ratio;  // ks, strengths and the stored forces (zero) kept
    } else {
      *e.intact = 0;
      *e.state = ParallelBondState{};
    }
    e.contact->gap = overlap + ap;
    if (e.contact_fs) *e.contact_fs = 0.0;
    taken[k] = 1;
    sum_ap += ap;
    ++rep.open;
  }
  rep.mean_aperture = rep.open > 0 ? sum_ap / static_cast<double>(rep.open) : 0.0;
  // Random damage among the rest, uniformly (a partial Fisher-Yates shuffle).
  std::vector<std::size_t> rest;
  for (std::size_t k : eligible)
    if (!taken[k]) rest.push_back(k);
  const auto n_dmg =
      static_cast<std::size_t>(std::llround(f.damage_fraction * static_cast<double>(eligible.size())));
  for (std::size_t i = 0; i < n_dmg && i < rest.size(); ++i) {
    const std::size_t j = i + static_cast<std::size_t>(rng.uniform() * static_cast<double>(rest.size() - i));
    std::swap(rest[i], rest[std::min(j, rest.size() - 1)]);
    const Edit e = edit(rest[i]);
    *e.intact = 0;
    *e.state = ParallelBondState{};
    ++rep.damaged;
  }
  world.invalidate_neighbours();
  return rep;
}

}  // namespace bpm2d
