#include "app/calibrate.h"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "app/kept_runs.h"
#include "app/output.h"
#include "app/run.h"
#include "app/study.h"
#include "core/bytes.h"
#include "lab/summary.h"
#include "scenario/key_table.h"
#include "scenario/scenario_schema.h"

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

namespace {

/// A calibration file as read: the plan and the name of its base scenario.
struct CalibrationFile {
  CalibrationSpec spec;
  std::string base;
};

/// A target's tolerance when [tolerance] gives none, relative to the target.
double default_tolerance(const std::string& target) {
  return target == "poisson_ratio" ? 0.02 : target == "crack_initiation_over_peak" ? 0.04 : 0.05;
}

const schema::KeyTable<CalibrationFile>& calibration_table() {
  using F = CalibrationFile;
  using schema::at_least;
  static const schema::KeyTable<CalibrationFile> table(
      [] {
        std::vector<schema::Key<F>> t{
            required(schema::text_key<F>("calibrate.name", "the calibration's name",
                                         BPM2D_KEY_FIELD(spec.name), check_scenario_name, "[A-Za-z0-9_-]+")),
            required(schema::text_key<F>("calibrate.base",
                                         "the base scenario (a file beside this one, a path or a "
                                         "built-in name)",
                                         BPM2D_KEY_FIELD(base))),
            schema::integer_key<F>("calibrate.seeds", at_least(1), "seeds per evaluation",
                                   BPM2D_KEY_FIELD(spec.seeds)),
            schema::integer_key<F>("calibrate.jobs", at_least(1), "runs at a time",
                                   BPM2D_KEY_FIELD(spec.jobs)),
            schema::integer_key<F>("calibrate.max_runs", at_least(1), "runs over the whole calibration",
                                   BPM2D_KEY_FIELD(spec.max_runs)),
            schema::integer_key<F>("calibrate.iterations", at_least(1), "rounds of each step",
                                   BPM2D_KEY_FIELD(spec.iterations)),
            schema::real_key<F>("calibrate.elastic_strain", "-", 0, schema::between('(', 0, 0.05, ']'),
                                "axial strain the elastic step loads to",
                                BPM2D_KEY_FIELD(spec.elastic_strain)),
            required(schema::text_list_key<F>("calibrate.modulus_keys", "keys scaled together to reach E",
                                              BPM2D_KEY_FIELD(spec.modulus_keys), check_scenario_keys,
                                              "scenario keys")),
            required(schema::text_list_key<F>(
                "calibrate.ratio_keys", "keys scaled together to reach Poisson's ratio",
                BPM2D_KEY_FIELD(spec.ratio_keys), check_scenario_keys, "scenario keys")),
            required(schema::text_list_key<F>(
                "calibrate.strength_keys", "keys scaled together to reach the peak",
                BPM2D_KEY_FIELD(spec.strength_keys), check_scenario_keys, "scenario keys")),
            required(schema::text_list_key<F>("calibrate.std_keys",
                                              "the strength keys' standard deviations, in their order (crack "
                                              "initiation)",
                                              BPM2D_KEY_FIELD(spec.std_keys), check_scenario_keys,
                                              "scenario keys")),
        };
        // Each target and its tolerance: a number that, when given, enters the maps.
        for (const std::string& name : calibration_targets()) {
          schema::Key<F> target;
          target.path = "targets." + name;
          target.unit = name.ends_with("_GPa") ? "GPa" : name.ends_with("_MPa") ? "MPa" : "-";
          target.doc = "the mean over seeds that the calibration aims at (none: not a target)";
          target.default_text = "none";
          target.set = [name](F& f, const schema::Value& v) { f.spec.targets[name] = std::get<double>(v); };
          target.get = [name](const F& f) {
            const auto it = f.spec.targets.find(name);
            return schema::Value{it == f.spec.targets.end() ? 0.0 : it->second};
          };
          t.push_back(target);
          schema::Key<F> tol = target;
          tol.path = "tolerance." + name;
          tol.range = schema::above(0);
          tol.unit = "-";
          tol.doc = "how near the mean must come to its target, relative to it";
          tol.default_text = "`" + schema::value_text(tol, default_tolerance(name)) + "`";
          tol.set = [name](F& f, const schema::Value& v) { f.spec.tolerance[name] = std::get<double>(v); };
          t.push_back(tol);
        }
        return t;
      }(),
      {}, " (a calibration file has [calibrate], [targets] and [tolerance]; `bpm2d keys` lists the keys)");
  return table;
}

}  // namespace

std::string calibration_keys_markdown() {
  return "\n### Calibration files (`bpm2d calibrate`)\n\n" +
         schema::keys_markdown(calibration_table().keys(), CalibrationFile{});
}

CalibrationSpec load_calibration(const std::filesystem::path& file) {
  const std::string source = file.string();
  const toml::table root = parse_toml_file(file, "calibration file");
  CalibrationFile f;
  std::vector<ScenarioIssue> issues;
  calibration_table().read(root, f, issues);
  CalibrationSpec& spec = f.spec;
  if (spec.targets.empty())
    issues.push_back(
        {{},
         std::string(root.contains("targets") ? "[targets] gives none" : "missing [targets]") +
             " (youngs_modulus_GPa, poisson_ratio, peak_strength_MPa, crack_initiation_over_peak)"});
  if (issues.empty() && spec.std_keys.size() > spec.strength_keys.size())
    issues.push_back({place_of(root["calibrate"]["std_keys"].node()->source()),
                      "each std key pairs with the strength key in the same place: list at most as many"});
  // A tolerance without its target is a typo of the target; a target without one gets the default.
  for (const auto& [key, tol] : spec.tolerance)
    if (!spec.targets.count(key))
      issues.push_back({place_of(root["tolerance"][key].node()->source()),
                        "tolerance '" + key + "' has no target in [targets]"});
  if (!issues.empty()) refuse_issues(issues, source);
  for (const auto& [key, value] : spec.targets) spec.tolerance.emplace(key, default_tolerance(key));
  spec.source = source;
  spec.base = load_base_scenario(file, f.base);
  return std::move(spec);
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
