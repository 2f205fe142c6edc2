// Reading study files (app/study.h load_study), the base scenario they name, and `--set`
// assignments: every refusal names the file, line and key.
#include <toml++/toml.h>

#include <algorithm>
#include <sstream>

#include "app/run.h"
#include "app/study.h"
#include "lab/summary_metrics.h"
#include "scenario/key_table.h"
#include "scenario/scenario_schema.h"

namespace bpm2d {

Scenario load_base_scenario(const std::filesystem::path& referring_file, const std::string& base) {
  const std::filesystem::path beside = referring_file.parent_path() / base;
  if (std::filesystem::exists(beside)) return load_scenario_file(beside);
  if (std::filesystem::exists(base)) return load_scenario_file(base);
  return builtin_scenario(base);
}

namespace {

/// A study file as read: the study and the name of its base scenario.
struct StudyFile {
  StudySpec spec;
  std::string base;
};

std::string check_metrics(const std::vector<std::string>& metrics) {
  for (const std::string& m : metrics)
    if (find_summary_metric(m) == nullptr) return "holds " + unknown_summary_metric(m);
  return {};
}

const schema::KeyTable<StudyFile>& study_table() {
  using schema::at_least;
  using F = StudyFile;
  static const schema::KeyTable<StudyFile> table(
      {
          required(schema::text_key<F>("study.name", "the study's name (names its output folder)",
                                       BPM2D_KEY_FIELD(spec.name), check_scenario_name, "[A-Za-z0-9_-]+")),
          required(
              schema::text_key<F>("study.base",
                                  "the base scenario: a file beside the study file, a path, or a built-in "
                                  "scenario's name",
                                  BPM2D_KEY_FIELD(base))),
          schema::integer_key<F>("study.seeds", at_least(1), "seeds per point", BPM2D_KEY_FIELD(spec.seeds)),
          schema::integer_key<F>("study.first_seed", at_least(0), "the first seed",
                                 BPM2D_KEY_FIELD(spec.first_seed)),
          schema::integer_key<F>("study.jobs", at_least(1), "runs at a time, one thread each",
                                 BPM2D_KEY_FIELD(spec.jobs)),
          required(schema::text_list_key<F>("study.metrics", "summary metrics to average (`bpm2d metrics`)",
                                            BPM2D_KEY_FIELD(spec.metrics), check_metrics, "metric names")),
          required(schema::text_list_key<F>("study.x_keys", "the scenario keys the x axis sets",
                                            BPM2D_KEY_FIELD(spec.x_keys), check_scenario_keys,
                                            "scenario keys")),
          schema::real_list_key<F>("study.x_values", "the x axis: one value per point, set to every x key",
                                   BPM2D_KEY_FIELD(spec.x_values)),
          schema::real_rows_key<F>("study.x_rows",
                                   "one array per point, one number per x key (first: the x axis)",
                                   BPM2D_KEY_FIELD(spec.x_rows)),
          schema::text_key<F>("study.x_label", "the x axis's label", BPM2D_KEY_FIELD(spec.x_label)),
          schema::text_list_key<F>("study.series_keys", "the scenario keys each curve sets",
                                   BPM2D_KEY_FIELD(spec.series_keys), check_scenario_keys, "scenario keys"),
          schema::real_list_key<F>("study.series_values", "one value per curve",
                                   BPM2D_KEY_FIELD(spec.series_values)),
          schema::text_key<F>("study.series_label", "the curves' label", BPM2D_KEY_FIELD(spec.series_label)),
          schema::bool_key<F>("study.keep_runs", "keep every run's files and draw its crack curves",
                              BPM2D_KEY_FIELD(spec.keep_runs)),
      },
      {"set"}, " (a study file has [study] and [set]; `bpm2d keys` lists the keys)");
  return table;
}

/// The cross-key rules of a [study] table, each placed at a key it names.
void check_study(const StudyFile& f, const toml::table& root, std::vector<ScenarioIssue>& issues) {
  const toml::node* study = root.get("study");
  const toml::table* st = study ? study->as_table() : nullptr;
  if (!st) return;
  const auto at = [st](const char* key) { return place_of(st->get(key)->source()); };
  const StudySpec& spec = f.spec;
  if (st->contains("x_values") && st->contains("x_rows"))
    issues.push_back({at("x_values"), "give either 'study.x_values' or 'study.x_rows', not both"});
  else if (!st->contains("x_values") && !st->contains("x_rows"))
    issues.push_back({place_of(st->source()), "[study] needs 'x_values' (or 'x_rows')"});
  if (const toml::array* rows = st->contains("x_rows") ? st->get("x_rows")->as_array() : nullptr)
    for (std::size_t i = 0; i < rows->size() && i < spec.x_rows.size(); ++i)
      if (spec.x_rows[i].size() != spec.x_keys.size()) {
        issues.push_back(
            {place_of((*rows)[i].source()), "each row of 'study.x_rows' must hold one number per x key (" +
                                                std::to_string(spec.x_keys.size()) + ")"});
        break;
      }
  if (!spec.series_keys.empty() && spec.series_values.empty())
    issues.push_back({at("series_keys"), "[study] gives 'series_keys' and needs 'series_values'"});
}

}  // namespace

std::string study_keys_markdown() {
  return "\n### Study files (`bpm2d study`): [study], and [set] with scenario keys\n\n" +
         schema::keys_markdown(study_table().keys(), StudyFile{});
}

StudySpec load_study(const std::filesystem::path& file) {
  const std::string source = file.string();
  const toml::table root = parse_toml_file(file, "study file");
  StudyFile f;
  std::vector<ScenarioIssue> issues;
  study_table().read(root, f, issues);
  if (issues.empty()) check_study(f, root, issues);
  if (!issues.empty()) refuse_issues(issues, source);
  StudySpec spec = std::move(f.spec);
  spec.source = source;
  for (const std::vector<double>& row : spec.x_rows) spec.x_values.push_back(row.front());

  spec.base = load_base_with_set(file, f.base, root);
  return spec;
}

Scenario load_base_with_set(const std::filesystem::path& file, const std::string& base,
                            const toml::table& root) {
  // The base: a file beside `file`, else a built-in scenario; [set] read onto it as a scenario
  // file's keys are, each refusal placed in `file`.
  ScenarioKeysRead r = keys_read_from(load_base_scenario(file, base));
  if (const toml::node* set = root.get("set")) {
    if (const toml::table* t = set->as_table())
      r.issues = set_scenario_keys(r.scenario, *t);
    else
      r.issues.push_back({place_of(set->source()),
                          "key 'set' must be a table (a [set] section), got " + toml_type_name(*set)});
    for (const auto& [path, line] : r.scenario.key_lines) r.given.emplace(path, SourcePlace{line, 0});
  }
  if (r.issues.empty()) check_whole_scenario(r);
  if (!r.issues.empty()) refuse_issues(r.issues, file.string());
  r.scenario.source = file.string() + " (base with [set])";
  return std::move(r.scenario);
}

Scenario with_assignments(const Scenario& s, const std::vector<std::string>& assignments) {
  if (assignments.empty()) return s;
  // Each KEY=VALUE becomes line i of a small TOML text, VALUE as the file would hold it (25, 7.5,
  // true, "text"); a VALUE that is no TOML value is taken as a string (flat_joint.scope=matrix). So
  // --set takes exactly what a file takes: seed=7.5 is refused, not rounded.
  std::string text, what;
  for (const auto& a : assignments) {
    const auto eq = a.find('=');
    const std::string key = eq == std::string::npos ? "" : a.substr(0, eq);
    const std::string value = eq == std::string::npos ? "" : a.substr(eq + 1);
    if (key.empty() || value.empty())
      throw ScenarioError("--set '" + a + "': expected KEY=VALUE, e.g. specimen.width_mm=25");
    if (key.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-.") !=
            std::string::npos ||
        key.front() == '.' || key.back() == '.' || key.find("..") != std::string::npos)
      throw ScenarioError("--set '" + a + "': '" + key +
                          "' is not a key path such as specimen.width_mm (`bpm2d keys`)");
    std::string literal = value;
    try {
      const toml::table one = toml::parse("v = " + value);
      if (one.size() != 1 || !one.contains("v")) literal = toml_string(value);
    } catch (const toml::parse_error&) {
      literal = toml_string(value);
    }
    text += key + " = " + literal + "\n";
    what += (what.empty() ? "" : ", ") + a;
  }
  // Read onto the scenario as a file's keys are read onto the defaults: line i is assignment i,
  // so a refused one is named by its argument (a PFC alias sets its canonical key).
  ScenarioKeysRead r = read_scenario_keys(text, "--set", s);
  if (r.issues.empty()) check_whole_scenario(r);
  if (!r.issues.empty()) {
    std::string message;
    for (const ScenarioIssue& issue : r.issues) {
      // Line i is assignment i; an issue at no place (a key of the scenario's file) names them all.
      const std::size_t at = issue.place.line >= 1 ? issue.place.line - 1 : assignments.size();
      if (!message.empty()) message += "\n";
      message += "--set '" + (at < assignments.size() ? assignments[at] : what) + "': " + issue.message;
    }
    throw ScenarioError(message);
  }
  r.scenario.source = s.source + " with --set " + what;
  return std::move(r.scenario);
}

}  // namespace bpm2d
