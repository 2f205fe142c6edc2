#include "lab/esys_mapping.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <numeric>
#include <utility>

#include "core/parallel_bond.h"

namespace bpm2d {

namespace {

/// One ESyS bond before grouping: its ends, kind and its own values.
struct OwnBond {
  std::int32_t a = 0, b = 0;
  int kind = 0;  ///< index into kKinds
  double kr = 0.0, ks = 0.0, kb = 0.0, fn = 0.0, fs = 0.0, mb = 0.0;
};

constexpr const char* kKinds[] = {"matrix", "clump interface", "joint", "clump member"};
constexpr double kNeverBreaks = 1e30;  ///< N, N m: a break force no bond reaches

OwnBond own_values(std::int32_t a, std::int32_t b, int kind, const ParallelBond& pb) {
  return OwnBond{a,
                 b,
                 kind,
                 pb.kn * pb.area,
                 pb.ks * pb.area,
                 pb.kn * pb.inertia,
                 pb.sigma_c * pb.area,
                 pb.tau_c * pb.area,
                 pb.sigma_c * pb.inertia / pb.radius};
}

/// Quantile bins of the values: bin of each, in [0, bins).
std::vector<int> quantile_bins(const std::vector<double>& value, int bins) {
  std::vector<std::size_t> order(value.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t i, std::size_t j) { return value[i] < value[j]; });
  std::vector<int> bin(value.size(), 0);
  const std::size_t n = value.size();
  for (std::size_t q = 0; q < n; ++q)
    bin[order[q]] = static_cast<int>(q * static_cast<std::size_t>(bins) / std::max<std::size_t>(n, 1));
  return bin;
}

/// The bins asked for, or one when every value is the same.
int bins_for(const std::vector<double>& v, int requested) {
  if (v.empty()) return 1;
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  return *hi - *lo <= 1e-12 * std::fabs(*hi) ? 1 : requested;
}

/// Root mean square of (group value - own value) over the mean own value: how far the groups'
/// values are from the bonds', in units of the typical value (a bond whose own value is near zero,
/// the tail of a strength distribution, does not dominate as a relative error would).
double rms_relative(const std::vector<double>& own, const std::vector<double>& group) {
  if (own.empty()) return 0.0;
  double s = 0.0, mean = 0.0;
  for (std::size_t k = 0; k < own.size(); ++k) s += std::pow(group[k] - own[k], 2), mean += own[k];
  mean /= static_cast<double>(own.size());
  return mean > 0.0 ? std::sqrt(s / static_cast<double>(own.size())) / mean : 0.0;
}

void refuse_what_does_not_map(const World& w) {
  if (w.smooth_joints.size() > 0)
    throw EsysMappingError("the specimen has smooth joints: ESyS-Particle has no smooth-joint law");
  if (w.flat_joints.size() > 0)
    throw EsysMappingError("the specimen has flat joints: ESyS-Particle has no flat-joint law");
  for (std::int32_t m : w.p.material)
    if (m < 0 || m > 1) throw EsysMappingError("the specimen has more than a matrix and a clump material");
  for (const ParallelBond& b : w.bonds.law)
    if (b.softening > 0.0)
      throw EsysMappingError("the specimen has softening bonds: ESyS's rotational bonds are brittle");
}

/// The specimen's intact bonds, then bonds of the clump material that never break between each
/// clump's members closer than the gap ratio (a rigid grain as a stiff elastic one).
std::vector<OwnBond> own_bonds(const World& w, const EsysMapOptions& o, std::size_t& clump_bonds) {
  std::vector<OwnBond> out;
  const Bonds& b = w.bonds;
  for (std::size_t k = 0; k < b.size(); ++k)
    if (b.intact[k]) out.push_back(own_values(b.a[k], b.b[k], static_cast<int>(b.kind[k]), b.law[k]));
  clump_bonds = 0;
  if (w.clumps.size() == 0) return out;
  if (w.rules.materials.size() < 2) throw EsysMappingError("the specimen has clumps but no clump material");
  const MaterialSettings& q = w.rules.materials[1];
  for (std::size_t c = 0; c < w.clumps.size(); ++c)
    for (std::int32_t s = w.clumps.offset[c]; s < w.clumps.offset[c + 1]; ++s)
      for (std::int32_t t = s + 1; t < w.clumps.offset[c + 1]; ++t) {
        std::int32_t i = w.clumps.members[static_cast<std::size_t>(s)];
        std::int32_t j = w.clumps.members[static_cast<std::size_t>(t)];
        if (i > j) std::swap(i, j);
        const double ri = w.p.r[i], rj = w.p.r[j];
        if ((w.p.x[j] - w.p.x[i]).norm() - ri - rj > o.clump_gap_ratio * std::min(ri, rj)) continue;
        ParallelBond pb =
            make_parallel_bond(ri, rj, q.pb_Ec, q.pb_kn_ks, q.pb_lambda, kNeverBreaks, kNeverBreaks);
        if (q.pb_kn > 0.0) pb.kn = q.pb_kn, pb.ks = q.pb_kn / q.pb_kn_ks;
        OwnBond own = own_values(i, j, 3, pb);
        own.kr *= o.clump_stiffness_factor, own.ks *= o.clump_stiffness_factor,
            own.kb *= o.clump_stiffness_factor;
        own.fn = own.fs = own.mb = kNeverBreaks;
        out.push_back(own);
        ++clump_bonds;
      }
  return out;
}

/// Groups the bonds by kind and, within a kind, by quantile bins; fills m.groups and m.bond_*.
void group_bonds(const std::vector<OwnBond>& own, const EsysMapOptions& o, EsysMapping& m) {
  std::vector<int> tag(own.size(), 0);
  int base = 0;
  for (int kind = 0; kind < 4; ++kind) {
    std::vector<std::size_t> idx;
    for (std::size_t q = 0; q < own.size(); ++q)
      if (own[q].kind == kind) idx.push_back(q);
    if (idx.empty()) continue;
    std::vector<double> kr, fn, fs;
    for (std::size_t q : idx) kr.push_back(own[q].kr), fn.push_back(own[q].fn), fs.push_back(own[q].fs);
    const int tb = bins_for(fn, o.strength_bins), hb = bins_for(fs, o.shear_bins);
    // A kind whose strengths are all the same (joints, interfaces, the clumps' members) spends its
    // groups on stiffness.
    const int sb =
        bins_for(kr, tb * hb == 1 ? o.stiffness_bins * o.strength_bins * o.shear_bins : o.stiffness_bins);
    const std::vector<int> s = quantile_bins(kr, sb), t = quantile_bins(fn, tb), h = quantile_bins(fs, hb);
    for (std::size_t u = 0; u < idx.size(); ++u) tag[idx[u]] = base + (s[u] * tb + t[u]) * hb + h[u];
    for (int g = 0; g < sb * tb * hb; ++g) m.groups.push_back(EsysBondGroup{base + g, kKinds[kind]});
    base += sb * tb * hb;
  }
  for (std::size_t q = 0; q < own.size(); ++q) {
    EsysBondGroup& g = m.groups[static_cast<std::size_t>(tag[q])];
    g.kr += own[q].kr, g.ks += own[q].ks, g.kb += own[q].kb;
    g.fn_max += own[q].fn, g.fs_max += own[q].fs, g.mb_max += own[q].mb;
    ++g.bonds;
    m.bond_a.push_back(own[q].a);
    m.bond_b.push_back(own[q].b);
    m.bond_tag.push_back(tag[q]);
  }
  for (EsysBondGroup& g : m.groups) {
    if (g.bonds == 0) continue;
    const double c = 1.0 / static_cast<double>(g.bonds);
    g.kr *= c, g.ks *= c, g.kb *= c, g.fn_max *= c, g.fs_max *= c, g.mb_max *= c;
    g.kt = g.kb;              // torsion: no 2D counterpart; the bending values, unused
    g.mt_max = kNeverBreaks;  // and never the cause of a break
  }
  std::vector<double> own_kr, own_fn, own_fs, gkr, gfn, gfs;
  for (std::size_t q = 0; q < own.size(); ++q) {
    if (own[q].kind == 3) continue;  // the clumps' members: no bpm2d bond to be close to
    const EsysBondGroup& g = m.groups[static_cast<std::size_t>(tag[q])];
    own_kr.push_back(own[q].kr), own_fn.push_back(own[q].fn), own_fs.push_back(own[q].fs);
    gkr.push_back(g.kr), gfn.push_back(g.fn_max), gfs.push_back(g.fs_max);
  }
  m.kr_rms = rms_relative(own_kr, gkr);
  m.fn_max_rms = rms_relative(own_fn, gfn);
  m.fs_max_rms = rms_relative(own_fs, gfs);
}

/// The contact law of each pair of particle tags, read from the specimen's own pairs (bonded
/// pairs' contacts and the contact list); a pair of tags with none takes the joint law across a
/// plane (tags of different parity) or else the matrix's.
void contact_groups(const World& w, EsysMapping& m) {
  std::map<std::pair<int, int>, LinearContact> law;
  auto see = [&](std::int32_t a, std::int32_t b, const LinearContact& c) {
    int t1 = m.particle_tag[static_cast<std::size_t>(a)], t2 = m.particle_tag[static_cast<std::size_t>(b)];
    if (t1 > t2) std::swap(t1, t2);
    const auto [it, fresh] = law.emplace(std::pair{t1, t2}, c);
    if (!fresh && (std::fabs(it->second.kn - c.kn) > 1e-9 * c.kn ||
                   std::fabs(it->second.ks - c.ks) > 1e-9 * c.ks || it->second.mu != c.mu))
      ++m.contact_mismatches;
  };
  for (std::size_t k = 0; k < w.bonds.size(); ++k) see(w.bonds.a[k], w.bonds.b[k], w.bonds.contact[k]);
  for (std::size_t k = 0; k < w.contacts.size(); ++k)
    see(w.contacts.a[k], w.contacts.b[k], w.contacts.law[k]);
  if (law.empty()) throw EsysMappingError("the specimen has no contact or bond to take a contact law from");
  std::vector<int> present;
  for (int t : m.particle_tag)
    if (std::find(present.begin(), present.end(), t) == present.end()) present.push_back(t);
  std::sort(present.begin(), present.end());
  const LinearContact fallback = law.begin()->second;
  for (std::size_t u = 0; u < present.size(); ++u)
    for (std::size_t v = u; v < present.size(); ++v) {
      const int t1 = present[u], t2 = present[v];
      LinearContact c = fallback;
      if (auto it = law.find({t1, t2}); it != law.end()) {
        c = it->second;
      } else {
        for (const auto& [tags, l] : law)
          if (((tags.first ^ tags.second) & 2) == ((t1 ^ t2) & 2)) c = l;
      }
      m.contacts.push_back(EsysContactGroup{t1, t2, c.kn, c.ks, c.mu});
    }
}

/// ESyS's time step: each particle alone (a clump's members too), translating against the normal
/// stiffnesses of its bonds and contacts summed, and turning against its bonds' bending stiffness
/// plus the shear stiffnesses at its radius (r^2 ks), with ESyS's sphere inertia 2/5 m r^2. The
/// turning bound is the one that binds once the grains' bonds are made much stiffer
/// (--grain-stiffness): without it an export at 16 times blew up within 4,000 steps.
double esys_dt(const World& w, const EsysMapping& m, double safety) {
  std::vector<double> k(w.p.size(), 0.0), turn(w.p.size(), 0.0);
  auto contact = [&](int t1, int t2) -> const EsysContactGroup* {
    if (t1 > t2) std::swap(t1, t2);
    for (const EsysContactGroup& c : m.contacts)
      if (c.tag1 == t1 && c.tag2 == t2) return &c;
    return nullptr;
  };
  for (std::size_t q = 0; q < m.bond_a.size(); ++q) {
    const auto a = static_cast<std::size_t>(m.bond_a[q]), b = static_cast<std::size_t>(m.bond_b[q]);
    const EsysBondGroup& g = m.groups[static_cast<std::size_t>(m.bond_tag[q])];
    const EsysContactGroup* c = contact(m.particle_tag[a], m.particle_tag[b]);
    const double kn = g.kr + (c ? c->kn : 0.0), ks = g.ks + (c ? c->ks : 0.0);
    k[a] += kn, k[b] += kn;
    turn[a] += g.kb + w.p.r[a] * w.p.r[a] * ks, turn[b] += g.kb + w.p.r[b] * w.p.r[b] * ks;
  }
  double dt = 1e300;
  for (std::size_t i = 0; i < w.p.size(); ++i) {
    if (k[i] > 0.0) dt = std::min(dt, std::sqrt(w.p.mass[i] / k[i]));
    if (turn[i] > 0.0) dt = std::min(dt, std::sqrt(0.4 * w.p.mass[i] * w.p.r[i] * w.p.r[i] / turn[i]));
  }
  return safety * dt;
}

}  // namespace

