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

bool within(const std::map<std::string, double>& targets, const std::map<std::string, double>& tolerance,
            const std::map<std::string, double>& got, const std::string& k) {
  const auto t = targets.find(k);
  if (t == targets.end()) return true;
  const double tol = tolerance.at(k);
  const bool relative = k == "youngs_modulus_GPa" || k == "peak_strength_MPa";
  const double err = relative ? std::fabs(got.at(k) / t->second - 1.0) : std::fabs(got.at(k) - t->second);
  return err <= tol;
}
bool within(const CalibrationPlan& plan, const std::map<std::string, double>& got, const std::string& k) {
  return within(plan.targets, plan.tolerance, got, k);
}
bool within_second(const CalibrationPlan& plan, const std::map<std::string, double>& got,
                   const std::string& k) {
  return within(plan.second.targets, plan.second.tolerance, got, k);
}

/// The sequence's scales and what they set: moduli and stiffness ratios scale their start values,
/// strengths too, and each std is a fraction of its strength's mean.
struct Scales {
  const CalibrationPlan& plan;
  const std::map<std::string, double>& start;
  double e = 1.0, ratio = 1.0, strength = 1.0, std_fraction = 0.0;
  double e2 = 1.0, strength2 = 1.0;  ///< the second orientation's groups

  Overrides set(bool elastic, bool with_std) const {
    Overrides out;
    for (const auto& k : plan.second.modulus_keys) out.emplace_back(k, start.at(k) * e2);
    for (const auto& k : plan.second.strength_keys)
      out.emplace_back(k, start.at(k) * strength2 * (elastic ? 1000.0 : 1.0));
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
  /// The same at the second orientation.
  Overrides second(bool elastic, bool with_std) const {
    Overrides out = set(elastic, with_std);
    out.insert(out.end(), plan.second.at.begin(), plan.second.at.end());
    return out;
  }
};

using Record = std::function<void(const char*, const std::map<std::string, double>&)>;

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

/// The secant step of nu by the stiffness ratios (in log space; the first step by half again).
struct RatioSecant {
  double prev_ratio = 0.0, prev_nu = 0.0;
  void step(double& ratio, double nu, double target) {
    double next;
    if (prev_ratio > 0.0 && std::fabs(nu - prev_nu) > 1e-4)
      next = std::exp(std::log(ratio) +
                      (target - nu) * (std::log(ratio) - std::log(prev_ratio)) / (nu - prev_nu));
    else
      next = ratio * (target > nu ? 1.5 : 1.0 / 1.5);  // nu rises with the ratio (paper Fig. 4)
    prev_ratio = ratio;
    prev_nu = nu;
    ratio = std::clamp(next, ratio / 3.0, ratio * 3.0);
  }
};

/// Broyden's method for two scales against two targets, in log space: x the scales' logs, f the
/// logs of got over target. The first Jacobian is the identity (each number in proportion to its
/// own scale). The means over seeds are noisy (each scale makes other specimens fail otherwise),
/// so each step changes a scale by at most half again, and a step that left the misfit larger
/// starts the Jacobian again from the identity (a noisy secant can point anywhere).
struct Broyden2 {
  double jac[2][2] = {{1.0, 0.0}, {0.0, 1.0}}, x_prev[2] = {0.0, 0.0}, f_prev[2] = {0.0, 0.0};
  bool have_prev = false;

