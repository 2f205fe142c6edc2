#include "lab/esys_mapping.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

namespace bpm2d {

namespace {

/// Quantile bins of `value` over the entries `order` names: bin of each entry, in [0, bins).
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
  if (w.clumps.size() > 0)
    throw EsysMappingError(
        "the specimen has clumps: ESyS-Particle 2.3.5 has no rigid clusters, and their mapping "
        "(stiff unbreakable bonds) is not built yet");
  if (w.smooth_joints.size() > 0 || !w.joint_planes.empty())
    throw EsysMappingError(
        "the specimen has joint planes: their mapping (a second bond group) is not built yet");
  if (w.flat_joints.size() > 0)
    throw EsysMappingError("the specimen has flat joints: ESyS-Particle has no flat-joint law");
  for (std::int32_t m : w.p.material)
    if (m != 0) throw EsysMappingError("the specimen has more than one material: only one is mapped yet");
  for (const ParallelBond& b : w.bonds.law)
    if (b.softening > 0.0)
      throw EsysMappingError("the specimen has softening bonds: ESyS's rotational bonds are brittle");
}

}  // namespace

EsysMapping map_to_esys(const World& w, int stiffness_bins, int strength_bins, int shear_bins) {
  refuse_what_does_not_map(w);
  if (stiffness_bins < 1 || strength_bins < 1 || shear_bins < 1)
    throw EsysMappingError("the bins must number at least one");
  EsysMapping m;
  const Bonds& b = w.bonds;
  std::vector<std::size_t> intact;
  for (std::size_t k = 0; k < b.size(); ++k)
    if (b.intact[k]) intact.push_back(k);
  if (intact.empty()) throw EsysMappingError("the specimen has no intact bond");
  const std::size_t n = intact.size();
  // Each bond's own ESyS values (scaling off: absolute).
  std::vector<double> kr(n), ks(n), kb(n), fn(n), fs(n), mb(n);
  double gap2 = 0.0;
  for (std::size_t q = 0; q < n; ++q) {
    const std::size_t k = intact[q];
    const ParallelBond& pb = b.law[k];
    kr[q] = pb.kn * pb.area;
    ks[q] = pb.ks * pb.area;
    kb[q] = pb.kn * pb.inertia;
    fn[q] = pb.sigma_c * pb.area;
    fs[q] = pb.tau_c * pb.area;
    mb[q] = pb.sigma_c * pb.inertia / pb.radius;
    const std::int32_t i = b.a[k], j = b.b[k];
    const double gap = (w.p.x[j] - w.p.x[i]).norm() - w.p.r[i] - w.p.r[j];
    gap2 += std::pow(gap / pb.radius, 2);
    m.gap_over_radius_max = std::max(m.gap_over_radius_max, std::fabs(gap / pb.radius));
  }
  m.gap_over_radius_rms = std::sqrt(gap2 / static_cast<double>(n));
  const std::vector<int> sbin = quantile_bins(kr, stiffness_bins), tbin = quantile_bins(fn, strength_bins),
                         hbin = quantile_bins(fs, shear_bins);
  const int groups = stiffness_bins * strength_bins * shear_bins;
  m.groups.resize(static_cast<std::size_t>(groups));
  for (int g = 0; g < groups; ++g) m.groups[static_cast<std::size_t>(g)].tag = g;
  std::vector<int> tag(n);
  for (std::size_t q = 0; q < n; ++q) {
    tag[q] = (sbin[q] * strength_bins + tbin[q]) * shear_bins + hbin[q];
    EsysBondGroup& g = m.groups[static_cast<std::size_t>(tag[q])];
    g.kr += kr[q], g.ks += ks[q], g.kb += kb[q], g.fn_max += fn[q], g.fs_max += fs[q], g.mb_max += mb[q];
    ++g.bonds;
  }
  for (EsysBondGroup& g : m.groups) {
    if (g.bonds == 0) continue;
    const double c = 1.0 / static_cast<double>(g.bonds);
    g.kr *= c, g.ks *= c, g.kb *= c, g.fn_max *= c, g.fs_max *= c, g.mb_max *= c;
    g.kt = g.kb;      // torsion: no 2D counterpart; the bending values, unused
    g.mt_max = 1e30;  // and never the cause of a break
  }
  std::vector<double> gkr(n), gfn(n), gfs(n);
  for (std::size_t q = 0; q < n; ++q) {
    const EsysBondGroup& g = m.groups[static_cast<std::size_t>(tag[q])];
    gkr[q] = g.kr, gfn[q] = g.fn_max, gfs[q] = g.fs_max;
    const std::size_t k = intact[q];
    m.bond_a.push_back(b.a[k]);
    m.bond_b.push_back(b.b[k]);
    m.bond_tag.push_back(tag[q]);
  }
  m.kr_rms = rms_relative(kr, gkr);
  m.fn_max_rms = rms_relative(fn, gfn);
  m.fs_max_rms = rms_relative(fs, gfs);
  const LinearContact& c = b.contact[intact.front()];
  m.contact_kn = c.kn, m.contact_ks = c.ks, m.contact_mu = c.mu;
  double rho = 0.0;
  for (std::size_t i = 0; i < w.p.size(); ++i)
    rho += w.p.mass[i] / (std::numbers::pi * w.p.r[i] * w.p.r[i] * kThickness);
  m.density = rho / static_cast<double>(std::max<std::size_t>(w.p.size(), 1));
  return m;
}

}  // namespace bpm2d
