// Key-value targets files (`bpm2d loop --targets`): the laboratory's key values of a test, each
// named with its unit (peak_strength_MPa, closure_strain_pct, ...), read by the key engine of
// scenario/key_table.h as every input file is.
#include <toml++/toml.h>

#include <cmath>

#include "app/loop.h"
#include "lab/format.h"
#include "scenario/key_table.h"

namespace bpm2d {

namespace {

/// A targets file as read.
struct TargetsFile {
  KeyTargets targets;
  std::string name, source, scenario;
};

using schema::Alias;

/// A stress target in MPa (E in GPa), with the other stress units as aliases.
schema::Key<TargetsFile> stress_key(const std::string& base, const std::string& unit, int pow10,
                                    std::string doc, double KeyTargets::*field) {
  std::vector<Alias> aliases;
  for (const Alias& a :
       {Alias{"_Pa", 0, "Pa"}, Alias{"_kPa", 3, "kPa"}, Alias{"_MPa", 6, "MPa"}, Alias{"_GPa", 9, "GPa"}})
    if (a.unit != unit) aliases.push_back({base + a.name, a.pow10, a.unit});
  auto k = schema::real_key<TargetsFile>(
      base + "_" + unit, unit, pow10, schema::above(0),
      std::move(doc), [field](auto& f) -> auto& { return f.targets.*field; }, aliases);
  k.default_text = "none";
  return k;
}

/// A strain target as a fraction, in percent or microstrain as aliases.
schema::Key<TargetsFile> strain_key(const std::string& base, std::string doc, double KeyTargets::*field) {
  auto k =
      schema::real_key<TargetsFile>(base, "fraction", 0, schema::above(0),
                                    std::move(doc), [field](auto& f) -> auto& { return f.targets.*field; },
                                    {{base + "_pct", -2, "percent"},
                                     {base + "_percent", -2, "percent"},
                                     {base + "_microstrain", -6, "microstrain"}});
  k.default_text = "none";
  return k;
}

const schema::KeyTable<TargetsFile>& targets_table() {
  using F = TargetsFile;
  static const schema::KeyTable<TargetsFile> table(
      [] {
        std::vector<schema::Key<F>> t{
            schema::text_key<F>("name", "the targets' name", BPM2D_KEY_FIELD(name)),
            schema::text_key<F>("source", "where the values come from", BPM2D_KEY_FIELD(source)),
            schema::text_key<F>("scenario", "the scenario the loop starts from (a name or a path)",
                                BPM2D_KEY_FIELD(scenario)),
            stress_key("peak_strength", "MPa", 6, "the peak strength", &KeyTargets::peak_stress),
            stress_key("crack_initiation", "MPa", 6, "the crack initiation stress",
                       &KeyTargets::crack_initiation_stress),
            stress_key("crack_damage", "MPa", 6, "the crack damage stress", &KeyTargets::crack_damage_stress),
            stress_key("youngs_modulus", "GPa", 9, "Young's modulus", &KeyTargets::youngs_modulus),
            strain_key("closure_strain", "the axial strain at the end of crack closure (Martin's region I)",
                       &KeyTargets::closure_strain),
            strain_key("peak_strain", "the axial strain at the peak", &KeyTargets::peak_strain),
            schema::real_key<F>(
                "poisson_ratio", "-", 0, schema::any_value(), "Poisson's ratio",
                [](auto& f) -> auto& { return f.targets.poisson_ratio; }),
        };
        t.back().default_text = "none";
        return t;
      }(),
      {}, " (`bpm2d keys` lists a targets file's keys)");
  return table;
}

}  // namespace

std::string targets_keys_markdown() {
  return "\n### Targets files (`bpm2d loop --targets`)\n\n" +
         schema::keys_markdown(targets_table().keys(), TargetsFile{});
}

KeyTargets read_key_targets(const std::filesystem::path& file, std::string* scenario) {
  const std::string src = file.string();
  const toml::table root = parse_toml_file(file, "targets file");
  TargetsFile f;
  std::vector<ScenarioIssue> issues;
  targets_table().read(root, f, issues);
  // Each value as the file gave it, for the report: "peak_strength_MPa = 26.05 (MPa)".
  for (const auto& [key, node] : root) {
    const std::string name(key.str());
    const auto found = targets_table().reader().find(name);
    const std::optional<double> v = node.value<double>();
    if (!found || targets_table().reader().key(found->first).kind != schema::Kind::Real || !v) continue;
    const schema::KeyInfo& k = targets_table().reader().key(found->first);
    const std::string unit = found->second ? found->second->unit : k.unit == "-" ? "no unit" : k.unit;
    f.targets.notes.push_back(name + " = " + significant(*v, 6) + " (" + unit + ")");
  }
  if (issues.empty() && f.targets.notes.empty())
    issues.push_back({{}, "no target keys (`bpm2d keys` lists them: peak_strength_MPa, ...)"});
  if (!issues.empty()) refuse_issues(issues, src);
  if (scenario && root.contains("scenario")) *scenario = f.scenario;
  f.targets.source = src;
  return f.targets;
}

}  // namespace bpm2d