  void step(double& scale0, double& scale1, double f0, double f1) {
    const double x[2] = {std::log(scale0), std::log(scale1)}, f[2] = {f0, f1};
    const bool worse = have_prev && f0 * f0 + f1 * f1 > f_prev[0] * f_prev[0] + f_prev[1] * f_prev[1];
    if (worse) {
      jac[0][0] = jac[1][1] = 1.0;
      jac[0][1] = jac[1][0] = 0.0;
    } else if (have_prev) {  // J += ((df - J dx) dx^T) / (dx^T dx)
      const double dx[2] = {x[0] - x_prev[0], x[1] - x_prev[1]};
      const double dd = dx[0] * dx[0] + dx[1] * dx[1];
      if (dd > 1e-12)
        for (int r = 0; r < 2; ++r) {
          const double miss = (f[r] - f_prev[r]) - (jac[r][0] * dx[0] + jac[r][1] * dx[1]);
          for (int c = 0; c < 2; ++c) jac[r][c] += miss * dx[c] / dd;
        }
    }
    double det = jac[0][0] * jac[1][1] - jac[0][1] * jac[1][0];
    if (std::fabs(det) < 1e-6) {  // lost its way: start again from proportion
      jac[0][0] = jac[1][1] = 1.0;
      jac[0][1] = jac[1][0] = 0.0;
      det = 1.0;
    }
    const double most = std::log(1.5);
    const double s0 = -(jac[1][1] * f[0] - jac[0][1] * f[1]) / det;
    const double s1 = -(-jac[1][0] * f[0] + jac[0][0] * f[1]) / det;
    scale0 = std::exp(x[0] + std::clamp(s0, -most, most));
    scale1 = std::exp(x[1] + std::clamp(s1, -most, most));
    std::copy(x, x + 2, x_prev);
    std::copy(f, f + 2, f_prev);
    have_prev = true;
  }
};

/// A pair step's evaluations: the base and the second orientation with the same scales (`elastic`
/// and `with_std` as Scales::set takes them), recorded as `step` and "`step`, second". False when
/// the budget ends before the second.
bool evaluate_both(const Scales& sc, Evaluations& ev, bool elastic, bool with_std, const char* step,
                   std::map<std::string, double>& got, std::map<std::string, double>& got2,
                   const Record& record) {
  got = ev(sc.set(elastic, with_std));
  record(step, got);
  if (!ev.budget_left()) return false;
  got2 = ev(sc.second(elastic, with_std));
  record((std::string(step) + ", second").c_str(), got2);
  return true;
}

bool both_within(const CalibrationPlan& plan, const std::map<std::string, double>& got,
                 const std::map<std::string, double>& got2, const std::string& key) {
  return within(plan, got, key) && within_second(plan, got2, key);
}

/// Broyden's step of the two scales on `key` at both orientations; false when either number is not
/// positive (no loading measured: nothing to steer by).
bool steer_both(const CalibrationPlan& plan, Broyden2& broyden, double& scale, double& scale2,
                std::map<std::string, double>& got, std::map<std::string, double>& got2,
                const std::string& key) {
  const double a = got[key], b = got2[key];
  if (!(a > 0.0 && b > 0.0)) return false;
  broyden.step(scale, scale2, std::log(a / plan.targets.at(key)), std::log(b / plan.second.targets.at(key)));
  return true;
}

/// Step 1: E by the moduli (E is proportional to them), nu by the ratios (secant in log space).
void elastic_step(const CalibrationPlan& plan, Scales& sc, Evaluations& ev,
                  std::map<std::string, double>& got, const Record& record) {
  const bool want_e = plan.targets.count("youngs_modulus_GPa") && !plan.modulus_keys.empty();
  const bool want_nu = plan.targets.count("poisson_ratio") && !plan.ratio_keys.empty();
  RatioSecant nu_step;
  for (int it = 0; (want_e || want_nu) && it < 3 * plan.iterations && ev.budget_left(); ++it) {
    got = ev(sc.set(true, false));
    record("elastic", got);
    const bool e_ok = !want_e || within(plan, got, "youngs_modulus_GPa");
    const bool nu_ok = !want_nu || within(plan, got, "poisson_ratio");
    if (e_ok && nu_ok) break;
    if (want_e && got["youngs_modulus_GPa"] > 0)
      sc.e *= plan.targets.at("youngs_modulus_GPa") / got["youngs_modulus_GPa"];
    if (want_nu && !nu_ok) nu_step.step(sc.ratio, got["poisson_ratio"], plan.targets.at("poisson_ratio"));
  }
}

/// Step 1 at two orientations: both E by both modulus groups at once, each group acting on both
/// (joint planes in series with the matrix across the load, side by side along it). Broyden's
/// method on log E against the groups' log scales, its first Jacobian the identity (each E in
/// proportion to its own group); nu as in the one-orientation step.
void elastic_step_two(const CalibrationPlan& plan, Scales& sc, Evaluations& ev,
                      std::map<std::string, double>& got, std::map<std::string, double>& got2,
                      const Record& record) {
  const bool want_nu = plan.targets.count("poisson_ratio") && !plan.ratio_keys.empty();
  const std::string key = "youngs_modulus_GPa";
  RatioSecant nu_step;
  Broyden2 broyden;
  for (int it = 0; it < 3 * plan.iterations && ev.budget_left(); ++it) {
    if (!evaluate_both(sc, ev, true, false, "elastic", got, got2, record)) break;
    const bool nu_ok = !want_nu || within(plan, got, "poisson_ratio");
    if (both_within(plan, got, got2, key) && nu_ok) break;
    if (!steer_both(plan, broyden, sc.e, sc.e2, got, got2, key)) break;
    if (want_nu && !nu_ok) nu_step.step(sc.ratio, got["poisson_ratio"], plan.targets.at("poisson_ratio"));
  }
}

/// Step 3: crack initiation (over peak) by the std's fraction of its strength, bisected in [lo, hi]
/// (a wider spread cracks earlier); the bracket carries over between rounds.
void initiation_step(const CalibrationPlan& plan, Scales& sc, Evaluations& ev,
                     std::map<std::string, double>& got, const Record& record, double& lo, double& hi) {
  for (int k = 0; k < 5 && ev.budget_left(); ++k) {
    got = ev(sc.set(false, true));
    record("initiation", got);
    if (within(plan, got, "crack_initiation_over_peak")) break;
    if (got["crack_initiation_over_peak"] > plan.targets.at("crack_initiation_over_peak"))
      lo = sc.std_fraction;
    else
      hi = sc.std_fraction;
    sc.std_fraction = 0.5 * (lo + hi);
  }
}

/// Steps 2 and 3: peak by the mean strengths (std 0), then crack initiation by the std; repeated.
void strength_steps(const CalibrationPlan& plan, Scales& sc, Evaluations& ev,
                    std::map<std::string, double>& got, const Record& record) {
  const bool want_peak = plan.targets.count("peak_strength_MPa") && !plan.strength_keys.empty();
  const bool want_ci = plan.targets.count("crack_initiation_over_peak") && !plan.std_keys.empty();
  double lo = 0.0, hi = 0.6;  // std/mean bracket for crack initiation (a wider spread: earlier cracks)
  for (int it = 0; (want_peak || want_ci) && it < plan.iterations && ev.budget_left(); ++it) {
    if (want_peak) {
      for (int k = 0; k < 4 && ev.budget_left(); ++k) {
        got = ev(sc.set(false, it > 0 || !want_ci));
        record("peak", got);
        if (within(plan, got, "peak_strength_MPa") || got["peak_strength_MPa"] <= 0) break;
        sc.strength *= plan.targets.at("peak_strength_MPa") / got["peak_strength_MPa"];
      }
    }
    if (want_ci) {
      initiation_step(plan, sc, ev, got, record, lo, hi);
    }
    bool all = true;
    for (const auto& [k, v] : plan.targets) all = all && within(plan, got, k);
    if (all) break;
  }
}

/// Steps 2 and 3 at two orientations: both peaks by both strength groups at once (Broyden, as E),
/// then crack initiation by the std as at one orientation; repeated.
void strength_steps_two(const CalibrationPlan& plan, Scales& sc, Evaluations& ev,
                        std::map<std::string, double>& got, std::map<std::string, double>& got2,
                        const Record& record) {
  const bool want_ci = plan.targets.count("crack_initiation_over_peak") && !plan.std_keys.empty();
  const std::string key = "peak_strength_MPa";
  double lo = 0.0, hi = 0.6;  // std/mean bracket for crack initiation (a wider spread: earlier cracks)
  for (int it = 0; it < plan.iterations && ev.budget_left(); ++it) {
    Broyden2 broyden;
    const bool with_std = it > 0 || !want_ci;
    for (int k = 0; k < 6 && ev.budget_left(); ++k) {
      if (!evaluate_both(sc, ev, false, with_std, "peak", got, got2, record)) break;
      if (both_within(plan, got, got2, key)) break;
      if (!steer_both(plan, broyden, sc.strength, sc.strength2, got, got2, key)) break;
    }
    if (want_ci) {
      initiation_step(plan, sc, ev, got, record, lo, hi);
    }
    bool all = within_second(plan, got2, "peak_strength_MPa");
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
  std::map<std::string, double> got, got2;
  const Record record = [&](const char* step, const std::map<std::string, double>& g) {
    res.log.push_back({step, ev.runs, sc.e, sc.ratio, sc.strength, sc.std_fraction, sc.e2, sc.strength2, g});
    if (on_step) on_step(res.log.back());
  };
  // A target at both orientations, each with its group: the pair steps reach the two together.
  const auto paired = [&](const char* key, const std::vector<std::string>& keys,
                          const std::vector<std::string>& keys2) {
    return plan.targets.count(key) && !keys.empty() && plan.second.targets.count(key) && !keys2.empty();
  };
  if (paired("youngs_modulus_GPa", plan.modulus_keys, plan.second.modulus_keys))
    elastic_step_two(plan, sc, ev, got, got2, record);
  else
    elastic_step(plan, sc, ev, got, record);
  if (paired("peak_strength_MPa", plan.strength_keys, plan.second.strength_keys))
    strength_steps_two(plan, sc, ev, got, got2, record);
  else
    strength_steps(plan, sc, ev, got, record);
  if (ev.budget_left()) {  // the final check with everything in place
    got = ev(sc.set(false, true));
    record("final", got);
  }
  const bool two = !plan.second.targets.empty();
  if (two && ev.budget_left()) {
    got2 = ev(sc.second(false, true));
    record("final, second", got2);
  }
  res.reached = true;
  const auto judge = [&](const std::map<std::string, double>& targets, const std::map<std::string, double>& g,
                         const std::map<std::string, double>& tolerance, const std::string& prefix) {
    for (const auto& [k, v] : targets) {
      res.achieved[prefix + k] = g.count(k) ? g.at(k) : std::nan("");
      if (!g.count(k) || !within(targets, tolerance, g, k)) {
        res.reached = false;
        res.unreached.push_back(prefix + k);
      }
    }
  };
  judge(plan.targets, got, plan.tolerance, "");
  judge(plan.second.targets, got2, plan.second.tolerance, "second.");
  res.parameters = sc.set(false, true);
  res.runs = ev.runs;
  return res;
}

}  // namespace bpm2d
