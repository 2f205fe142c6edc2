#include "lab/loop_control.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "lab/format.h"

namespace bpm2d {

LoopEval polish_before(const LoopData& data, FitKeys& keys, int iterations, LoopRunner& runner) {
  LoopEval before = runner.evaluate(overrides_of(keys, FitState{}), "before 1");
  FitState st, best_st;
  LoopEval ev = before;
  for (int it = 1; it < iterations; ++it) {
    const double damp = it == 1 ? 1.0 : 0.6;
    if (std::isfinite(data.meas.E) && ev.feat.E > 0)
      st.e_scale *= std::clamp(data.meas.E / ev.feat.E, 0.5, 2.0);
    if (data.meas.peak > 0 && ev.feat.peak > 0)
      st.s_scale *= std::clamp(std::pow(data.meas.peak / ev.feat.peak, damp), 0.5, 2.0);
    ev = runner.evaluate(overrides_of(keys, st), "before " + std::to_string(it + 1));
    if (better(ev, before)) {
      before = ev;
      best_st = st;
    }
  }
  for (const auto& k : keys.modulus) keys.base[k] *= best_st.e_scale;
  for (const auto& k : keys.strength) keys.base[k] *= best_st.s_scale;
  return before;
}

namespace {

/// The candidate effects the particle model can add, by the diagnosis' names.
std::string addable_effect(const std::string& candidate) {
  if (candidate == "initial_crack_closure") return "initial_crack_closure";
  if (candidate == "pre_existing_random_damage" || candidate == "crack_growth_before_peak")
    return "pre_existing_random_damage";
  return "";
}

/// Key-value targets: the residual is the set of relative errors; each effect's signature is the
/// sign pattern it implies.
ResidualTrace diagnose_targets(const TargetError& te) {
  ResidualTrace d;
  const TargetTerm* worst = nullptr;
  double clo = 0, ci = 0, cd = 0, peak = 0;
  for (const auto& t : te.terms) {
    if (!worst || std::fabs(t.relative_error_pct) > std::fabs(worst->relative_error_pct)) worst = &t;
    if (t.key == "closure_strain") clo = t.relative_error_pct;
    if (t.key == "crack_initiation") ci = t.relative_error_pct;
    if (t.key == "crack_damage") cd = t.relative_error_pct;
    if (t.key == "peak_strength") peak = t.relative_error_pct;
  }
  static const std::map<std::string, std::string> region = {
      {"closure_strain", "closure (region I)"},
      {"youngs_modulus", "linear elastic (region II)"},
      {"poisson_ratio", "linear elastic (region II)"},
      {"crack_initiation", "crack initiation (II to III)"},
      {"crack_damage", "crack damage (III to IV)"},
      {"peak_strength", "peak strength"},
      {"peak_strain", "peak strain"}};
  d.region = worst ? region.at(worst->key) : "none";
  d.component = worst ? worst->key : "none";
  char buf[256];
  std::snprintf(buf, sizeof buf, "largest relative error: %s %+.1f %%", worst ? worst->key.c_str() : "-",
                worst ? worst->relative_error_pct : 0.0);
  d.shape = buf;
  const auto clip = [](double x) { return std::clamp(x, 0.0, 1.0); };
  d.ranking.push_back({"initial_crack_closure", clip(-clo / 100.0),
                       "the model's closure strain is " + std::to_string(clo) + " % off (short counts)"});
  d.ranking.push_back({"pre_existing_random_damage", 0.5 * clip((ci + cd) / 200.0),
                       "crack initiation and damage in the model late (both positive count)"});
  d.ranking.push_back({"loading_rate", 0.5 * clip(peak / 20.0), "model peak high with the rest matched"});
  std::stable_sort(d.ranking.begin(), d.ranking.end(),
                   [](const Candidate& a, const Candidate& b) { return a.score > b.score; });
  return d;
}

}  // namespace

ResidualTrace trace_residual(const LoopData& data, const LoopEval& before) {
  if (!data.curve_mode) return diagnose_targets(before.target.front());
  ResidualTrace t;
  t.decomposition = diagnose(data.measured, data.regions, before.curve.front());
  t.has_decomposition = true;
  t.region = t.decomposition.region;
  t.component = t.decomposition.component;
  t.shape = t.decomposition.shape;
  t.ranking = t.decomposition.ranking;
  return t;
}

namespace {

/// One effect fitted over the settings' iterations: the best evaluation, the effect's form.
struct EffectFit {
  LoopEval best;
  bool have = false;  ///< false: the budget allowed no evaluation
  bool bridged = false;
  std::string form;
};

/// An effect's first fit state and its form.
struct FitStart {
  FitState st;
  bool bridged = false;
  double max_open = 0.4;  ///< bound of the open fraction
  std::string form;
};

FitStart start_fit(const LoopData& data, const LoopEval& before, const std::string& eff,
                   const EffectSearchSettings& settings) {
  FitStart start;
  FitState& st = start.st;
  // A specimen that first narrows under load (negative apparent Poisson's ratio at low stress)
  // has closing cracks stiff in shear and compliant in normal: bridged cracks, in two conjugate
  // sets at +-45 deg where such closure narrows the specimen most. Unbridged cracks only widen it.
  const bool bridged = start.bridged =
      eff == "initial_crack_closure" && std::isfinite(data.meas.nu_low) && data.meas.nu_low < 0.0;
  const double max_open = start.max_open = bridged ? 0.7 : 0.4;  // bridged cracks keep their bonds
  std::string& form = start.form;
  if (eff == "initial_crack_closure") {
    const double clo = std::clamp(finite_or(data.meas.closure, 1e-3), 2e-5, 1e-2);
    st.aperture =
        clo * 2.0 * settings.mean_radius / 0.45;  // closure strain ~ 0.45 a / (2 R) (measured, below)
    st.concentration = 4.0;
  }
  if (eff == "initial_crack_closure" && bridged) {
    st.bridged = kBridgedNormalRatio;
    st.conjugate = true;
    st.normal_deg = 45.0;
    st.open_fraction = 0.3;
    form = "bridged cracks in conjugate sets (normal stiffness x " +
           format_number("%.2g", kBridgedNormalRatio) +
           "): the measured specimen narrows at first, apparent Poisson's ratio " +
           format_number("%.3f", data.meas.nu_low) + " at 10 % of its peak";
  } else if (eff == "initial_crack_closure") {
    form = "open, unbonded cracks";
    // Cracks perpendicular to the load close first (Martin's region I), so the open cracks start
    // concentrated about the loading axis; with joint planes, along the foliation (normals
    // perpendicular to the planes). The concentration is then steered by Poisson's ratio: an
    // isotropic set widens the specimen as it closes, an aligned one hardly.
    st.normal_deg = settings.joints ? settings.joint_dip_deg : 0.0;
    st.open_fraction = 0.15;
  } else {
    st.damage = 0.1;
  }
  const double d2 = 2.0 * settings.mean_radius;
  const double want_eps0 = data.meas.eps0 - before.feat.eps0;
  if (eff == "initial_crack_closure" && data.curve_mode && want_eps0 > 0)
    st.open_fraction = std::clamp(want_eps0 * d2 / (0.55 * st.aperture), 0.02, max_open);
  if (!bridged) {  // First guess of the scales: bonds lost to flaws soften and weaken the
                   // specimen, about E ~ exp(-1.6 p) and peak ~ exp(-4 p) (measured on the
                   // biotite specimens). Bridged cracks lose no bond: the scales start at 1.
    const double p0 = eff == "initial_crack_closure" ? st.open_fraction : st.damage;
    if (std::isfinite(data.meas.E)) st.e_scale = std::exp(1.6 * p0);
    if (data.meas.peak > 0) st.s_scale = std::exp(4.0 * p0);
  }
  return start;
}

// The update is a small model fitted through the runs so far (least squares through the
// origin, pooled): with p the effect's fraction (open or damaged) and a the aperture,
//   log(E / (e_scale E_before)) = alpha_E p,  log(peak / (s_scale peak_before)) = alpha_P p,
//   eps0 - eps0_before = c p a,  closure strain = k a,  nonlinearity - before = beta p.
// Each step solves it for the data's values; moves are limited to a factor of 2.
struct Through {
  double sxx = 0, sxy = 0;
  void add(double x, double y) {
    if (std::isfinite(x) && std::isfinite(y)) {
      sxx += x * x;
      sxy += x * y;
    }
  }
  double slope(double prior) const { return sxx > 0 ? sxy / sxx : prior; }
};

/// The fit's model of the runs so far and its step to the next state.
struct FitModel {
  const LoopData& data;
  const CurveFeatures& fb;  ///< before's features
  bool closure, bridged;
  double max_open, d2;
  Through fit_aE, fit_aP, fit_c, fit_k, fit_b;
  double a_lo = 0.0, a_hi = 1.0, prev_a = 0.0, prev_closure = 0.0;  // aperture bracket, m

