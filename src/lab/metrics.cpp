#include "lab/metrics.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace bpm2d {

namespace {

/// The samples a crack-count fit uses: first..last, at most ~`points` evenly spaced, last included.
std::vector<std::size_t> fit_grid(std::size_t first, std::size_t last, std::size_t points = 400) {
  const std::size_t stride = std::max<std::size_t>(1, (last - first) / points);
  std::vector<std::size_t> idx;
  for (std::size_t i = first; i <= last; i += stride) idx.push_back(i);
  if (idx.back() != last) idx.push_back(last);
  return idx;
}

/// Suffix sums of a fit's points (x, y in order of x) from point j on: count, sum x, sum x^2,
/// sum y, sum x y. A ramp max(0, x - x_h) with its hinge at point h is zero up to point h, so every
/// normal-equation entry of a hinged fit is one of these, O(1) per entry.
struct SuffixSums {
  std::vector<double> c0, c1, c2, t0, t1;
  explicit SuffixSums(const std::vector<double>& x, const std::vector<double>& y) {
    const std::size_t n = x.size();
    c0.assign(n + 1, 0.0), c1.assign(n + 1, 0.0), c2.assign(n + 1, 0.0), t0.assign(n + 1, 0.0),
        t1.assign(n + 1, 0.0);
    for (std::size_t j = n; j-- > 0;) {
      c0[j] = c0[j + 1] + 1.0;
      c1[j] = c1[j + 1] + x[j];
      c2[j] = c2[j + 1] + x[j] * x[j];
      t0[j] = t0[j + 1] + y[j];
      t1[j] = t1[j + 1] + x[j] * y[j];
    }
  }
};

/// The fit with basis 1, x and a ramp at each of the points `hinges` (increasing): its
/// coefficients (NaN when singular) and the sum of squared residuals less sum y^2 (the same order of
/// fits as the residuals themselves).
template <int H>
Eigen::Matrix<double, H + 2, 1> hinged_fit(const SuffixSums& u, const std::vector<double>& x,
                                           const std::array<std::size_t, H>& hinges, double& sse_less_yy) {
  constexpr int n = H + 2;
  Eigen::Matrix<double, n, n> m;
  Eigen::Matrix<double, n, 1> rhs;
  m(0, 0) = u.c0[0];
  m(0, 1) = u.c1[0];
  m(1, 1) = u.c2[0];
  rhs(0) = u.t0[0];
  rhs(1) = u.t1[0];
  for (int h = 0; h < H; ++h) {
    const std::size_t k = hinges[h] + 1;
    const double xh = x[hinges[h]];
    m(0, h + 2) = u.c1[k] - xh * u.c0[k];
    m(1, h + 2) = u.c2[k] - xh * u.c1[k];
    rhs(h + 2) = u.t1[k] - xh * u.t0[k];
    for (int g = 0; g <= h; ++g) {  // x_g <= x_h: both ramps are nonzero from point k on
      const double xg = x[hinges[g]];
      m(g + 2, h + 2) = u.c2[k] - (xg + xh) * u.c1[k] + xg * xh * u.c0[k];
    }
  }
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < r; ++c) m(r, c) = m(c, r);
  const Eigen::Matrix<double, n, 1> c = m.ldlt().solve(rhs);
  sse_less_yy = -c.dot(rhs);
  return c;
}

