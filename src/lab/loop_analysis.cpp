#include "lab/loop_analysis.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "lab/format.h"

namespace bpm2d {
namespace {

std::string mpa(double pa) { return significant(pa / 1e6, 3) + " MPa"; }

double clamp01(double x) { return std::isfinite(x) ? std::clamp(x, 0.0, 1.0) : 0.0; }

/// Least-squares slope and intercept of y on x over [a, b].
struct Line {
  double slope = 0.0, intercept = 0.0;
};
Line fit_line(const std::vector<double>& x, const std::vector<double>& y, std::size_t a, std::size_t b) {
  const double n = static_cast<double>(b - a + 1);
  double sx = 0, sy = 0;
  for (std::size_t i = a; i <= b; ++i) sx += x[i], sy += y[i];
  const double mx = sx / n, my = sy / n;
  double sxx = 0, sxy = 0;
  for (std::size_t i = a; i <= b; ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
  }
  Line l;
  l.slope = sxx > 0 ? sxy / sxx : 0.0;
  l.intercept = my - l.slope * mx;
  return l;
}

/// Sum of squared residuals of the least-squares fit of y on the given columns; coefficients out.
double lsq(const std::vector<std::vector<double>>& cols, const std::vector<double>& y,
           std::vector<double>* coef) {
  const Eigen::Index n = static_cast<Eigen::Index>(y.size());
  const Eigen::Index m = static_cast<Eigen::Index>(cols.size());
  Eigen::MatrixXd A(n, m);
  Eigen::VectorXd b(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    b(i) = y[i];
    for (Eigen::Index j = 0; j < m; ++j) A(i, j) = cols[j][i];
  }
  Eigen::VectorXd c = Eigen::VectorXd::Zero(m);
  if (m > 0) c = A.colPivHouseholderQr().solve(b);
  if (coef) coef->assign(c.data(), c.data() + m);
  return m > 0 ? (A * c - b).squaredNorm() : b.squaredNorm();
}

}  // namespace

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
  const double h = rs.h, eps = rs.eps;
  const std::vector<double>&sig = rs.sig, &ea = rs.ea, &el = rs.el, &ev = rs.ev, &Et = rs.Et;
  // 2. Closure end and axial-linear region.
  double Emax = 0.0;
  std::size_t jmax = 0;
  for (std::size_t j = 0; j < N; ++j) {
    const bool full = sig[j] - h >= lo - eps && sig[j] + h <= peak + eps;
    if (full && Et[j] > Emax) Emax = Et[j], jmax = j;
  }
  if (Emax <= 0.0)
    for (std::size_t j = 0; j < N; ++j)
      if (Et[j] > Emax) Emax = Et[j], jmax = j;
  std::size_t jcc = jmax;
  for (std::size_t j = 0; j <= jmax; ++j)
    if (Et[j] >= 0.9 * Emax) {
      jcc = j;
      break;
    }
  std::size_t jle = jmax;
  while (jle + 1 < N && Et[jle + 1] >= 0.9 * Emax) ++jle;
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
// The diagnosis
// ---------------------------------------------------------------------------------------------
//
// The residual (simulated minus measured strain, over the measured peak strain) is fitted on the
// normalised stress s with three shapes, each the signature of a family of effects:
//   L = s                      proportional to stress throughout: a uniform compliance difference
//   H = 1 - exp(-s / tau)      built up below the measured closure stress, a constant offset above
//   Q = ramp above CI, squared nonlinearity that grows from crack initiation to the peak
// For each shape: its partial R^2 (how much of what the other two leave it explains) times its
// share of the fitted residual's energy; a number in [0, 1]. The library of effects:
//   initial_crack_closure       axial H < 0: the measured curve has extra compliant axial strain at
//                               low stress that stops growing above closure (sim - meas negative at
//                               low stress, then a constant offset); weighted by the measured
//                               curve's own concave-up start (initial / maximum tangent modulus).
//   pre_existing_random_damage  axial L < 0: measured uniformly softer, the residual proportional
//   to
//                               stress throughout, no closure curvature; lateral L > 0 agrees
//                               (more lateral expansion measured), lateral L < 0 counts 0.7.
//   model_too_compliant         axial L > 0: the model uniformly softer than the rock (moduli low).
//   crack_growth_before_peak    Q in either component: the nonlinearity between crack initiation
//                               and peak differs (bond strengths, their scatter, joint planes);
//                               the generic explanation, so weighted 0.8: a specific signature
//                               that also fits (friction: Q plus the peak) ranks above it.
//   platen_end_friction         the measured peak higher than the frictionless model (peak error
//                               < 0, full at -10 %) and measured lateral expansion smaller near
//                               peak (lateral Q < 0), half weight each.
//   loading_rate                the simulated peak higher (peak error > 0, full at +10 %) with the
//                               elastic part matching: x 1 / (1 + (error_pct / 5)^2).
//   none                        no significant residual: error_pct <= 1 % and |peak error| <= 2 %.
// The strain-shape candidates are weighted by their component's share of the squared error, and
// by min(1, error_pct / 2); when nothing is significant every candidate but none is scaled by half
// the significance ratio, so none ranks first.

namespace {

/// The residual's stress levels (over the measured peak), its axial and lateral parts (over the
/// measured peak strain), and the three shapes it is fitted with: linear, closure-shaped
/// (saturating below the closure stress) and quadratic above crack initiation.
struct ResidualBasis {
  std::size_t n = 0;
  std::vector<double> s, ra, rl;
  std::vector<std::vector<double>> B;
  double s_cc = 0.0, s_ci = 0.5;
};

ResidualBasis residual_basis(const MartinRegions& R, const CurveError& e) {
  ResidualBasis b;
  const double peak = e.measured_peak, ep = e.measured_peak_strain;
  const std::size_t n = b.n = e.levels.size();
  b.s.resize(n);
  b.ra.resize(n);
  b.rl.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    b.s[k] = e.levels[k] / peak;
    b.ra[k] = e.axial_residual[k] / ep;
    b.rl[k] = e.lateral_residual[k] / ep;
  }
  b.s_cc = std::clamp(R.closure_stress / peak, 0.0, 1.0);
  const double tau = std::max(b.s_cc, 0.05) / 3.0;
  double s_ci = std::isfinite(R.crack_initiation_stress) ? R.crack_initiation_stress / peak
                                                         : R.linear_end_stress / peak;
  b.s_ci = std::isfinite(s_ci) ? std::clamp(s_ci, 0.1, 0.9) : 0.5;
  b.B.assign(3, std::vector<double>(n));
  for (std::size_t k = 0; k < n; ++k) {
    b.B[0][k] = b.s[k];
    b.B[1][k] = 1.0 - std::exp(-b.s[k] / tau);
    const double q = std::max(0.0, (b.s[k] - b.s_ci) / (1.0 - b.s_ci));
    b.B[2][k] = q * q;
  }
  return b;
}

/// A residual part fitted with the basis: each shape's coefficient and its term (partial R^2 times
/// its share of the fitted energy).
struct Terms {
  double c[3] = {0, 0, 0};
  double term[3] = {0, 0, 0};
};

Terms decompose(const ResidualBasis& b, const std::vector<double>& y) {
  Terms t;
  std::vector<double> c;
  const double floor = 1e-12 * static_cast<double>(b.n);
  const double sse = lsq(b.B, y, &c);
  double energy[3], total = 0;
  for (int j = 0; j < 3; ++j) {
    t.c[j] = c[j];
    energy[j] = 0;
    for (std::size_t k = 0; k < b.n; ++k) energy[j] += c[j] * b.B[j][k] * c[j] * b.B[j][k];
    total += energy[j];
  }
  for (int j = 0; j < 3; ++j) {
    std::vector<std::vector<double>> others;
    for (int i = 0; i < 3; ++i)
      if (i != j) others.push_back(b.B[i]);
    const double sse_wo = lsq(others, y, nullptr);
    const double partial = clamp01((sse_wo - sse) / (sse_wo + floor));
    t.term[j] = total > floor ? partial * energy[j] / total : 0.0;
  }
  return t;
}

std::string pct(double x) { return significant(100.0 * x, 3) + " %"; }

/// Each candidate effect scored by how well its signature fits the residual (unsorted).
std::vector<Candidate> score_candidates(const MartinRegions& R, const CurveError& e, const ResidualBasis& b,
                                        const Terms& A, const Terms& Lt) {
  const double peak = e.measured_peak, s_ci = b.s_ci;
  const double a2 = e.axial_rms_pct * e.axial_rms_pct;
  const double l2 = e.has_lateral ? e.lateral_rms_pct * e.lateral_rms_pct : 0.0;
  const double wa = a2 + l2 > 0 ? a2 / (a2 + l2) : 1.0, wl = 1.0 - wa;
  const double pre = std::min(1.0, e.error_pct / 2.0);
  const double concavity = R.max_modulus > 0 ? clamp01((1.0 - R.initial_modulus / R.max_modulus) / 0.5) : 0.0;
  const double pk_neg = clamp01(-e.peak_error_pct / 10.0), pk_pos = clamp01(e.peak_error_pct / 10.0);
  std::vector<Candidate> c;
  {
    const double sc = A.term[1] * (A.c[1] < 0 ? 1.0 : 0.0) * (0.5 + 0.5 * concavity) * wa * pre;
    c.push_back({"initial_crack_closure", sc,
                 "axial residual closure-shaped (term " + significant(A.term[1], 2) + ", offset " +
                     pct(A.c[1]) + " of peak strain" + (A.c[1] < 0 ? "" : ", wrong sign") +
                     "); measured tangent modulus " + significant(R.initial_modulus / 1e9, 3) + " -> " +
                     significant(R.max_modulus / 1e9, 3) + " GPa, closure to " + mpa(R.closure_stress)});
  }
  {
    const double lat = e.has_lateral ? (Lt.c[0] > 0 ? 1.0 : 0.7) : 1.0;
    const double sc = A.term[0] * (A.c[0] < 0 ? 1.0 : 0.0) * lat * wa * pre;
    c.push_back({"pre_existing_random_damage", sc,
                 "axial residual proportional to stress (term " + significant(A.term[0], 2) + ", " +
                     pct(A.c[0]) + " of peak strain at peak" +
                     (A.c[0] < 0 ? ": measured uniformly softer" : ": wrong sign") + ")"});
    const double sc2 = A.term[0] * (A.c[0] > 0 ? 1.0 : 0.0) * wa * pre;
    c.push_back({"model_too_compliant", sc2,
                 "axial residual proportional to stress (term " + significant(A.term[0], 2) + ", " +
                     pct(A.c[0]) + " of peak strain at peak" +
                     (A.c[0] > 0 ? ": the model uniformly softer" : ": wrong sign") + ")"});
  }
  {
    const double sc = 0.8 * std::max(A.term[2] * wa, Lt.term[2] * wl) * pre;
    c.push_back({"crack_growth_before_peak", sc,
                 "residual growing above crack initiation " + mpa(s_ci * peak) + " (axial term " +
                     significant(A.term[2], 2) + ", lateral term " + significant(Lt.term[2], 2) + ")"});
  }
  {
    const double lat = e.has_lateral ? Lt.term[2] * (Lt.c[2] < 0 ? 1.0 : 0.0) : 0.0;
    const double sc = 0.5 * pk_neg + 0.5 * lat;
    c.push_back({"platen_end_friction", sc,
                 "peak error " + significant(e.peak_error_pct, 3) + " % (measured stronger counts)" +
                     (e.has_lateral ? ", lateral near-peak term " + significant(lat, 2) +
                                          " (measured expansion smaller near peak counts)"
                                    : ", no lateral strain")});
  }
  {
    const double sc = pk_pos / (1.0 + (e.error_pct / 5.0) * (e.error_pct / 5.0));
    c.push_back({"loading_rate", sc,
                 "simulated peak " + significant(e.peak_error_pct, 3) +
                     " % against a pre-peak strain error of " + significant(e.error_pct, 3) +
                     " % (higher peak, elastic part unchanged counts)"});
  }
  return c;
}

/// The region where the main component's residual changes most (total variation from 0 at zero
/// stress, each interval in the region of its midpoint stress, by the measured curve's Martin
/// boundaries); `lateral_main` says which component that is.
std::string residual_region(const MartinRegions& R, const CurveError& e, const ResidualBasis& b,
                            bool lateral_main) {
  const double peak = e.measured_peak, s_cc = b.s_cc;
  const std::vector<double>& r = lateral_main ? b.rl : b.ra;
  const std::vector<double>& s = b.s;
  const std::size_t n = b.n;
  const bool has_ci = std::isfinite(R.crack_initiation_stress);
  const char* names[4] = {"closure", "linear elastic", has_ci ? "stable crack growth" : "crack growth",
                          "unstable crack growth"};
  const double bounds[3] = {s_cc, has_ci ? R.crack_initiation_stress / peak : R.linear_end_stress / peak,
                            has_ci ? R.crack_damage_stress / peak : 2.0};
  double tv[4] = {0, 0, 0, 0};
  double prev_s = 0.0, prev_r = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const double mid = 0.5 * (prev_s + s[k]);
    int reg = 0;
    while (reg < 3 && mid >= bounds[reg]) ++reg;
    tv[reg] += std::abs(r[k] - prev_r);
    prev_s = s[k];
    prev_r = r[k];
  }
  const int reg = static_cast<int>(std::max_element(tv, tv + 4) - tv);
  return names[reg];
}

