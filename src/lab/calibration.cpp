#include "lab/calibration.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace bpm2d {

const std::vector<std::string>& calibration_targets() {
  static const std::vector<std::string> targets = {"youngs_modulus_GPa", "poisson_ratio", "peak_strength_MPa",
                                                   "crack_initiation_over_peak"};
  return targets;
}

namespace {

bool within(const CalibrationPlan& plan, const std::map<std::string, double>& got, const std::string& k) {
  const auto t = plan.targets.find(k);
  if (t == plan.targets.end()) return true;
  const double tol = plan.tolerance.at(k);
  const bool relative = k == "youngs_modulus_GPa" || k == "peak_strength_MPa";
  const double err = relative ? std::fabs(got.at(k) / t->second - 1.0) : std::fabs(got.at(k) - t->second);
  return err <= tol;
}

/// The sequence's scales and what they set: moduli and stiffness ratios scale their start values,
/// strengths too, and each std is a fraction of its strength's mean.
struct Scales {
  const CalibrationPlan& plan;
  const std::map<std::string, double>& start;
  double e = 1.0, ratio = 1.0, strength = 1.0, std_fraction = 0.0;

  Overrides set(bool elastic, bool with_std) const {
    Overrides out;
    for (const auto& k : plan.modulus_keys) out.emplace_back(k, start.at(k) * e);
    for (const auto& k : plan.ratio_keys) out.emplace_back(k, start.at(k) * ratio);
    for (const auto& k : plan.strength_keys)
      out.emplace_back(k, start.at(k) * strength * (elastic ? 1000.0 : 1.0));
    for (std::size_t i = 0; i < plan.std_keys.size(); ++i)
      out.emplace_back(plan.std_keys[i], with_std && !elastic
                                             ? std_fraction * start.at(plan.strength_keys[i]) * strength
                                             : 0.0);
    if (elastic) out.emplace_back("test.max_axial_strain", plan.elastic_strain);
    return out;
  }
};

/// Evaluations by their overrides, each run once (runs are deterministic).
struct Evaluations {
  const CalibrationPlan& plan;
  const CalibrationEvaluator& evaluate;
  int runs = 0;
  std::map<std::string, std::map<std::string, double>> done;