  FitModel(const LoopData& d, const CurveFeatures& before, bool closure_effect, const FitStart& start,
           double mean_radius)
      : data(d),
        fb(before),
        closure(closure_effect),
        bridged(start.bridged),
        max_open(start.max_open),
        d2(2.0 * mean_radius) {}

  static double limit(double next, double prev, double lo, double hi) {
    return std::clamp(std::clamp(next, 0.5 * prev, 2.0 * prev), lo, hi);
  }

  /// Closure: the aperture from the closure strain, the open fraction from the intercept, the
  /// concentration from Poisson's ratio.
  void closure_step(FitState& st, const CurveFeatures& f, double p) {
    const double want_eps0 = data.meas.eps0 - fb.eps0;
    fit_c.add(p * st.aperture, f.eps0 - fb.eps0);
    fit_k.add(st.aperture, f.closure);
    // The aperture is bracketed: a run whose closure falls short raises the lower end, one past
    // the data's (or one whose closure fell although the aperture grew: its cracks no longer
    // close before the peak, and Martin's closure end moves back to the start) the upper end.
    const bool fell = prev_a > 0 && st.aperture > prev_a && f.closure < prev_closure;
    if (f.closure < data.meas.closure && !fell)
      a_lo = std::max(a_lo, st.aperture);
    else
      a_hi = std::min(a_hi, st.aperture);
    prev_a = st.aperture;
    prev_closure = f.closure;
    const double k = fit_k.slope(0.45 / d2);
    double next = k > 0 && data.meas.closure > 0 ? data.meas.closure / k : st.aperture;
    if (a_lo > 0 && a_hi < 1.0)
      next = std::sqrt(a_lo * a_hi);
    else if (next <= a_lo)
      next = 1.5 * a_lo;
    else if (next >= a_hi)
      next = a_hi / 1.5;
    if (data.meas.closure > 0) st.aperture = limit(next, st.aperture, 1e-9, 1e-3);
    const double c = fit_c.slope(0.55 / d2);
    if (data.curve_mode && c > 0 && want_eps0 > 0)
      st.open_fraction = limit(want_eps0 / (c * st.aperture), st.open_fraction, 0.01, max_open);
    // Bridged: the concentration at +-45 deg narrows the specimen at low stress, so it is
    // steered by the low-stress Poisson's ratio; otherwise by the linear window's.
    const double nu_m = bridged ? data.meas.nu_low : data.meas.nu, nu_s = bridged ? f.nu_low : f.nu;
    if (std::isfinite(nu_m) && std::isfinite(nu_s))
      st.concentration = std::clamp(st.concentration + 20.0 * (nu_s - nu_m), 0.0, 16.0);
  }

