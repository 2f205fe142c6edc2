#include "app/calibrate.h"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "app/kept_runs.h"
#include "app/output.h"
#include "app/run.h"
#include "app/scenario_schema.h"
#include "app/study.h"
#include "app/toml_file.h"
#include "core/bytes.h"

namespace bpm2d {

namespace {

std::string where(const std::string& file, const toml::source_region& r) {
  return file + ":" + std::to_string(r.begin.line) + ":" + std::to_string(r.begin.column) + ": ";
}

const std::vector<std::string> kTargets = {"youngs_modulus_GPa", "poisson_ratio", "peak_strength_MPa",
                                           "crack_initiation_over_peak"};

using Overrides = std::vector<std::pair<std::string, double>>;

/// Mean over seeds of the summaries' numbers, runs side by side on `jobs` threads.
std::map<std::string, double> evaluate(const CalibrationSpec& spec, const Overrides& set, int& runs,
                                       const KeptRuns& kept) {
  std::vector<nlohmann::json> out(static_cast<std::size_t>(spec.seeds));
  try {
    run_parallel(out.size(), spec.jobs, [&](std::size_t i) {
      Scenario s = with_overrides(spec.base, set, spec.source + " (calibration)");
      s.seed = static_cast<std::uint64_t>(1 + i);
      s.solver.threads = 1;
      // What is kept: the targets' numbers as their bytes (a NaN stays a NaN).
      std::vector<double> numbers;
      if (const auto taken = kept.find(s)) {
        ByteReader r{*taken};
        io(r, numbers);
        for (std::size_t k = 0; k < kTargets.size() && k < numbers.size(); ++k)
          out[i][kTargets[k]] = numbers[k];
        return;
      }
      World w;
      build_specimen(w, s);
      out[i] = summary_json(w, run_platen_test(w, s.test));
      for (const auto& k : kTargets) numbers.push_back(out[i].value(k, 0.0));
      ByteWriter bytes;
      io(bytes, numbers);
      kept.keep(s, bytes.out);
    });
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("calibration run failed: ") + e.what());
  }
  runs += spec.seeds;
  std::map<std::string, double> mean;
  for (const auto& k : kTargets) {
    double s = 0.0;
    for (const auto& j : out) s += j.value(k, 0.0);
    mean[k] = s / static_cast<double>(out.size());
  }
  return mean;
}

bool within(const CalibrationSpec& spec, const std::map<std::string, double>& got, const std::string& k) {
  const auto t = spec.targets.find(k);
  if (t == spec.targets.end()) return true;
  const double tol = spec.tolerance.at(k);
  const bool relative = k == "youngs_modulus_GPa" || k == "peak_strength_MPa";
  const double err = relative ? std::fabs(got.at(k) / t->second - 1.0) : std::fabs(got.at(k) - t->second);
  return err <= tol;
}

}  // namespace