/// The points of a crack-count fit from first to last on at most `points` samples, in order of
/// strain, mapped onto [0, 1] (strain) and [0, 1] (count) for conditioning. False: no strain range.
bool fit_points(const std::vector<Sample>& s, std::size_t first, std::size_t last, std::size_t points,
                std::vector<std::size_t>& idx, std::vector<double>& x, std::vector<double>& y) {
  idx = fit_grid(first, last, points);
  std::stable_sort(idx.begin(), idx.end(),
                   [&](std::size_t a, std::size_t b) { return s[a].axial_strain < s[b].axial_strain; });
  const double e0 = s[idx.front()].axial_strain;
  const double de = s[idx.back()].axial_strain - e0;
  const double n0 = static_cast<double>(s[idx.front()].cracks());
  const double dn = std::max(1.0, static_cast<double>(s[idx.back()].cracks()) - n0);
  if (!(de > 0.0)) return false;
  x.resize(idx.size());
  y.resize(idx.size());
  for (std::size_t j = 0; j < idx.size(); ++j) {
    x[j] = (s[idx[j]].axial_strain - e0) / de;
    y[j] = (static_cast<double>(s[idx[j]].cracks()) - n0) / dn;
  }
  return true;
}

/// z score of "the crack rate from i1 to i2 exceeds the rate from i0 to i1", counting cracks as
/// Poisson events: given the n cracks of both spans, those of the second are binomial with
/// p = its share of the strain.
double rate_rise_z(const std::vector<Sample>& s, std::size_t i0, std::size_t i1, std::size_t i2) {
  const double la = s[i1].axial_strain - s[i0].axial_strain;
  const double lb = s[i2].axial_strain - s[i1].axial_strain;
  const double na = static_cast<double>(s[i1].cracks() - s[i0].cracks());
  const double nb = static_cast<double>(s[i2].cracks() - s[i1].cracks());
  const double n = na + nb;
  if (!(la > 0.0) || !(lb > 0.0) || n <= 0.0) return 0.0;
  const double p = lb / (la + lb);
  return (nb - n * p) / std::sqrt(n * p * (1.0 - p));
}

}  // namespace

