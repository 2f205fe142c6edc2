#include "lab/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

namespace bpm2d {

std::size_t crack_acceleration_index(const std::vector<Sample>& s, std::size_t first,
                                     std::size_t last) {
  if (last <= first + 3) return last;
  // At most ~400 evenly spaced points keep the O(n^2) search cheap on long series.
  const std::size_t stride = std::max<std::size_t>(1, (last - first) / 400);
  std::vector<std::size_t> idx;
  for (std::size_t i = first; i <= last; i += stride) idx.push_back(i);
  if (idx.back() != last) idx.push_back(last);
  double best = std::numeric_limits<double>::max();
  std::size_t best_i = last;
  for (std::size_t h = 1; h + 1 < idx.size(); ++h) {
    const double eb = s[idx[h]].axial_strain;
    Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
    Eigen::Vector3d atb = Eigen::Vector3d::Zero();
    for (std::size_t i : idx) {
      const double e = s[i].axial_strain - eb;
      const Eigen::Vector3d row(1.0, e, std::max(0.0, e));
      ata += row * row.transpose();
      atb += row * static_cast<double>(s[i].cracks());
    }
    const Eigen::Vector3d c = ata.ldlt().solve(atb);
    if (!c.allFinite() || c[2] <= 0.0) continue;  // not an acceleration
    double sse = 0.0;
    for (std::size_t i : idx) {
      const double e = s[i].axial_strain - eb;
      const double r = c[0] + c[1] * e + c[2] * std::max(0.0, e) - static_cast<double>(s[i].cracks());
      sse += r * r;
    }
    if (sse < best) {
      best = sse;
      best_i = idx[h];
    }
  }
  return best_i;
}

Metrics analyze(const std::vector<Sample>& s, double initiation_fraction) {
  Metrics m;
  if (s.empty()) return m;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s[i].axial_stress > m.peak_stress) {
      m.peak_stress = s[i].axial_stress;
      m.peak_index = i;
    }
  m.peak_strain = s[m.peak_index].axial_strain;
  m.has_peak = m.peak_index + 1 < s.size() && s.back().axial_stress < m.peak_stress;
  m.cracks_tension = s.back().cracks_tension;
  m.cracks_shear = s.back().cracks_shear;
  m.cracks_at_peak = s[m.peak_index].cracks();

  // E and Poisson's ratio: secant from the first sample to the first sample at 50 % of peak.
  std::size_t half = m.peak_index;
  for (std::size_t i = 0; i <= m.peak_index; ++i)
    if (s[i].axial_stress >= 0.5 * m.peak_stress) {
      half = i;
      break;
    }
  const double de = s[half].axial_strain - s[0].axial_strain;
  if (de > 0.0) {
    m.youngs_modulus = (s[half].axial_stress - s[0].axial_stress) / de;
    m.poisson_ratio = -(s[half].lateral_strain - s[0].lateral_strain) / de;
  }

  // Crack initiation: the count reaches the fraction of the count at peak (at least one crack).
  std::size_t ci = m.peak_index;
  if (m.cracks_at_peak > 0) {
    const double threshold =
        std::max(1.0, std::ceil(initiation_fraction * static_cast<double>(m.cracks_at_peak)));
    for (std::size_t i = 0; i <= m.peak_index; ++i)
      if (static_cast<double>(s[i].cracks()) >= threshold) {
        ci = i;
        break;
      }
    m.crack_initiation = s[ci].axial_stress;
    const std::size_t cd = crack_acceleration_index(s, ci, m.peak_index);
    m.crack_damage = s[cd].axial_stress;
    m.initiation_index = ci;
    m.damage_index = cd;
  } else {
    m.crack_initiation = m.peak_stress;
    m.crack_damage = m.peak_stress;
    m.initiation_index = m.damage_index = m.peak_index;
  }

  // Volumetric reversal: the largest volumetric (compaction) strain before peak.
  std::size_t v2 = 0, v5 = 0;
  for (std::size_t i = 0; i <= m.peak_index; ++i) {
    if (s[i].volumetric_2d() > s[v2].volumetric_2d()) v2 = i;
    if (s[i].volumetric_eq5() > s[v5].volumetric_eq5()) v5 = i;
  }
  m.crack_damage_volumetric_2d = s[v2].axial_stress;
  m.crack_damage_volumetric_eq5 = s[v5].axial_stress;
  return m;
}

}  // namespace bpm2d