CalibrationSpec load_calibration(const std::filesystem::path& file) {
  CalibrationSpec spec;
  spec.source = file.string();
  const toml::table root = parse_toml_file(file, "calibration file");
  const std::vector<std::string> keys = scenario_keys();
  for (auto&& [k, v] : root)
    if (k.str() != "calibrate" && k.str() != "targets" && k.str() != "tolerance")
      throw ScenarioError(where(spec.source, v.source()) + "unknown section '" + std::string(k.str()) +
                          "' (a calibration file has [calibrate], [targets] and [tolerance])");
  const toml::table* c = root["calibrate"].as_table();
  if (!c) throw ScenarioError(spec.source + ": missing [calibrate] section");
  static const std::vector<std::string> allowed = {
      "name",           "base",         "seeds",      "jobs",          "max_runs", "iterations",
      "elastic_strain", "modulus_keys", "ratio_keys", "strength_keys", "std_keys"};
  for (auto&& [k, v] : *c)
    if (std::find(allowed.begin(), allowed.end(), std::string(k.str())) == allowed.end())
      throw ScenarioError(where(spec.source, v.source()) + "unknown key 'calibrate." + std::string(k.str()) +
                          "'");
  auto str = [&](const char* k) -> std::string {
    const toml::node* n = c->get(k);
    if (!n || !n->is_string())
      throw ScenarioError(where(spec.source, c->source()) + "[calibrate] needs a string '" + k + "'");
    return **n->as_string();
  };
  auto integer = [&](const char* k, int dflt) {
    const toml::node* n = c->get(k);
    if (!n) return dflt;
    if (!n->is_integer() || **n->as_integer() < 1)
      throw ScenarioError(where(spec.source, n->source()) + "key 'calibrate." + k +
                          "' must be a positive integer");
    return static_cast<int>(**n->as_integer());
  };
  auto list = [&](const char* k) {
    std::vector<std::string> out;
    const toml::node* n = c->get(k);
    if (!n) throw ScenarioError(where(spec.source, c->source()) + "[calibrate] needs '" + k + "'");
    const toml::array* a = n->as_array();
    if (!a)
      throw ScenarioError(where(spec.source, n->source()) + "key 'calibrate." + k +
                          "' must be an array of keys");
    for (const auto& e : *a) {
      if (!e.is_string())
        throw ScenarioError(where(spec.source, e.source()) + "key 'calibrate." + k + "' must hold strings");
      const std::string key = **e.as_string();
      if (std::find(keys.begin(), keys.end(), key) == keys.end())
        throw ScenarioError(where(spec.source, e.source()) + "'" + key +
                            "' is not a scenario key (see `bpm2d keys`)");
      out.push_back(key);
    }
    return out;
  };
  spec.name = str("name");
  const std::string base = str("base");
  spec.seeds = integer("seeds", 3);
  spec.jobs = integer("jobs", 2);
  spec.max_runs = integer("max_runs", 60);
  spec.iterations = integer("iterations", 3);
  if (const toml::node* n = c->get("elastic_strain")) {
    const auto v = n->value<double>();
    if (!v || *v <= 0.0 || *v > 0.05)
      throw ScenarioError(where(spec.source, n->source()) +
                          "key 'calibrate.elastic_strain' must be in (0, 0.05]");
    spec.elastic_strain = *v;
  }
  spec.modulus_keys = list("modulus_keys");
  spec.ratio_keys = list("ratio_keys");
  spec.strength_keys = list("strength_keys");
  spec.std_keys = list("std_keys");
  if (spec.std_keys.size() > spec.strength_keys.size())
    throw ScenarioError(where(spec.source, c->get("std_keys")->source()) +
                        "each std key pairs with the strength key in the same place: list at most as many");
  const toml::table* t = root["targets"].as_table();
  if (!t || t->empty()) throw ScenarioError(spec.source + ": missing [targets]");
  const toml::table* tol = root["tolerance"].as_table();
  for (auto&& [k, v] : *t) {
    const std::string key(k.str());
    if (std::find(kTargets.begin(), kTargets.end(), key) == kTargets.end())
      throw ScenarioError(
          where(spec.source, v.source()) + "unknown target '" + key +
          "' (youngs_modulus_GPa, poisson_ratio, peak_strength_MPa, crack_initiation_over_peak)");
    const auto val = v.value<double>();
    if (!val) throw ScenarioError(where(spec.source, v.source()) + "target '" + key + "' must be a number");
    spec.targets[key] = *val;
    const double dflt = key == "poisson_ratio" ? 0.02 : key == "crack_initiation_over_peak" ? 0.04 : 0.05;
    spec.tolerance[key] = dflt;
    if (tol)
      if (const toml::node* n = tol->get(key)) {
        const auto tv = n->value<double>();
        if (!tv || *tv <= 0.0)
          throw ScenarioError(where(spec.source, n->source()) + "tolerance '" + key + "' must be > 0");
        spec.tolerance[key] = *tv;
      }
  }
  spec.base = load_base_scenario(file, base);
  return spec;
}