  std::map<std::string, double> operator()(const Overrides& set) {
    std::string key;
    for (const auto& [k, v] : set) {
      char buf[40];
      std::snprintf(buf, sizeof buf, "=%.17g;", v);
      key += k + buf;
    }
    const auto it = done.find(key);
    if (it != done.end()) return it->second;
    runs += plan.seeds;
    return done[key] = evaluate(set);
  }
  bool budget_left() const { return runs + plan.seeds <= plan.max_runs; }
};

/// Step 1: E by the moduli (E is proportional to them), nu by the ratios (secant in log space).
void elastic_step(const CalibrationPlan& plan, Scales& sc, Evaluations& ev,
                  std::map<std::string, double>& got, const std::function<void(const char*)>& record) {
  const bool want_e = plan.targets.count("youngs_modulus_GPa") && !plan.modulus_keys.empty();
  const bool want_nu = plan.targets.count("poisson_ratio") && !plan.ratio_keys.empty();
  double prev_ratio = 0.0, prev_nu = 0.0;
  for (int it = 0; (want_e || want_nu) && it < 3 * plan.iterations && ev.budget_left(); ++it) {
    got = ev(sc.set(true, false));
    record("elastic");
    const bool e_ok = !want_e || within(plan, got, "youngs_modulus_GPa");
    const bool nu_ok = !want_nu || within(plan, got, "poisson_ratio");
    if (e_ok && nu_ok) break;
    if (want_e && got["youngs_modulus_GPa"] > 0)
      sc.e *= plan.targets.at("youngs_modulus_GPa") / got["youngs_modulus_GPa"];
    if (want_nu && !nu_ok) {
      const double nu = got["poisson_ratio"], target = plan.targets.at("poisson_ratio");
      double next;
      if (prev_ratio > 0.0 && std::fabs(nu - prev_nu) > 1e-4)
        next = std::exp(std::log(sc.ratio) +
                        (target - nu) * (std::log(sc.ratio) - std::log(prev_ratio)) / (nu - prev_nu));
      else
        next = sc.ratio * (target > nu ? 1.5 : 1.0 / 1.5);  // nu rises with the ratio (paper Fig. 4)
      prev_ratio = sc.ratio;
      prev_nu = nu;
      sc.ratio = std::clamp(next, sc.ratio / 3.0, sc.ratio * 3.0);
    }
  }
}

/// Steps 2 and 3: peak by the mean strengths (std 0), then crack initiation by the std; repeated.
void strength_steps(const CalibrationPlan& plan, Scales& sc, Evaluations& ev,
                    std::map<std::string, double>& got, const std::function<void(const char*)>& record) {
  const bool want_peak = plan.targets.count("peak_strength_MPa") && !plan.strength_keys.empty();
  const bool want_ci = plan.targets.count("crack_initiation_over_peak") && !plan.std_keys.empty();
  double lo = 0.0, hi = 0.6;  // std/mean bracket for crack initiation (a wider spread: earlier cracks)
  for (int it = 0; (want_peak || want_ci) && it < plan.iterations && ev.budget_left(); ++it) {
    if (want_peak) {
      for (int k = 0; k < 4 && ev.budget_left(); ++k) {
        got = ev(sc.set(false, it > 0 || !want_ci));
        record("peak");
        if (within(plan, got, "peak_strength_MPa") || got["peak_strength_MPa"] <= 0) break;
        sc.strength *= plan.targets.at("peak_strength_MPa") / got["peak_strength_MPa"];
      }
    }
    if (want_ci) {
      for (int k = 0; k < 5 && ev.budget_left(); ++k) {
        got = ev(sc.set(false, true));
        record("initiation");
        if (within(plan, got, "crack_initiation_over_peak")) break;
        if (got["crack_initiation_over_peak"] > plan.targets.at("crack_initiation_over_peak"))
          lo = sc.std_fraction;
        else
          hi = sc.std_fraction;
        sc.std_fraction = 0.5 * (lo + hi);
      }
    }
    bool all = true;
    for (const auto& [k, v] : plan.targets) all = all && within(plan, got, k);
    if (all) break;
  }
}

}  // namespace

CalibrationOutcome calibrate(const CalibrationPlan& plan, const std::map<std::string, double>& start,
                             const CalibrationEvaluator& evaluate,
                             const std::function<void(const CalibrationStep&)>& on_step) {
  CalibrationOutcome res;
  Scales sc{plan, start};
  if (!plan.std_keys.empty() && start.at(plan.strength_keys[0]) > 0.0)
    sc.std_fraction = start.at(plan.std_keys[0]) / start.at(plan.strength_keys[0]);
  Evaluations ev{plan, evaluate, 0, {}};
  std::map<std::string, double> got;
  const auto record = [&](const char* step) {
    res.log.push_back({step, ev.runs, sc.e, sc.ratio, sc.strength, sc.std_fraction, got});
    if (on_step) on_step(res.log.back());
  };
  elastic_step(plan, sc, ev, got, record);
  strength_steps(plan, sc, ev, got, record);
  if (ev.budget_left()) {  // the final check with everything in place
    got = ev(sc.set(false, true));
    record("final");
  }
  res.reached = true;
  for (const auto& [k, v] : plan.targets) {
    res.achieved[k] = got.count(k) ? got.at(k) : std::nan("");
    if (!got.count(k) || !within(plan, got, k)) {
      res.reached = false;
      res.unreached.push_back(k);
    }
  }
  res.parameters = sc.set(false, true);
  res.runs = ev.runs;
  return res;
}

}  // namespace bpm2d