  void damage_step(FitState& st, const CurveFeatures& f, double p) {
    const double want_nl = data.meas.nonlin - fb.nonlin;
    // Random damage shows most in the lateral strain: Poisson's ratio beyond what the
    // stiffness ratios gave; without lateral data, the axial non-linearity.
    const bool lat = std::isfinite(data.meas.nu) && std::isfinite(f.nu) && std::isfinite(fb.nu);
    fit_b.add(p, lat ? f.nu - fb.nu : f.nonlin - fb.nonlin);
    const double want = lat ? data.meas.nu - fb.nu : want_nl;
    const double b = fit_b.slope(0.0);
    if (b > 0 && want > 0)
      st.damage = limit(want / b, st.damage, 0.005, 0.6);
    else
      st.damage = std::min(0.6, st.damage * 1.5);
  }

  /// The next state after the run of iteration `it` gave `f`.
  void step(FitState& st, const CurveFeatures& f, int it) {
    const double p = closure ? st.open_fraction : st.damage;
    fit_aE.add(p, std::log(f.E / (st.e_scale * fb.E)));
    fit_aP.add(p, std::log(f.peak / (st.s_scale * fb.peak)));
    if (closure)
      closure_step(st, f, p);
    else
      damage_step(st, f, p);
    // Scales: a ratio step on the last run (E and peak follow the moduli and strengths in
    // proportion), corrected for the change of the effect's fraction by the pooled slopes.
    const double dp = (closure ? st.open_fraction : st.damage) - p;
    // After the first step the peak's ratio is damped (power 0.6): a small specimen's peak
    // scatters by several percent between evaluations, and a full step would chase it.
    const double lo = it == 0 ? 0.25 : 0.7, hi = it == 0 ? 4.0 : 1.4, damp = it == 0 ? 1.0 : 0.6;
    if (std::isfinite(data.meas.E) && f.E > 0)
      st.e_scale *= std::clamp(data.meas.E / f.E * std::exp(-fit_aE.slope(0.0) * dp), lo, hi);
    if (data.meas.peak > 0 && f.peak > 0)
      st.s_scale *=
          std::clamp(std::pow(data.meas.peak / f.peak, damp) * std::exp(-fit_aP.slope(0.0) * dp), lo, hi);
  }
};

EffectFit fit_effect(const LoopData& data, const FitKeys& keys, const LoopEval& before,
                     const std::string& eff, const EffectSearchSettings& settings, LoopRunner& runner) {
  FitStart start = start_fit(data, before, eff, settings);
  FitState& st = start.st;
  FitModel model(data, before.feat, eff == "initial_crack_closure", start, settings.mean_radius);
  LoopEval best{};
  bool have = false;
  for (int it = 0; it < settings.fit_iterations &&
                   runner.runs() + settings.seeds <= settings.max_runs + 4 * settings.seeds;
       ++it) {
    LoopEval ev = runner.evaluate(overrides_of(keys, st), eff + " " + std::to_string(it + 1));
    if (!have || better(ev, best)) {
      best = ev;
      have = true;
    }
    model.step(st, ev.feat, it);
  }
  return {best, have, start.bridged, start.form};
}

}  // namespace

EffectSearch search_effects(const LoopData& data, const FitKeys& keys, const LoopEval& before,
                            const ResidualTrace& trace, const EffectSearchSettings& settings,
                            LoopRunner& runner) {
  EffectSearch res;
  res.after = before;
  const double threshold_score = 0.1;
  std::vector<std::string> done_effects;
  for (const auto& cand : trace.ranking) {
    if (cand.score < threshold_score) break;
    const std::string eff = addable_effect(cand.effect);
    if (eff.empty()) {
      if (cand.effect != "none") res.not_in_model.push_back(cand.effect);
      continue;
    }
    if (std::find(done_effects.begin(), done_effects.end(), eff) != done_effects.end()) continue;
    done_effects.push_back(eff);
    const EffectFit fit = fit_effect(data, keys, before, eff, settings, runner);
    if (!fit.have) break;
    const LoopEval& best = fit.best;
    EffectTrial t;
    t.effect = eff;
    t.from_candidate = cand.effect;
    t.form = fit.form;
    t.error = best.error;
    t.scatter = best.scatter;
    t.peak_error = best.peak_error;
    t.gain = before.error - best.error;
    t.needed = std::max(std::max(before.scatter, best.scatter), 0.05 * before.error);
    t.accepted = t.gain > t.needed;
    // The parameters of the best evaluation, read back from its overrides.
    std::map<std::string, double> params;
    for (const auto& [k, v] : best.set) {
      if (eff == "initial_crack_closure" &&
          (k == "flaws.open_fraction" || k == "flaws.aperture_max_um" || k == "flaws.normal_deg" ||
           k == "flaws.concentration" || (fit.bridged && k == "flaws.bridged_normal_ratio")))
        params[k.substr(6)] = v;
      if (eff == "pre_existing_random_damage" && k == "flaws.damage_fraction") params[k.substr(6)] = v;
    }
    t.conjugate = fit.bridged;
    for (const auto& [k, v] : best.set)
      if (k == keys.modulus.front())
        params["moduli_scale"] = v / keys.base.at(k);
      else if (k == keys.strength.front())
        params["strengths_scale"] = v / keys.base.at(k);
    t.parameters.assign(params.begin(), params.end());
    res.tried.push_back(t);
    if (!t.accepted && (!res.have_rejected || best.error < res.best_rejected.error)) {
      res.best_rejected = best;
      res.have_rejected = true;
    }
    if (t.accepted && (res.effect_added == "none" || best.error < res.after.error)) {
      res.after = best;
      res.effect_added = eff;
      res.added = t;
      break;  // the best-ranked effect that works is the answer
    }
  }
  return res;
}

}  // namespace bpm2d
