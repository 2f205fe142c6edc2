#include "app/calibrate.h"

#include <toml++/toml.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>
#include <tuple>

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

/// A target's tolerance when [tolerance] gives none, relative to the target.
double default_tolerance(const std::string& target) {
  return target == "poisson_ratio" ? 0.02 : target == "crack_initiation_over_peak" ? 0.04 : 0.05;
}

/// A calibration file as read: the plan and the name of its base scenario.
struct CalibrationFile {
  CalibrationSpec spec;
  std::string base;
  double second_dip_deg = std::nan("");  ///< joint.dip_deg of the second orientation (none: NaN)
};

/// The summary keys a second orientation can aim at.
const std::vector<std::string>& second_targets() {
  static const std::vector<std::string> keys = {"youngs_modulus_GPa", "peak_strength_MPa"};
  return keys;
}

/// A target and its tolerance as two keys `PREFIXtargets.NAME` and `PREFIXtolerance.NAME` into
/// the maps that `maps` picks from the file.
template <class Maps>
void add_target_keys(std::vector<schema::Key<CalibrationFile>>& t, const std::string& prefix,
                     const std::string& name, Maps maps) {
  using F = CalibrationFile;
  schema::Key<F> target;
  target.path = prefix + "targets." + name;  // targets.NAME or second_targets.NAME
  target.unit = name.ends_with("_GPa") ? "GPa" : name.ends_with("_MPa") ? "MPa" : "-";
  target.doc = "the mean over seeds that the calibration aims at (none: not a target)";
  target.default_text = "none";
  target.set = [name, maps](F& f, const schema::Value& v) {
    std::get<0>(maps(f))[name] = std::get<double>(v);
  };
  target.get = [name, maps](const F& f) {
    const auto& m = std::get<0>(maps(f));
    const auto it = m.find(name);
    return schema::Value{it == m.end() ? 0.0 : it->second};
  };
  t.push_back(target);
  schema::Key<F> tol = target;
  tol.path = prefix + "tolerance." + name;
  tol.range = schema::above(0);
  tol.unit = "-";
  tol.doc = "how near the mean must come to its target, relative to it";
  tol.default_text = "`" + schema::value_text(tol, default_tolerance(name)) + "`";
  tol.set = [name, maps](F& f, const schema::Value& v) { std::get<1>(maps(f))[name] = std::get<double>(v); };
  t.push_back(tol);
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
        for (const std::string& name : calibration_targets())
          add_target_keys(t, "", name, [](auto& f) { return std::tie(f.spec.targets, f.spec.tolerance); });
        // The second orientation ([second]): its angle, its own key groups, its targets.
        schema::Key<F> dip = schema::real_key<F>(
            "second.dip_deg", "deg", 0, schema::Range{},
            "joint.dip_deg of the second orientation (a jointed model calibrated at two angles)",
            BPM2D_KEY_FIELD(second_dip_deg));
        dip.default_text = "none";
        t.push_back(dip);
        t.push_back(schema::text_list_key<F>(
            "second.modulus_keys", "keys scaled together to reach E at the second orientation",
            BPM2D_KEY_FIELD(spec.second.modulus_keys), check_scenario_keys, "scenario keys"));
        t.push_back(schema::text_list_key<F>(
            "second.strength_keys", "keys scaled together to reach the peak at the second orientation",
            BPM2D_KEY_FIELD(spec.second.strength_keys), check_scenario_keys, "scenario keys"));
        for (const std::string& name : second_targets())
          add_target_keys(t, "second_", name,
                          [](auto& f) { return std::tie(f.spec.second.targets, f.spec.second.tolerance); });
        return t;
      }(),
      {"set"},
      " (a calibration file has [calibrate], [targets], [tolerance], [second], [second_targets], "
      "[second_tolerance] and [set]; `bpm2d keys` lists the keys)");
  return table;
}

}  // namespace

