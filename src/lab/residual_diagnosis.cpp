// The residual's diagnosis (lab/loop_analysis.h diagnose, loop_report): the residual between a
// measured and a simulated curve fitted with three shapes, the candidate effects ranked by how
// well their signatures fit it, its region and its shape in words.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "lab/format.h"
#include "lab/least_squares.h"
#include "lab/loop_analysis.h"

namespace bpm2d {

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

}  // namespace bpm2d