EsysMapping map_to_esys(const World& w, const EsysMapOptions& o) {
  refuse_what_does_not_map(w);
  if (o.stiffness_bins < 1 || o.strength_bins < 1 || o.shear_bins < 1)
    throw EsysMappingError("the bins must number at least one");
  if (!(o.clump_stiffness_factor > 0.0))
    throw EsysMappingError("the grains' stiffness factor must be positive");
  EsysMapping m;
  const std::vector<OwnBond> own = own_bonds(w, o, m.clump_bonds);
  if (own.empty()) throw EsysMappingError("the specimen has no intact bond");
  double gap2 = 0.0;
  std::size_t specimen_bonds = 0;
  for (const OwnBond& q : own) {
    if (q.kind == 3) continue;
    const double rbar = std::min(w.p.r[q.a], w.p.r[q.b]);  // lambda = 1 for the gap's scale
    const double gap = (w.p.x[q.b] - w.p.x[q.a]).norm() - w.p.r[q.a] - w.p.r[q.b];
    gap2 += std::pow(gap / rbar, 2);
    m.gap_over_radius_max = std::max(m.gap_over_radius_max, std::fabs(gap / rbar));
    ++specimen_bonds;
  }
  m.gap_over_radius_rms = std::sqrt(gap2 / static_cast<double>(std::max<std::size_t>(specimen_bonds, 1)));
  group_bonds(own, o, m);
  const bool joints = !w.joint_planes.empty();
  m.particle_tag.resize(w.p.size());
  m.tag_density.assign(4, 0.0);
  std::vector<double> count(4, 0.0);
  for (std::size_t i = 0; i < w.p.size(); ++i) {
    const int layer = joints && w.p.layer[i] >= 0 ? (w.p.layer[i] & 1) : 0;
    const int t = (w.p.material[i] & 1) | (layer << 1);
    m.particle_tag[i] = t;
    m.tag_density[static_cast<std::size_t>(t)] +=
        w.p.mass[i] / (std::numbers::pi * w.p.r[i] * w.p.r[i] * kThickness);
    count[static_cast<std::size_t>(t)] += 1.0;
  }
  for (std::size_t t = 0; t < 4; ++t)
    if (count[t] > 0.0) m.tag_density[t] /= count[t];
  contact_groups(w, m);
  m.dt = esys_dt(w, m, o.dt_safety);
  return m;
}

}  // namespace bpm2d