/// The dominant term of the main component, in words, and the residual at three levels.
std::string residual_shape(const MartinRegions& R, const CurveError& e, const ResidualBasis& b,
                           const Terms& A, const Terms& Lt, bool lateral_main) {
  const double peak = e.measured_peak, s_ci = b.s_ci;
  const std::vector<double>& r = lateral_main ? b.rl : b.ra;
  const std::vector<double>& s = b.s;
  const std::size_t n = b.n;
  const auto& B = b.B;
  const Terms& T = lateral_main ? Lt : A;
  int dom = 0;
  double best = -1;
  for (int j = 0; j < 3; ++j) {
    double en = 0;
    for (std::size_t k = 0; k < n; ++k) en += T.c[j] * B[j][k] * T.c[j] * B[j][k];
    if (en > best) best = en, dom = j;
  }
  std::ostringstream o;
  const std::string comp = lateral_main ? "lateral" : "axial";
  const double cj = T.c[dom];
  // Words for "simulated minus measured" of each sign, per component (lateral expansion negative).
  const std::string less = lateral_main ? "lateral expansion too large" : "axial strain too small";
  const std::string more = lateral_main ? "lateral expansion too small" : "axial strain too large";
  if (dom == 1) {
    o << (cj < 0 ? less : more) << " at low stress: the difference builds up below about "
      << mpa(R.closure_stress) << " (" << (cj < 0 && !lateral_main ? "measured curve concave-up, " : "")
      << "closure-shaped) and stays a constant offset of " << pct(cj)
      << " of the peak strain above it, its slope vanishing there";
  } else if (dom == 0) {
    o << (cj < 0 ? less : more) << " in proportion to stress throughout (" << pct(cj)
      << " of the peak strain at peak), no closure curvature: uniformly "
      << (lateral_main ? (cj > 0 ? "too small a Poisson's ratio" : "too large a Poisson's ratio")
                       : (cj < 0 ? "too stiff" : "too soft"));
  } else {
    o << "small below " << mpa(s_ci * peak) << ", then " << (cj < 0 ? less : more)
      << " growing towards the peak (" << pct(cj) << " of the peak strain at peak): "
      << (cj < 0 ? (lateral_main ? "more" : "less") : (lateral_main ? "less" : "more"))
      << " nonlinearity before peak in the simulation";
  }
  o << ". Sim - meas " << comp << " at 10/50/90 % of peak: ";
  for (double f : {0.10, 0.50, 0.90}) {
    std::size_t k = 0;
    for (std::size_t i = 0; i < n; ++i)
      if (std::abs(s[i] - f) < std::abs(s[k] - f)) k = i;
    o << (f > 0.1 ? ", " : "") << pct(r[k]);
  }
  o << " of the peak strain. Peak " << (e.peak_error_pct >= 0 ? "+" : "") << significant(e.peak_error_pct, 3)
    << " %";
  if (e.has_post_peak)
    o << "; post-peak stress misfit " << significant(e.post_peak_rms_pct, 3) << " % of peak";
  o << ".";
  return o.str();
}

}  // namespace

