#include "lab/loop_fit.h"

#include <algorithm>

namespace bpm2d {

CurveFeatures curve_features(const MeasuredCurve& c, double lo_f, double hi_f) {
  const MeasuredCurve b = loading_branch(c);
  CurveFeatures f;
  if (b.size() < 3) return f;
  f.peak = b.stress_Pa.back();
  const int n = 24;
  double sx = 0, sy = 0, sxx = 0, sxy = 0, ax = 0, al = 0, aa = 0, alat = 0;
  for (int k = 0; k < n; ++k) {
    const double s = f.peak * (lo_f + (hi_f - lo_f) * k / (n - 1.0));
    const double e = interpolate(b.stress_Pa, b.axial_strain, s);
    const double l = interpolate(b.stress_Pa, b.lateral_strain, s);
    sx += s;
    sy += e;
    sxx += s * s;
    sxy += s * e;
    ax += e;
    al += l;
    aa += e * e;
    alat += e * l;
  }
  if (b.has_lateral) {
    const double d = n * aa - ax * ax;
    if (d > 0) f.nu = -(n * alat - ax * al) / d;
    const double e10 = interpolate(b.stress_Pa, b.axial_strain, 0.1 * f.peak);
    if (e10 > 0) f.nu_low = -interpolate(b.stress_Pa, b.lateral_strain, 0.1 * f.peak) / e10;
  }
  const double den = n * sxx - sx * sx;
  if (den <= 0) return f;
  const double slope = (n * sxy - sx * sy) / den;
  if (slope <= 0) return f;
  f.E = 1.0 / slope;
  f.eps0 = (sy - slope * sx) / n;
  const double s90 = 0.9 * f.peak;
  f.nonlin = interpolate(b.stress_Pa, b.axial_strain, s90) / (f.eps0 + s90 * slope);
  f.closure = martin_regions(c).closure_strain;
  return f;
}

LoopData loop_data(const MeasuredCurve& measured) {
  LoopData d;
  d.curve_mode = true;
  d.measured = measured;
  d.regions = martin_regions(d.measured);
  const MartinRegions& R = d.regions;
  if (R.fit_to_stress > R.fit_from_stress && R.peak_stress > 0) {
    d.lo_f = R.fit_from_stress / R.peak_stress;
    d.hi_f = R.fit_to_stress / R.peak_stress;
  }
  d.meas = curve_features(d.measured, d.lo_f, d.hi_f);
  d.meas.closure = R.closure_strain;
  d.unfailed = unloaded_without_failure(d.measured);
  if (d.unfailed) {
    // A record that unloads without failing gives a lower bound on the strength, not the
    // strength. Crack damage (the volumetric reversal; at the maximum when there is none) is at
    // most 85 % of the peak strength (Bieniawski, the paper's section 4.2: 70-85 %), so the
    // model is given the least strength that allows: max(maximum, crack damage / 0.85). The
    // simulated curves' feature window (fractions of their own peak) is scaled to the same
    // stresses as the data's.
    const double cd = std::isfinite(R.crack_damage_stress) ? R.crack_damage_stress : R.peak_stress;
    d.meas.peak = std::max(R.peak_stress, cd / kCrackDamageMaxOverPeak);
    d.lo_f *= R.peak_stress / d.meas.peak;
    d.hi_f *= R.peak_stress / d.meas.peak;
  }
  return d;
}

LoopData loop_data(const KeyTargets& targets) {
  LoopData d;
  d.curve_mode = false;
  d.targets = targets;
  d.meas.peak = targets.peak_stress;
  d.meas.closure = targets.closure_strain;
  d.meas.E = targets.youngs_modulus;
  return d;
}

LoopEval score_evaluation(const LoopData& data, const std::string& label, const Overrides& set,
                          std::vector<std::vector<Sample>> series) {
  LoopEval ev;
  ev.label = label;
  ev.set = set;
  ev.series = std::move(series);
  std::vector<double> err, perr, E, eps0, peak, clo, nl, nu, nu_low;
  for (const auto& ser : ev.series) {
    if (data.curve_mode) {
      ev.curve.push_back(curve_error(data.measured, ser));
      err.push_back(ev.curve.back().error_pct);
      perr.push_back(ev.curve.back().peak_error_pct);
    } else {
      ev.target.push_back(target_error(data.targets, ser));
      err.push_back(ev.target.back().mean_relative_error_pct);
      double pe = kNaN;
      for (const auto& t : ev.target.back().terms)
        if (t.key == "peak_strength") pe = t.relative_error_pct;
      perr.push_back(pe);
    }
    const CurveFeatures f = curve_features(from_samples(ser), data.lo_f, data.hi_f);
    E.push_back(f.E);
    eps0.push_back(f.eps0);
    peak.push_back(f.peak);
    clo.push_back(f.closure);
    nl.push_back(f.nonlin);
    nu.push_back(f.nu);
    nu_low.push_back(f.nu_low);
  }
  ev.error = mean_of(err);
  ev.scatter = std_of(err);
  ev.peak_error = mean_of(perr);
  ev.feat = {mean_of(E),  mean_of(eps0), mean_of(peak),  mean_of(clo),
             mean_of(nl), mean_of(nu),   mean_of(nu_low)};
  return ev;
}

bool better(const LoopEval& a, const LoopEval& b) {
  const auto ok = [](const LoopEval& e) {
    return !std::isfinite(e.peak_error) || std::fabs(e.peak_error) <= 5.0;
  };
  if (ok(a) != ok(b)) return ok(a);
  if (ok(a)) return a.error < b.error;
  return a.error + std::fabs(a.peak_error) < b.error + std::fabs(b.peak_error);
}

std::vector<std::string> material_sections(const Experiment& s) {
  std::vector<std::string> m = {"material"};
  if (s.clumps.content > 0.0) m.push_back("clump_material");
  if (s.joints.enabled) m.push_back("joint_material");
  return m;
}

Overrides overrides_of(const FitKeys& k, const FitState& st) {
  Overrides o;
  for (const auto& key : k.modulus) o.emplace_back(key, k.base.at(key) * st.e_scale);
  for (const auto& key : k.strength) o.emplace_back(key, k.base.at(key) * st.s_scale);
  o.emplace_back("flaws.open_fraction", st.open_fraction);
  o.emplace_back("flaws.aperture_max_um", st.aperture * 1e6);
  o.emplace_back("flaws.normal_deg", st.normal_deg);
  o.emplace_back("flaws.concentration", st.concentration);
  o.emplace_back("flaws.bridged_normal_ratio", st.bridged);
  o.emplace_back("flaws.conjugate", st.conjugate ? 1.0 : 0.0);
  o.emplace_back("flaws.damage_fraction", st.damage);
  return o;
}

double mean_of(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}
double std_of(const std::vector<double>& v) {
  if (v.size() < 2) return 0.0;
  const double m = mean_of(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

}  // namespace bpm2d
