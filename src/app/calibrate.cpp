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
#include "lab/summary.h"

namespace bpm2d {

namespace {

/// Mean over seeds of the summaries' numbers, runs side by side on `jobs` threads.
std::map<std::string, double> evaluate(const CalibrationSpec& spec, const Overrides& set,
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
        for (std::size_t k = 0; k < calibration_targets().size() && k < numbers.size(); ++k)
          out[i][calibration_targets()[k]] = numbers[k];
        return;
      }
      World w;
      out[i] = summary_json(w, run_experiment(w, s).test);
      for (const auto& k : calibration_targets()) numbers.push_back(out[i].value(k, 0.0));
      ByteWriter bytes;
      io(bytes, numbers);
      kept.keep(s, bytes.out);
    });
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("calibration run failed: ") + e.what());
  }
  std::map<std::string, double> mean;
  for (const auto& k : calibration_targets()) {
    double s = 0.0;
    for (const auto& j : out) s += j.value(k, 0.0);
    mean[k] = s / static_cast<double>(out.size());
  }
  return mean;
}

}  // namespace

CalibrationSpec load_calibration(const std::filesystem::path& file) {
  CalibrationSpec spec;
  spec.source = file.string();
  const toml::table root = parse_toml_file(file, "calibration file");
  const std::vector<std::string> keys = scenario_keys();
  for (auto&& [k, v] : root)
    if (k.str() != "calibrate" && k.str() != "targets" && k.str() != "tolerance")
      throw ScenarioError(toml_place(spec.source, v.source()) + "unknown section '" + std::string(k.str()) +
                          "' (a calibration file has [calibrate], [targets] and [tolerance])");
  const toml::table* c = root["calibrate"].as_table();
  if (!c) throw ScenarioError(spec.source + ": missing [calibrate] section");
  static const std::vector<std::string> allowed = {
      "name",           "base",         "seeds",      "jobs",          "max_runs", "iterations",
      "elastic_strain", "modulus_keys", "ratio_keys", "strength_keys", "std_keys"};
  for (auto&& [k, v] : *c)
    if (std::find(allowed.begin(), allowed.end(), std::string(k.str())) == allowed.end())
      throw ScenarioError(toml_place(spec.source, v.source()) + "unknown key 'calibrate." +
                          std::string(k.str()) + "'");
  auto str = [&](const char* k) -> std::string {
    const toml::node* n = c->get(k);
    if (!n || !n->is_string())
      throw ScenarioError(toml_place(spec.source, c->source()) + "[calibrate] needs a string '" + k + "'");
    return **n->as_string();
  };
  auto integer = [&](const char* k, int dflt) {
    const toml::node* n = c->get(k);
    if (!n) return dflt;
    if (!n->is_integer() || **n->as_integer() < 1)
      throw ScenarioError(toml_place(spec.source, n->source()) + "key 'calibrate." + k +
                          "' must be a positive integer");
    return static_cast<int>(**n->as_integer());
  };
  auto list = [&](const char* k) {
    std::vector<std::string> out;
    const toml::node* n = c->get(k);
    if (!n) throw ScenarioError(toml_place(spec.source, c->source()) + "[calibrate] needs '" + k + "'");
    const toml::array* a = n->as_array();
    if (!a)
      throw ScenarioError(toml_place(spec.source, n->source()) + "key 'calibrate." + k +
                          "' must be an array of keys");
    for (const auto& e : *a) {
      if (!e.is_string())
        throw ScenarioError(toml_place(spec.source, e.source()) + "key 'calibrate." + k +
                            "' must hold strings");
      const std::string key = **e.as_string();
      if (std::find(keys.begin(), keys.end(), key) == keys.end())
        throw ScenarioError(toml_place(spec.source, e.source()) + "'" + key +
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
      throw ScenarioError(toml_place(spec.source, n->source()) +
                          "key 'calibrate.elastic_strain' must be in (0, 0.05]");
    spec.elastic_strain = *v;
  }
  spec.modulus_keys = list("modulus_keys");
  spec.ratio_keys = list("ratio_keys");
  spec.strength_keys = list("strength_keys");
  spec.std_keys = list("std_keys");
  if (spec.std_keys.size() > spec.strength_keys.size())
    throw ScenarioError(toml_place(spec.source, c->get("std_keys")->source()) +
                        "each std key pairs with the strength key in the same place: list at most as many");
  const toml::table* t = root["targets"].as_table();
  if (!t || t->empty()) throw ScenarioError(spec.source + ": missing [targets]");
  const toml::table* tol = root["tolerance"].as_table();
  for (auto&& [k, v] : *t) {
    const std::string key(k.str());
    if (std::find(calibration_targets().begin(), calibration_targets().end(), key) ==
        calibration_targets().end())
      throw ScenarioError(
          toml_place(spec.source, v.source()) + "unknown target '" + key +
          "' (youngs_modulus_GPa, poisson_ratio, peak_strength_MPa, crack_initiation_over_peak)");
    const auto val = v.value<double>();
    if (!val)
      throw ScenarioError(toml_place(spec.source, v.source()) + "target '" + key + "' must be a number");
    spec.targets[key] = *val;
    const double dflt = key == "poisson_ratio" ? 0.02 : key == "crack_initiation_over_peak" ? 0.04 : 0.05;
    spec.tolerance[key] = dflt;
    if (tol)
      if (const toml::node* n = tol->get(key)) {
        const auto tv = n->value<double>();
        if (!tv || *tv <= 0.0)
          throw ScenarioError(toml_place(spec.source, n->source()) + "tolerance '" + key + "' must be > 0");
        spec.tolerance[key] = *tv;
      }
  }
  spec.base = load_base_scenario(file, base);
  return spec;
}

CalibrationResult run_calibration(const CalibrationSpec& spec, const std::filesystem::path& out_dir) {
  check_output_folder(out_dir);  // refused before the first evaluation, not after the last
  const KeptRuns kept(out_dir / "kept_runs", spec.resume);
  std::map<std::string, double> start;
  for (const auto* v : {&spec.modulus_keys, &spec.ratio_keys, &spec.strength_keys, &spec.std_keys})
    for (const auto& k : *v) start[k] = number_in_scenario(spec.base, k);
  const CalibrationOutcome out = calibrate(
      spec, start, [&](const Overrides& set) { return evaluate(spec, set, kept); },
      [](const CalibrationStep& st) {
        std::printf("%-10s runs %3d  E x%.3f  ratio x%.3f  strength x%.3f  std/mean %.3f  ->",
                    st.step.c_str(), st.runs, st.e_scale, st.ratio_scale, st.strength_scale, st.std_fraction);
        for (const auto& k : calibration_targets())
          if (st.got.count(k)) std::printf("  %s %.4g", k.c_str(), st.got.at(k));
        std::printf("\n");
        std::fflush(stdout);
      });
  CalibrationResult res;
  res.reached = out.reached;
  res.unreached = out.unreached;
  res.achieved = out.achieved;
  res.runs = out.runs;
  for (const auto& [k, v] : out.parameters) res.parameters[k] = v;
  nlohmann::json log = nlohmann::json::array();
  for (const CalibrationStep& st : out.log) {
    nlohmann::json j = {{"step", st.step},
                        {"runs", st.runs},
                        {"e_scale", st.e_scale},
                        {"ratio_scale", st.ratio_scale},
                        {"strength_scale", st.strength_scale},
                        {"std_fraction", st.std_fraction}};
    for (const auto& [k, v] : st.got) j[k] = v;
    log.push_back(j);
  }
  nlohmann::json j = {{"name", spec.name},          {"reached", res.reached},
                      {"runs", res.runs},           {"seeds", spec.seeds},
                      {"targets", spec.targets},    {"tolerance", spec.tolerance},
                      {"achieved", res.achieved},   {"parameters", res.parameters},
                      {"unreached", res.unreached}, {"log", log}};
  write_file_atomic(out_dir / "calibration.json", j.dump(2) + "\n");
  res.taken = kept.taken();
  Scenario best = with_overrides(spec.base, out.parameters, spec.source + " (calibrated)");
  best.name = spec.name;
  write_file_atomic(out_dir / "calibrated.toml", scenario_to_toml(best));
  return res;
}

}  // namespace bpm2d