std::string calibration_keys_markdown() {
  return "\n### Calibration files (`bpm2d calibrate`): [calibrate], [targets], [tolerance], [second], "
         "[second_targets], [second_tolerance], and [set] with scenario keys\n\n" +
         schema::keys_markdown(calibration_table().keys(), CalibrationFile{});
}

namespace {
/// [second]: an angle with at least one target, each target with its key group, each tolerance with
/// its target, and no key in two groups (one scale each).
void check_second_orientation(const toml::table& root, const CalibrationFile& f,
                              std::vector<ScenarioIssue>& issues) {
  const SecondOrientation& two = f.spec.second;
  if (!root.contains("second") && !root.contains("second_targets")) return;
  // A key's place, or the [second] table's where the key is missing.
  const auto at = [&](const char* key) {
    const toml::node* n = root["second"][key].node();
    if (!n) n = root.contains("second") ? root["second"].node() : root["second_targets"].node();
    return place_of(n->source());
  };
  if (std::isnan(f.second_dip_deg))
    issues.push_back({at("dip_deg"), "[second] needs dip_deg, its joint planes' angle"});
  if (two.targets.empty()) issues.push_back({at("dip_deg"), "[second] gives no [second_targets]"});
  // The two orientations' E (and peaks) are steered together, each by its own group: a second
  // target needs its group, and the same target and group at the base.
  struct Pair {
    const char* target;
    const std::vector<std::string>*keys, *base_keys;
    const char *group, *base_group;
  };
  const Pair pairs[] = {{"youngs_modulus_GPa", &two.modulus_keys, &f.spec.modulus_keys, "second.modulus_keys",
                         "calibrate.modulus_keys"},
                        {"peak_strength_MPa", &two.strength_keys, &f.spec.strength_keys,
                         "second.strength_keys", "calibrate.strength_keys"}};
  for (const Pair& p : pairs) {
    if (!two.targets.count(p.target)) continue;
    const SourcePlace place = place_of(root["second_targets"][p.target].node()->source());
    if (p.keys->empty())
      issues.push_back({place, std::string("the target ") + p.target + " needs its keys: " + p.group});
    if (!f.spec.targets.count(p.target) || p.base_keys->empty())
      issues.push_back({place, std::string("the target ") + p.target +
                                   " is reached together with the same one at the base: it needs [targets] " +
                                   p.target + " and " + p.base_group});
  }
  for (const auto& [key, tol] : two.tolerance)
    if (!two.targets.count(key))
      issues.push_back({place_of(root["second_tolerance"][key].node()->source()),
                        "tolerance '" + key + "' has no target in [second_targets]"});
  std::map<std::string, std::string> group_of;
  const std::pair<const char*, const std::vector<std::string>*> all[] = {
      {"calibrate.modulus_keys", &f.spec.modulus_keys},   {"calibrate.ratio_keys", &f.spec.ratio_keys},
      {"calibrate.strength_keys", &f.spec.strength_keys}, {"calibrate.std_keys", &f.spec.std_keys},
      {"second.modulus_keys", &two.modulus_keys},         {"second.strength_keys", &two.strength_keys}};
  for (const auto& [name, keys] : all)
    for (const std::string& k : *keys) {
      const auto [it, fresh] = group_of.emplace(k, name);
      if (fresh || it->second == name) continue;
      const std::string table(name, std::strchr(name, '.') - name), list(std::strchr(name, '.') + 1);
      const toml::node* n = root[table][list].node();
      issues.push_back({n ? place_of(n->source()) : SourcePlace{},
                        "'" + k + "' is in " + it->second + " and " + name + ": a key belongs to one group"});
    }
}
}  // namespace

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
  check_second_orientation(root, f, issues);
  if (!issues.empty()) refuse_issues(issues, source);
  for (const auto& [key, value] : spec.targets) spec.tolerance.emplace(key, default_tolerance(key));
  for (const auto& [key, value] : spec.second.targets)
    spec.second.tolerance.emplace(key, default_tolerance(key));
  if (!std::isnan(f.second_dip_deg)) spec.second.at = {{"joint.dip_deg", f.second_dip_deg}};
  spec.source = source;
  spec.base = load_base_with_set(file, f.base, root);
  return std::move(spec);
}