ResidualDiagnosis diagnose(const MeasuredCurve& measured, const MartinRegions& R, const CurveError& e) {
  ResidualDiagnosis d;
  const double peak = e.measured_peak, ep = e.measured_peak_strain;
  const double sig_ratio = std::max(e.error_pct / 1.0, std::abs(e.peak_error_pct) / 2.0);
  d.significant = sig_ratio > 1.0;
  const std::size_t n = e.levels.size();
  if (n < 3 || peak <= 0 || ep == 0) {
    d.region = "none";
    d.component = "none";
    d.shape = "too few stress levels to judge the residual";
    d.ranking.push_back({"none", 1.0, "no residual could be formed"});
    return d;
  }
  const ResidualBasis b = residual_basis(R, e);
  const Terms A = decompose(b, b.ra);
  const Terms Lt = e.has_lateral ? decompose(b, b.rl) : Terms{};
  d.axial_L = A.c[0], d.axial_H = A.c[1], d.axial_Q = A.c[2];
  d.lateral_L = Lt.c[0], d.lateral_H = Lt.c[1], d.lateral_Q = Lt.c[2];

  std::vector<Candidate> c = score_candidates(R, e, b, A, Lt);
  if (d.significant) {
    c.push_back({"none", 0.0,
                 "the residual is significant (error " + significant(e.error_pct, 3) +
                     " % > 1 % or |peak error| " + significant(std::abs(e.peak_error_pct), 3) + " % > 2 %)"});
  } else {
    for (auto& x : c) x.score *= 0.5 * sig_ratio;
    c.push_back({"none", 1.0,
                 "no significant residual (error " + significant(e.error_pct, 3) +
                     " % <= 1 %, |peak error| " + significant(std::abs(e.peak_error_pct), 3) + " % <= 2 %)"});
  }
  std::stable_sort(c.begin(), c.end(),
                   [](const Candidate& x, const Candidate& y) { return x.score > y.score; });
  d.ranking = c;

  // Component and region: the component with the larger RMS, and where it changes most.
  if (!d.significant) {
    d.component = "none";
    d.region = "none";
    d.shape = "no significant residual: error " + significant(e.error_pct, 3) + " %, peak error " +
              significant(e.peak_error_pct, 3) + " %";
    return d;
  }
  if (e.error_pct <= 1.0) {
    d.component = "peak strength";
    d.region = "peak strength";
    d.shape = "the pre-peak strains match (error " + significant(e.error_pct, 3) +
              " %); the peak is off by " + significant(e.peak_error_pct, 3) + " %";
    return d;
  }
  const bool lateral_main = e.has_lateral && e.lateral_rms_pct > e.axial_rms_pct;
  const double ratio = lateral_main ? e.axial_rms_pct / e.lateral_rms_pct
                                    : (e.axial_rms_pct > 0 ? e.lateral_rms_pct / e.axial_rms_pct : 0);
  d.component = lateral_main ? "lateral" : "axial";
  if (e.has_lateral && ratio > 0.8) d.component = "axial and lateral";
  d.region = residual_region(R, e, b, lateral_main);
  d.shape = residual_shape(R, e, b, A, Lt, lateral_main);
  (void)measured;
  return d;
}

