#include "lab/loop_analysis.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "lab/format.h"
#include "lab/least_squares.h"

namespace bpm2d {

// ---------------------------------------------------------------------------------------------
// Martin's regions
// ---------------------------------------------------------------------------------------------

namespace {

/// A loading branch resampled at N stress levels from `lo` to the peak: axial, lateral and
/// volumetric strain at each, the window of levels within +-h of it, and the tangent modulus by a
/// local least-squares line over that window.
struct Resampled {
  static constexpr std::size_t N = 200;
  double h = 0.0, eps = 0.0;
  std::vector<double> sig, ea, el, ev, Et;
  std::vector<std::size_t> wlo, whi;
};

Resampled resample(const MeasuredCurve& b, double lo, double peak) {
  Resampled r;
  constexpr std::size_t N = Resampled::N;
  const double h = r.h = 0.05 * peak;
  r.sig.resize(N);
  r.ea.resize(N);
  r.el.resize(N);
  r.ev.resize(N);
  for (std::size_t j = 0; j < N; ++j) {
    r.sig[j] = lo + (peak - lo) * static_cast<double>(j) / static_cast<double>(N - 1);
    r.ea[j] = interpolate(b.stress_Pa, b.axial_strain, r.sig[j]);
    r.el[j] = interpolate(b.stress_Pa, b.lateral_strain, r.sig[j]);
    r.ev[j] = r.ea[j] + 2.0 * r.el[j];
  }
  const double eps = r.eps = 1e-9 * peak;
  r.wlo.resize(N);
  r.whi.resize(N);
  for (std::size_t j = 0; j < N; ++j) {
    std::size_t a = j, c = j;
    while (a > 0 && r.sig[a - 1] >= r.sig[j] - h - eps) --a;
    while (c + 1 < N && r.sig[c + 1] <= r.sig[j] + h + eps) ++c;
    r.wlo[j] = a;
    r.whi[j] = c;
  }
  r.Et.assign(N, 0.0);
  for (std::size_t j = 0; j < N; ++j) {
    const double C = fit_line(r.sig, r.ea, r.wlo[j], r.whi[j]).slope;
    r.Et[j] = C > 0 ? 1.0 / C : 0.0;  // a negative compliance (noise) counts as no stiffness
  }
  return r;
}

/// The level of the smoothed volumetric strain's maximum (the last level when it does not reverse
/// before the peak; `reversal` says which).
std::size_t volumetric_maximum(const Resampled& r, bool& reversal) {
  constexpr std::size_t N = Resampled::N;
  const std::vector<double>& ev = r.ev;
  const std::vector<std::size_t>&wlo = r.wlo, &whi = r.whi;
  std::vector<double> evs(N);
  for (std::size_t j = 0; j < N; ++j) {
    double s = 0;
    for (std::size_t k = wlo[j]; k <= whi[j]; ++k) s += ev[k];
    evs[j] = s / static_cast<double>(whi[j] - wlo[j] + 1);
  }
  std::size_t jcd = 0;
  for (std::size_t j = 1; j < N; ++j)
    if (evs[j] > evs[jcd]) jcd = j;
  reversal = jcd + 1 < N && evs[N - 1] < evs[jcd];
  if (!reversal) jcd = N - 1;
  return jcd;
}

/// The hinge of cv = c0 + c2 s + c1 max(0, s - s_b)^p (s = sigma / peak, p in {1, 2}, c1 < 0:
/// dilatant) with the least squares over levels [jf, jcd]; jcd when there is none.
std::size_t dilatant_hinge(const std::vector<double>& cv, const std::vector<double>& sig, std::size_t jf,
                           std::size_t jcd, double peak) {
  double best = -1.0;
  std::size_t best_j = jcd;
  if (jcd > jf + 3) {
    std::vector<double> y(cv.begin() + static_cast<std::ptrdiff_t>(jf),
                          cv.begin() + static_cast<std::ptrdiff_t>(jcd) + 1);
    std::vector<std::vector<double>> cols(3, std::vector<double>(y.size()));
    for (std::size_t j = jf; j <= jcd; ++j) {
      cols[0][j - jf] = 1.0;
      cols[1][j - jf] = sig[j] / peak;
    }
    for (std::size_t hb = jf + 1; hb + 1 < jcd; ++hb)
      for (int p = 1; p <= 2; ++p) {
        for (std::size_t j = jf; j <= jcd; ++j)
          cols[2][j - jf] = std::pow(std::max(0.0, (sig[j] - sig[hb]) / peak), p);
        std::vector<double> coef;
        const double sse = lsq(cols, y, &coef);
        if (!(coef[2] < 0)) continue;
        if (best < 0 || sse < best) best = sse, best_j = hb;
      }
  }
  return best_j;
}

/// The tangent modulus's maximum Emax (at jmax, preferring levels whose +-h window lies inside
/// the loading branch), the first level at 90 % of it (closure ends, jcc) and the last level of
/// the run at 90 % or more from jmax on (the axial-linear region ends, jle).
struct LinearRegion {
  double Emax = 0.0;
  std::size_t jmax = 0, jcc = 0, jle = 0;
};
LinearRegion linear_region(const Resampled& rs, double lo, double peak) {
  constexpr std::size_t N = Resampled::N;
  const double h = rs.h, eps = rs.eps;
  const std::vector<double>&sig = rs.sig, &Et = rs.Et;
  LinearRegion L;
  double& Emax = L.Emax;
  std::size_t& jmax = L.jmax;
  for (std::size_t j = 0; j < N; ++j) {
    const bool full = sig[j] - h >= lo - eps && sig[j] + h <= peak + eps;
    if (full && Et[j] > Emax) Emax = Et[j], jmax = j;
  }
  if (Emax <= 0.0)
    for (std::size_t j = 0; j < N; ++j)
      if (Et[j] > Emax) Emax = Et[j], jmax = j;
  L.jcc = jmax;
  for (std::size_t j = 0; j <= jmax; ++j)
    if (Et[j] >= 0.9 * Emax) {
      L.jcc = j;
      break;
    }
  L.jle = jmax;
  while (L.jle + 1 < N && Et[L.jle + 1] >= 0.9 * Emax) ++L.jle;
  return L;
}

}  // namespace

MartinRegions martin_regions(const MeasuredCurve& curve) {
  MartinRegions R;
  R.has_lateral = curve.has_lateral;
  R.crack_initiation_stress = R.crack_initiation_strain = kNaN;
  R.crack_damage_stress = R.crack_damage_strain = kNaN;
  std::string note;
  const MeasuredCurve b = loading_branch(curve, &note);
  R.notes.push_back(note);
  if (b.size() == 0) return R;
  R.peak_stress = b.stress_Pa.back();
  R.peak_strain = b.axial_strain.back();
  const MeasuredCurve post = post_peak_branch(curve);
  R.has_post_peak = post.size() > 1;
  R.post_peak_last_stress = post.size() ? post.stress_Pa.back() : R.peak_stress;
  const double peak = R.peak_stress;
  const double lo = std::max(b.stress_Pa.front(), 0.0);
  if (b.size() < 3 || !(peak > lo)) {
    R.notes.push_back("too few loading rows to find the regions");
    return R;
  }

  // 1. Resample at N stress levels; tangent compliance by a local least-squares line (+-h).
  const Resampled rs = resample(b, lo, peak);
  constexpr std::size_t N = Resampled::N;
  const double eps = rs.eps;
  const std::vector<double>&sig = rs.sig, &ea = rs.ea, &el = rs.el, &ev = rs.ev, &Et = rs.Et;
  // 2. Closure end and axial-linear region.
  const LinearRegion lin = linear_region(rs, lo, peak);
  const double Emax = lin.Emax;
  const std::size_t jmax = lin.jmax, jcc = lin.jcc, jle = lin.jle;
  R.initial_modulus = Et[0];
  R.max_modulus = Emax;
  R.closure_stress = sig[jcc];
  R.closure_strain = ea[jcc];
  R.linear_end_stress = sig[jle];
  if (jcc == 0)
    R.notes.push_back("no closure region: the tangent modulus is within 10 % of its maximum (" +
                      significant(Emax / 1e9, 3) + " GPa) from the start");
  else
    R.notes.push_back("closure: tangent modulus " + significant(Et[0] / 1e9, 3) +
                      " GPa at the start, 90 % of "
                      "its maximum " +
                      significant(Emax / 1e9, 3) + " GPa (at " + mpa(sig[jmax]) + ") first at " +
                      mpa(sig[jcc]) + ", axial strain " + significant(ea[jcc] * 100.0, 4) + " %");

  // 3. Fit window: lower half of the linear region, at least 10 % of peak wide.
  auto level_at = [&](double s) {
    std::size_t j = 0;
    while (j + 1 < N && sig[j + 1] <= s + eps) ++j;
    return j;
  };
  // The fit (and the crack-initiation search) starts where the modulus reaches 97 % of its
  // maximum: the closure tail still curves the strains between 90 and 97 %.
  std::size_t jf = jcc;
  while (jf < jmax && Et[jf] < 0.97 * Emax) ++jf;
  std::size_t jt = level_at(sig[jf] + std::max(0.5 * (sig[jle] - sig[jf]), 0.1 * peak));
  jt = std::max(jt, std::min(jf + 2, N - 1));
  auto fit = [&](std::size_t a, std::size_t c) {
    const double ca = fit_line(sig, ea, a, c).slope;
    R.E_linear = ca > 0 ? 1.0 / ca : 0.0;
    R.nu_linear = curve.has_lateral && ca > 0 ? -fit_line(sig, el, a, c).slope / ca : 0.0;
    R.fit_from_stress = sig[a];
    R.fit_to_stress = sig[c];
  };
  fit(jf, jt);

  if (!curve.has_lateral) {
    R.notes.push_back("no lateral strain: crack initiation and crack damage are not defined");
    return R;
  }
  // 4. Crack damage: maximum of the smoothed volumetric strain.
  std::size_t jcd = volumetric_maximum(rs, R.volumetric_reversal);
  R.crack_damage_stress = sig[jcd];
  R.crack_damage_strain = ea[jcd];
  R.notes.push_back(R.volumetric_reversal
                        ? "crack damage: volumetric strain (axial + 2 lateral) reverses at " + mpa(sig[jcd])
                        : "no volumetric reversal before the peak: crack damage set at the peak");

  // 5. Crack initiation: where the crack volumetric strain leaves its plateau (hinge fit).
  std::size_t jci = jcd;
  for (int iter = 0; iter < 4; ++iter) {
    const double k = (1.0 - 2.0 * R.nu_linear) / R.E_linear;
    std::vector<double> cv(N);
    // Unsmoothed: a moving average would start a departure up to h early; the hinge fit is the
    // smoothing here.
    for (std::size_t j = 0; j < N; ++j) cv[j] = ev[j] - k * sig[j];
    // cv = c0 + c2 s + c1 max(0, s - s_b)^p (s = sigma / peak), p in {1, 2}, c1 < 0 (dilatant),
    // least squares over [closure, crack damage]. The free slope c2 absorbs a small error of
    // E and nu (and the tail of closure), so the hinge marks the departure from linearity of the
    // crack volumetric strain; the hinge s_b with the smallest residual is crack initiation.
    const std::size_t best_j = dilatant_hinge(cv, sig, jf, jcd, peak);
    jci = best_j;
    // Refit E and nu below crack initiation when it lies inside the window.
    if (jci < jt && jci >= jf + 2 && sig[jci] - sig[jf] >= 0.05 * peak) {
      jt = jci;
      fit(jf, jt);
    } else {
      break;
    }
  }
  if (jci >= jcd)
    R.notes.push_back(
        "no dilatant departure of the crack volumetric strain found before crack "
        "damage: crack initiation set at crack damage");
  R.crack_initiation_stress = sig[jci];
  R.crack_initiation_strain = ea[jci];
  R.notes.push_back("E " + significant(R.E_linear / 1e9, 3) + " GPa, nu " + significant(R.nu_linear, 3) +
                    " fitted over " + mpa(R.fit_from_stress) + " - " + mpa(R.fit_to_stress) +
                    "; crack initiation (crack volumetric strain leaves its plateau) at " +
                    mpa(R.crack_initiation_stress));
  return R;
}

// ---------------------------------------------------------------------------------------------
// The error metric and the residual
// ---------------------------------------------------------------------------------------------

CurveError curve_error(const MeasuredCurve& measured, const MeasuredCurve& simulated) {
  CurveError e;
  const MeasuredCurve bm = loading_branch(measured), bs = loading_branch(simulated);
  if (bm.size() == 0 || bs.size() == 0) {
    e.notes.push_back("an empty curve: no error");
    return e;
  }
  e.has_lateral = measured.has_lateral && simulated.has_lateral;
  e.measured_peak = bm.stress_Pa.back();
  e.simulated_peak = bs.stress_Pa.back();
  e.measured_peak_strain = bm.axial_strain.back();
  e.peak_error_pct = 100.0 * (e.simulated_peak - e.measured_peak) / e.measured_peak;
  e.peak_is_lower_bound = unloaded_without_failure(measured);
  if (e.peak_is_lower_bound) {
    e.peak_error_pct = std::min(0.0, e.peak_error_pct);
    e.notes.push_back(
        "the measured record unloads without failing: its maximum is a lower bound on "
        "the strength, and the peak error counts only a simulated peak below it");
  }
  const double ep = e.measured_peak_strain;
  double sa = 0, sl = 0;
  for (int k = 0; k < 40; ++k) {
    const double lev = e.measured_peak * (0.05 + 0.90 * k / 39.0);
    if (lev > e.simulated_peak || lev < bs.stress_Pa.front() || lev < bm.stress_Pa.front()) {
      ++e.levels_skipped;
      continue;
    }
    const double ra =
        interpolate(bs.stress_Pa, bs.axial_strain, lev) - interpolate(bm.stress_Pa, bm.axial_strain, lev);
    const double rl = e.has_lateral ? interpolate(bs.stress_Pa, bs.lateral_strain, lev) -
                                          interpolate(bm.stress_Pa, bm.lateral_strain, lev)
                                    : 0.0;
    e.levels.push_back(lev);
    e.axial_residual.push_back(ra);
    e.lateral_residual.push_back(rl);
    sa += ra * ra;
    sl += rl * rl;
  }
  const double n = static_cast<double>(e.levels.size());
  if (n > 0 && ep != 0.0) {
    e.axial_rms_pct = 100.0 * std::sqrt(sa / n) / std::abs(ep);
    e.lateral_rms_pct = 100.0 * std::sqrt(sl / n) / std::abs(ep);
  }
  e.error_pct =
      e.has_lateral
          ? std::sqrt(0.5 * (e.axial_rms_pct * e.axial_rms_pct + e.lateral_rms_pct * e.lateral_rms_pct))
          : e.axial_rms_pct;
  if (!e.has_lateral)
    e.notes.push_back("no lateral strain in the " +
                      std::string(measured.has_lateral ? "simulated" : "measured") +
                      " curve: the error is the axial term alone");
  if (e.levels_skipped > 0)
    e.notes.push_back(std::to_string(e.levels_skipped) +
                      " of 40 stress levels lie outside a pre-peak branch (above the simulated "
                      "peak or below a curve's first stress) and are left out");

  // After the peak: stress misfit at axial-strain offsets beyond each curve's peak strain.
  const MeasuredCurve pm = post_peak_branch(measured), ps = post_peak_branch(simulated);
  if (pm.size() > 1 && ps.size() > 1) {
    const double dm = pm.axial_strain.back() - pm.axial_strain.front();
    const double ds = ps.axial_strain.back() - ps.axial_strain.front();
    const double d = std::min(dm, ds);
    double s2 = 0;
    for (int k = 1; k <= 10; ++k) {
      const double off = d * k / 10.0;
      const double r = interpolate(ps.axial_strain, ps.stress_Pa, ps.axial_strain.front() + off) -
                       interpolate(pm.axial_strain, pm.stress_Pa, pm.axial_strain.front() + off);
      e.post_peak_offsets.push_back(off);
      e.post_peak_stress_residual.push_back(r);
      s2 += r * r;
    }
    e.post_peak_rms_pct = 100.0 * std::sqrt(s2 / 10.0) / e.measured_peak;
    e.has_post_peak = true;
  } else {
    e.notes.push_back(std::string("no post-peak comparison: the ") +
                      (pm.size() > 1 ? "simulated" : "measured") + " curve has no post-peak branch");
  }
  return e;
}

CurveError curve_error(const MeasuredCurve& measured, const std::vector<Sample>& simulated) {
  return curve_error(measured, from_samples(simulated));
}

// ---------------------------------------------------------------------------------------------
// Key-value targets
// ---------------------------------------------------------------------------------------------

TargetError target_error(const KeyTargets& t, const std::vector<Sample>& simulated) {
  TargetError out;
  const Metrics m = analyze(simulated);
  const MartinRegions R = martin_regions(from_samples(simulated));
  const struct {
    const char* key;
    double target, sim;
  } rows[] = {
      {"peak_strength", t.peak_stress, m.peak_stress},
      {"crack_initiation", t.crack_initiation_stress, m.crack_initiation},
      {"crack_damage", t.crack_damage_stress, m.crack_damage},
      {"youngs_modulus", t.youngs_modulus, m.youngs_modulus},
      {"closure_strain", t.closure_strain, R.closure_strain},
      {"peak_strain", t.peak_strain, m.peak_strain},
      {"poisson_ratio", t.poisson_ratio, m.poisson_ratio},
  };
  double sum = 0;
  for (const auto& r : rows) {
    if (!std::isfinite(r.target)) continue;
    TargetTerm term;
    term.key = r.key;
    term.target = r.target;
    term.simulated = r.sim;
    term.relative_error_pct =
        r.target != 0.0 ? 100.0 * (r.sim - r.target) / std::abs(r.target) : 100.0 * (r.sim - r.target);
    sum += std::abs(term.relative_error_pct);
    out.terms.push_back(term);
  }
  if (!out.terms.empty()) out.mean_relative_error_pct = sum / static_cast<double>(out.terms.size());
  return out;
}

}  // namespace bpm2d