CalibrationResult run_calibration(const CalibrationSpec& spec, const std::filesystem::path& out_dir) {
  check_output_folder(out_dir);  // refused before the first evaluation, not after the last
  const KeptRuns kept(out_dir / "kept_runs", spec.resume);
  std::map<std::string, double> start;
  for (const auto* v : {&spec.modulus_keys, &spec.ratio_keys, &spec.strength_keys, &spec.std_keys,
                        &spec.second.modulus_keys, &spec.second.strength_keys})
    for (const auto& k : *v) start[k] = number_in_scenario(spec.base, k);
  const CalibrationOutcome out = calibrate(
      spec, start, [&](const Overrides& set) { return evaluate(spec, set, kept); },
      [&](const CalibrationStep& st) {
        std::printf("%-10s runs %3d  E x%.3f  ratio x%.3f  strength x%.3f  std/mean %.3f", st.step.c_str(),
                    st.runs, st.e_scale, st.ratio_scale, st.strength_scale, st.std_fraction);
        if (!spec.second.targets.empty())
          std::printf("  second: E x%.3f  strength x%.3f", st.second_e_scale, st.second_strength_scale);
        std::printf("  ->");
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
    if (!spec.second.targets.empty()) {
      j["second_e_scale"] = st.second_e_scale;
      j["second_strength_scale"] = st.second_strength_scale;
    }
    for (const auto& [k, v] : st.got) j[k] = v;
    log.push_back(j);
  }
  nlohmann::json j = {{"name", spec.name},          {"reached", res.reached},
                      {"runs", res.runs},           {"seeds", spec.seeds},
                      {"targets", spec.targets},    {"tolerance", spec.tolerance},
                      {"achieved", res.achieved},   {"parameters", res.parameters},
                      {"unreached", res.unreached}, {"log", log}};
  if (!spec.second.targets.empty())
    j["second"] = {
        {"at", spec.second.at}, {"targets", spec.second.targets}, {"tolerance", spec.second.tolerance}};
  write_file_atomic(out_dir / "calibration.json", j.dump(2) + "\n");
  res.taken = kept.taken();
  Scenario best = with_overrides(spec.base, out.parameters, spec.source + " (calibrated)");
  best.name = spec.name;
  write_file_atomic(out_dir / "calibrated.toml", scenario_to_toml(best));
  return res;
}

CLI::App* add_calibrate(CLI::App& app, CalibrateArgs& a) {
  auto* calibrate =
      app.add_subcommand("calibrate", "The paper's calibration sequence (section 4.3) to targets in a file");
  calibrate
      ->add_option("file", a.file, "Calibration file ([calibrate], [targets], [tolerance], [second], [set])")
      ->required();
  calibrate->add_option("--out", a.out, "Output folder (default: captures/<name>)");
  calibrate->add_flag(
      "--resume", a.resume,
      "Take the runs a stopped calibration kept in OUT/kept_runs instead of running them again");
  return calibrate;
}

int calibrate_command(const CalibrateArgs& a) {
  CalibrationSpec spec = load_calibration(a.file);
  spec.resume = a.resume;
  const std::filesystem::path dir =
      a.out.empty() ? std::filesystem::path("captures") / spec.name : std::filesystem::path(a.out);
  const CalibrationResult r = run_calibration(spec, dir);
  std::printf("calibration %s: %s after %d runs (%d taken from the kept runs); results in %s\n",
              spec.name.c_str(), r.reached ? "every target reached" : "NOT every target reached", r.runs,
              r.taken, dir.string().c_str());
  for (const auto& k : r.unreached) {
    const bool second = k.starts_with("second.");
    const double target = second ? spec.second.targets.at(k.substr(7)) : spec.targets.at(k);
    std::printf("  not reached: %s (got %.4g, target %.4g)\n", k.c_str(), r.achieved.at(k), target);
  }
  return r.reached ? 0 : 3;
}

}  // namespace bpm2d