LoopReport loop_report(const MeasuredCurve& measured, const std::vector<Sample>& simulated) {
  LoopReport rep;
  rep.source = measured.source;
  rep.columns = measured.columns;
  rep.notes = measured.notes;
  rep.regions = martin_regions(measured);
  for (const auto& s : rep.regions.notes) rep.notes.push_back(s);
  rep.error = curve_error(measured, simulated);
  for (const auto& s : rep.error.notes) rep.notes.push_back(s);
  rep.error_before_pct = rep.error.error_pct;
  rep.peak_error_pct = rep.error.peak_error_pct;
  const ResidualDiagnosis d = diagnose(measured, rep.regions, rep.error);
  rep.residual_region = d.region;
  rep.residual_component = d.component;
  rep.residual_signature = d.shape;
  rep.ranking = d.ranking;
  return rep;
}

// ---------------------------------------------------------------------------------------------
// Key-value targets
// ---------------------------------------------------------------------------------------------

KeyTargets key_targets(const std::vector<KeyValue>& pairs, const std::string& source) {
  KeyTargets t;
  t.source = source;
  struct Unit {
    const char* suffix;
    double scale;
    const char* text;
  };
  static const Unit stress[] = {
      {"_mpa", 1e6, "MPa"}, {"_pa", 1.0, "Pa"}, {"_kpa", 1e3, "kPa"}, {"_gpa", 1e9, "GPa"}};
  static const Unit strain[] = {{"", 1.0, "fraction"},
                                {"_pct", 1e-2, "percent"},
                                {"_percent", 1e-2, "percent"},
                                {"_microstrain", 1e-6, "microstrain"}};
  static const Unit none[] = {{"", 1.0, "no unit"}};
  struct Key {
    const char* base;
    const Unit* units;
    int nu;
    double KeyTargets::*field;
    bool signed_ok;
  };
  static const Key keys[] = {
      {"peak_strength", stress, 4, &KeyTargets::peak_stress, false},
      {"crack_initiation", stress, 4, &KeyTargets::crack_initiation_stress, false},
      {"crack_damage", stress, 4, &KeyTargets::crack_damage_stress, false},
      {"youngs_modulus", stress, 4, &KeyTargets::youngs_modulus, false},
      {"closure_strain", strain, 4, &KeyTargets::closure_strain, false},
      {"peak_strain", strain, 4, &KeyTargets::peak_strain, false},
      {"poisson_ratio", none, 1, &KeyTargets::poisson_ratio, true},
  };
  auto where = [&](const KeyValue& kv) { return source + ":" + std::to_string(kv.line) + ": "; };
  for (const KeyValue& kv : pairs) {
    std::string k = kv.key;
    for (char& ch : k) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    const Key* found = nullptr;
    const Unit* unit = nullptr;
    for (const Key& key : keys) {
      if (k.rfind(key.base, 0) != 0) continue;
      const std::string rest = k.substr(std::string(key.base).size());
      for (int u = 0; u < key.nu; ++u)
        if (rest == key.units[u].suffix) found = &key, unit = &key.units[u];
      if (!found) {
        std::string known;
        for (int u = 0; u < key.nu; ++u)
          known += std::string(known.empty() ? "" : ", ") + key.base + key.units[u].suffix;
        throw std::runtime_error(where(kv) + "key '" + kv.key +
                                 "': " + (rest.empty() ? "needs a unit suffix" : "unknown unit suffix") +
                                 " (known: " + known + ")");
      }
      break;
    }
    if (!found)
      throw std::runtime_error(where(kv) + "unknown target key '" + kv.key +
                               "' (known: peak_strength_MPa, crack_initiation_MPa, "
                               "crack_damage_MPa, youngs_modulus_GPa, closure_strain_pct, "
                               "peak_strain_pct, poisson_ratio)");
    if (!std::isfinite(kv.value) || (!found->signed_ok && kv.value <= 0.0))
      throw std::runtime_error(where(kv) + "key '" + kv.key + "': " + significant(kv.value, 3) +
                               " must be a positive finite number");
    double& f = t.*(found->field);
    if (std::isfinite(f))
      throw std::runtime_error(where(kv) + "key '" + kv.key + "': " + found->base + " is given twice");
    f = kv.value * unit->scale;
    t.notes.push_back(kv.key + " = " + significant(kv.value, 6) + " (" + unit->text + ")");
  }
  if (t.notes.empty()) throw std::runtime_error(source + ": no target keys");
  return t;
}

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