CalibrationResult run_calibration(const CalibrationSpec& spec, const std::filesystem::path& out_dir) {
  check_output_folder(out_dir);  // refused before the first evaluation, not after the last
  const KeptRuns kept(out_dir / "kept_runs", spec.resume);
  CalibrationResult res;
  nlohmann::json log = nlohmann::json::array();
  // Parameters: moduli and stiffness ratios scale their base values; strengths too; each std is a
  // fraction of its strength's mean.
  std::map<std::string, double> base;
  for (const auto* v : {&spec.modulus_keys, &spec.ratio_keys, &spec.strength_keys, &spec.std_keys})
    for (const auto& k : *v) base[k] = number_in_scenario(spec.base, k);
  double e_scale = 1.0, ratio_scale = 1.0, strength_scale = 1.0;
  double std_fraction = 0.0;
  if (!spec.std_keys.empty() && base[spec.strength_keys[0]] > 0.0)
    std_fraction = base[spec.std_keys[0]] / base[spec.strength_keys[0]];
  auto overrides = [&](bool elastic, bool with_std) {
    Overrides set;
    for (const auto& k : spec.modulus_keys) set.emplace_back(k, base[k] * e_scale);
    for (const auto& k : spec.ratio_keys) set.emplace_back(k, base[k] * ratio_scale);
    for (std::size_t i = 0; i < spec.strength_keys.size(); ++i) {
      const std::string& k = spec.strength_keys[i];
      set.emplace_back(k, base[k] * strength_scale * (elastic ? 1000.0 : 1.0));
    }
    for (std::size_t i = 0; i < spec.std_keys.size(); ++i)
      set.emplace_back(spec.std_keys[i], with_std && !elastic
                                             ? std_fraction * base[spec.strength_keys[i]] * strength_scale
                                             : 0.0);
    if (elastic) set.emplace_back("test.max_axial_strain", spec.elastic_strain);
    return set;
  };
  auto record = [&](const char* step, const std::map<std::string, double>& got) {
    nlohmann::json j = {{"step", step},
                        {"runs", res.runs},
                        {"e_scale", e_scale},
                        {"ratio_scale", ratio_scale},
                        {"strength_scale", strength_scale},
                        {"std_fraction", std_fraction}};
    for (const auto& [k, v] : got) j[k] = v;
    log.push_back(j);
    std::printf("%-10s runs %3d  E x%.3f  ratio x%.3f  strength x%.3f  std/mean %.3f  ->", step, res.runs,
                e_scale, ratio_scale, strength_scale, std_fraction);
    for (const auto& k : kTargets)
      if (got.count(k)) std::printf("  %s %.4g", k.c_str(), got.at(k));
    std::printf("\n");
    std::fflush(stdout);
  };
  // A step may ask again for a set already run (the final check after a step that hit its
  // target): runs are deterministic, so the earlier result is reused instead of rerun.
  std::map<std::string, std::map<std::string, double>> cache;
  auto cached = [&](const Overrides& set, int& runs) {
    std::string key;
    for (const auto& [k, v] : set) {
      char buf[40];
      std::snprintf(buf, sizeof buf, "=%.17g;", v);
      key += k + buf;
    }
    const auto it = cache.find(key);
    if (it != cache.end()) return it->second;
    return cache[key] = evaluate(spec, set, runs, kept);
  };
  auto budget_left = [&]() { return res.runs + spec.seeds <= spec.max_runs; };
  std::map<std::string, double> got;

  // 1. Elastic: E by the moduli (E is proportional to them), nu by the ratios (secant in log space).
  const bool want_e = spec.targets.count("youngs_modulus_GPa") && !spec.modulus_keys.empty();
  const bool want_nu = spec.targets.count("poisson_ratio") && !spec.ratio_keys.empty();
  double prev_ratio = 0.0, prev_nu = 0.0;
  for (int it = 0; (want_e || want_nu) && it < 3 * spec.iterations && budget_left(); ++it) {
    got = cached(overrides(true, false), res.runs);
    record("elastic", got);
    const bool e_ok = !want_e || within(spec, got, "youngs_modulus_GPa");
    const bool nu_ok = !want_nu || within(spec, got, "poisson_ratio");
    if (e_ok && nu_ok) break;
    if (want_e && got["youngs_modulus_GPa"] > 0)
      e_scale *= spec.targets.at("youngs_modulus_GPa") / got["youngs_modulus_GPa"];
    if (want_nu && !nu_ok) {
      const double nu = got["poisson_ratio"], target = spec.targets.at("poisson_ratio");
      double next;
      if (prev_ratio > 0.0 && std::fabs(nu - prev_nu) > 1e-4)
        next = std::exp(std::log(ratio_scale) +
                        (target - nu) * (std::log(ratio_scale) - std::log(prev_ratio)) / (nu - prev_nu));
      else
        next = ratio_scale * (target > nu ? 1.5 : 1.0 / 1.5);  // nu rises with the ratio (paper Fig. 4)
      prev_ratio = ratio_scale;
      prev_nu = nu;
      ratio_scale = std::clamp(next, ratio_scale / 3.0, ratio_scale * 3.0);
    }
  }

  // 2 and 3: peak by the mean strengths (std 0), then crack initiation by the std; repeat.
  const bool want_peak = spec.targets.count("peak_strength_MPa") && !spec.strength_keys.empty();
  const bool want_ci = spec.targets.count("crack_initiation_over_peak") && !spec.std_keys.empty();
  double lo = 0.0, hi = 0.6;  // std/mean bracket for crack initiation (a wider spread: earlier cracks)
  for (int it = 0; (want_peak || want_ci) && it < spec.iterations && budget_left(); ++it) {
    if (want_peak) {
      for (int k = 0; k < 4 && budget_left(); ++k) {
        got = cached(overrides(false, it > 0 || !want_ci), res.runs);
        record("peak", got);
        if (within(spec, got, "peak_strength_MPa") || got["peak_strength_MPa"] <= 0) break;
        strength_scale *= spec.targets.at("peak_strength_MPa") / got["peak_strength_MPa"];
      }
    }
    if (want_ci) {
      for (int k = 0; k < 5 && budget_left(); ++k) {
        got = cached(overrides(false, true), res.runs);
        record("initiation", got);
        if (within(spec, got, "crack_initiation_over_peak")) break;
        if (got["crack_initiation_over_peak"] > spec.targets.at("crack_initiation_over_peak"))
          lo = std_fraction;
        else
          hi = std_fraction;
        std_fraction = 0.5 * (lo + hi);
      }
    }
    bool all = true;
    for (const auto& [k, v] : spec.targets) all = all && within(spec, got, k);
    if (all) break;
  }
  // Final check with everything in place.
  if (budget_left()) {
    got = cached(overrides(false, true), res.runs);
    record("final", got);
  }
  res.reached = true;
  for (const auto& [k, v] : spec.targets) {
    res.achieved[k] = got.count(k) ? got.at(k) : std::nan("");
    if (!got.count(k) || !within(spec, got, k)) {
      res.reached = false;
      res.unreached.push_back(k);
    }
  }
  for (const auto& [k, v] : overrides(false, true)) res.parameters[k] = v;
  nlohmann::json j = {{"name", spec.name},          {"reached", res.reached},
                      {"runs", res.runs},           {"seeds", spec.seeds},
                      {"targets", spec.targets},    {"tolerance", spec.tolerance},
                      {"achieved", res.achieved},   {"parameters", res.parameters},
                      {"unreached", res.unreached}, {"log", log}};
  write_file_atomic(out_dir / "calibration.json", j.dump(2) + "\n");
  res.taken = kept.taken();
  Scenario best = with_overrides(spec.base, overrides(false, true), spec.source + " (calibrated)");
  best.name = spec.name;
  write_file_atomic(out_dir / "calibrated.toml", scenario_to_toml(best));
  return res;
}

}  // namespace bpm2d