std::size_t crack_acceleration_index(const std::vector<Sample>& s, std::size_t first, std::size_t last) {
  if (last <= first + 3) return last;
  const std::vector<std::size_t> idx = fit_grid(first, last);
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

ThreeSegmentFit crack_three_segment_fit(const std::vector<Sample>& s, std::size_t first, std::size_t last) {
  ThreeSegmentFit f;
  f.first_hinge = f.second_hinge = last;
  if (last <= first + 4) return f;
  // The fit's points in order of strain (a platen test's strain only grows, so this is the grid's
  // order), strain mapped onto [0, 1] and counts onto [0, 1] for conditioning: neither changes
  // which hinges fit best, nor the signs of the slope changes.
  std::vector<std::size_t> idx;
  std::vector<double> x, y;
  if (!fit_points(s, first, last, 400, idx, x, y)) return f;
  const std::size_t n = idx.size();
  const SuffixSums u(x, y);
  double yy = 0.0;
  for (std::size_t j = n; j-- > 0;) yy += y[j] * y[j];
  double best = std::numeric_limits<double>::max();
  for (std::size_t a = 1; a + 2 < n; ++a)
    for (std::size_t b = a + 1; b + 1 < n; ++b) {
      // Basis 1, x, max(0, x - xa), max(0, x - xb): the same fit as the hinge form
      // c0 + c1 (x - xa) + c2 max(0, x - xa) + c3 max(0, x - xb), with the same c2 and c3.
      double sse_less_yy = 0.0;
      const Eigen::Vector4d c = hinged_fit<2>(u, x, {a, b}, sse_less_yy);
      if (!c.allFinite() || c[2] <= 0.0 || c[3] <= 0.0) continue;  // both bends must accelerate
      const double sse = yy + sse_less_yy;
      if (sse < best) {
        best = sse;
        f.found = true;
        f.first_hinge = idx[a];
        f.second_hinge = idx[b];
      }
    }
  if (f.found) f.first_rise_z = rate_rise_z(s, idx.front(), f.first_hinge, f.second_hinge);
  return f;
}

namespace {

/// The crack counts' variance over their mean against the hinged fit with its bends at the
/// samples `bends` (increasing; dispersion of CrackDamageSpread), on the fit's own points.
template <int H>
double crack_dispersion(const std::vector<Sample>& s, std::size_t first, std::size_t last, std::size_t points,
                        const std::array<std::size_t, H>& bends) {
  std::vector<std::size_t> idx;
  std::vector<double> x, y;
  if (!fit_points(s, first, last, points, idx, x, y) || idx.size() < 2 * H + 4) return 1.0;
  std::array<std::size_t, H> h{};
  int seen = 0;
  for (std::size_t j = 0; j < idx.size(); ++j)
    for (int b = 0; b < H; ++b)
      if (idx[j] == bends[b]) h[b] = j, ++seen;
  if (seen != H) return 1.0;  // not that fit's own points
  double unused = 0.0;
  const SuffixSums u(x, y);
  const Eigen::Matrix<double, H + 2, 1> c = hinged_fit<H>(u, x, h, unused);
  if (!c.allFinite()) return 1.0;
  // Back to counts: y was (N - n0) / dn.
  const double dn = std::max(1.0, static_cast<double>(s[idx.back()].cracks() - s[idx.front()].cracks()));
  auto fitted = [&](std::size_t j) {
    double v = c[0] + c[1] * x[j];
    for (int b = 0; b < H; ++b) v += c[b + 2] * std::max(0.0, x[j] - x[h[b]]);
    return dn * v;
  };
  double sq = 0.0, mean = 0.0;
  const std::size_t k = idx.size() - 1;
  for (std::size_t j = 1; j <= k; ++j) {
    const double observed = static_cast<double>(s[idx[j]].cracks() - s[idx[j - 1]].cracks());
    const double expected = fitted(j) - fitted(j - 1);
    sq += (observed - expected) * (observed - expected);
    mean += expected;
  }
  mean /= static_cast<double>(k);
  if (!(mean > 0.0)) return 1.0;
  return std::max(1.0, sq / static_cast<double>(k - (H + 2)) / mean);
}

/// The earliest of `bends` (increasing sample indices between first and last) at which the crack
/// rate rises significantly with that dispersion (CrackDamageSpread::onset); NaN if none.
double significant_onset(const std::vector<Sample>& s, std::size_t first, std::size_t last,
                         const std::vector<std::size_t>& bends, double dispersion) {
  // No bend before b passed, so crack initiation to bend b counts as one steady stretch.
  for (std::size_t b = 0; b < bends.size(); ++b) {
    const std::size_t after = b + 1 < bends.size() ? bends[b + 1] : last;
    if (rate_rise_z(s, first, bends[b], after) / std::sqrt(dispersion) >= kCrackRateRiseZ)
      return s[bends[b]].axial_stress;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

FourSegmentFit crack_four_segment_fit(const std::vector<Sample>& s, std::size_t first, std::size_t last) {
  FourSegmentFit f;
  f.hinges.fill(last);
  if (last <= first + 6) return f;
  std::vector<std::size_t> idx;
  std::vector<double> x, y;
  if (!fit_points(s, first, last, kFourSegmentGridPoints, idx, x, y)) return f;
  const std::size_t n = idx.size();
  const SuffixSums u(x, y);
  double best = std::numeric_limits<double>::max();
  for (std::size_t a = 1; a + 3 < n; ++a)
    for (std::size_t b = a + 1; b + 2 < n; ++b)
      for (std::size_t c = b + 1; c + 1 < n; ++c) {
        double sse = 0.0;
        const Eigen::Matrix<double, 5, 1> k = hinged_fit<3>(u, x, {a, b, c}, sse);
        if (!k.allFinite() || k[2] <= 0.0 || k[3] <= 0.0 || k[4] <= 0.0) continue;  // every bend accelerates
        if (sse < best) {
          best = sse;
          f.found = true;
          f.hinges = {idx[a], idx[b], idx[c]};
        }
      }
  return f;
}

CrackDamageSpread crack_damage_spread(const std::vector<Sample>& s, const Metrics& m) {
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  CrackDamageSpread out;
  for (auto& row : out.stress) row.fill(nan);
  for (auto& row : out.onset) row.fill(nan);
  out.onset_stress = nan;
  out.low = out.high = m.crack_damage;
  for (int k = 0; k < 3; ++k) {
    const int every = kSpreadSamplings[k];
    std::vector<Sample> sub;
    if (every > 1)
      for (std::size_t i = 0; i < s.size(); i += static_cast<std::size_t>(every)) sub.push_back(s[i]);
    const std::vector<Sample>& series = every > 1 ? sub : s;
    if (series.empty()) continue;
    const Metrics mk = every > 1 ? analyze(series) : m;
    if (mk.cracks_at_peak <= 0) continue;
    const std::size_t ci = mk.initiation_index, pk = mk.peak_index;
    const ThreeSegmentFit& f3 = mk.crack_fit;
    const FourSegmentFit f4 = crack_four_segment_fit(series, ci, pk);
    out.stress[0][k] = mk.crack_damage_two_segment;
    if (f3.found) out.stress[1][k] = series[f3.first_hinge].axial_stress;
    if (f4.found) out.stress[2][k] = series[f4.hinges[0]].axial_stress;
    double dispersion = 1.0;
    if (f4.found)
      dispersion = crack_dispersion<3>(series, ci, pk, kFourSegmentGridPoints, f4.hinges);
    else if (f3.found)
      dispersion = crack_dispersion<2>(series, ci, pk, 400, {f3.first_hinge, f3.second_hinge});
    out.onset[0][k] = significant_onset(series, ci, pk, {mk.damage_two_segment_index}, dispersion);
    if (f3.found)
      out.onset[1][k] = significant_onset(series, ci, pk, {f3.first_hinge, f3.second_hinge}, dispersion);
    if (f4.found)
      out.onset[2][k] =
          significant_onset(series, ci, pk, {f4.hinges[0], f4.hinges[1], f4.hinges[2]}, dispersion);
    if (k == 0) out.dispersion = dispersion;
  }
  for (const auto& row : out.stress)
    for (double v : row)
      if (std::isfinite(v)) out.low = std::min(out.low, v), out.high = std::max(out.high, v);
  const double onset = out.onset[1][0];
  if (m.cracks_at_peak <= 0 || !std::isfinite(onset)) return out;
  // Constant rate before the onset: the second half of [crack initiation, onset] (in strain)
  // against the first.
  const std::size_t ci = m.initiation_index;
  std::size_t at = ci;
  while (at < m.peak_index && s[at].axial_stress != onset) ++at;
  const double e_mid = 0.5 * (s[ci].axial_strain + s[at].axial_strain);
  std::size_t mid = ci;
  while (mid < at && s[mid].axial_strain < e_mid) ++mid;
  out.before_onset_rise_z = rate_rise_z(s, ci, mid, at) / std::sqrt(out.dispersion);
  // The three- and four-segment onsets within the tolerance of each other.
  const double four = out.onset[2][0];
  out.single_onset = std::isfinite(four) &&
                     std::fabs(onset - four) <= kSingleOnsetTolerance * m.peak_stress &&
                     out.before_onset_rise_z < kConstantRateZ;
  if (out.single_onset) out.onset_stress = onset;
  return out;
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
    const std::size_t cd2 = crack_acceleration_index(s, ci, m.peak_index);
    m.crack_fit = crack_three_segment_fit(s, ci, m.peak_index);
    const bool rises = m.crack_fit.found && m.crack_fit.first_rise_z >= kCrackRateRiseZ;
    const std::size_t cd = rises ? m.crack_fit.first_hinge : cd2;
    m.crack_damage = s[cd].axial_stress;
    m.crack_damage_two_segment = s[cd2].axial_stress;
    m.initiation_index = ci;
    m.damage_index = cd;
    m.damage_two_segment_index = cd2;
  } else {
    m.crack_initiation = m.peak_stress;
    m.crack_damage = m.crack_damage_two_segment = m.peak_stress;
    m.initiation_index = m.damage_index = m.damage_two_segment_index = m.peak_index;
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
