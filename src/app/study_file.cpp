// Reading study files (app/study.h load_study), the base scenario they name, and `--set`
// assignments: every refusal names the file, line and key.
#include <toml++/toml.h>

#include <algorithm>
#include <sstream>

#include "app/run.h"
#include "app/scenario_schema.h"
#include "app/study.h"
#include "app/toml_file.h"
#include "lab/summary_metrics.h"

namespace bpm2d {

namespace {

[[noreturn]] void fail(const std::string& msg) { throw ScenarioError(msg); }

/// Sets a dotted key path ("joint.dip_deg") in a TOML table, creating the section if needed.
void set_path(toml::table& t, const std::string& path, const toml::node& value) {
  const auto dot = path.find('.');
  if (dot == std::string::npos) {
    t.insert_or_assign(path, value);
    return;
  }
  const std::string sec = path.substr(0, dot), key = path.substr(dot + 1);
  if (!t.contains(sec)) t.insert(sec, toml::table{});
  t[sec].as_table()->insert_or_assign(key, value);
}

}  // namespace

Scenario load_base_scenario(const std::filesystem::path& referring_file, const std::string& base) {
  const std::filesystem::path beside = referring_file.parent_path() / base;
  if (std::filesystem::exists(beside)) return load_scenario_file(beside);
  if (std::filesystem::exists(base)) return load_scenario_file(base);
  return builtin_scenario(base);
}

namespace {

/// The [study] table of a study file, read key by key; every refusal names the file, line and key.
struct StudyTable {
  const toml::table* st;
  std::string source;

  std::string string_of(const char* key, bool required) const {
    const toml::node* n = st->get(key);
    if (!n) {
      if (required) fail(toml_place(source, st->source()) + "[study] needs '" + key + "'");
      return {};
    }
    if (!n->is_string()) fail(toml_place(source, n->source()) + "key 'study." + key + "' must be a string");
    return **n->as_string();
  }
  std::vector<std::string> strings_of(const char* key, bool required) const {
    std::vector<std::string> out;
    const toml::node* n = st->get(key);
    if (!n) {
      if (required) fail(toml_place(source, st->source()) + "[study] needs '" + key + "'");
      return out;
    }
    const toml::array* a = n->as_array();
    if (!a) fail(toml_place(source, n->source()) + "key 'study." + key + "' must be an array of strings");
    for (const auto& e : *a) {
      if (!e.is_string()) fail(toml_place(source, e.source()) + "key 'study." + key + "' must hold strings");
      out.push_back(**e.as_string());
    }
    return out;
  }
  std::vector<double> numbers_of(const char* key, bool required) const {
    std::vector<double> out;
    const toml::node* n = st->get(key);
    if (!n) {
      if (required) fail(toml_place(source, st->source()) + "[study] needs '" + key + "'");
      return out;
    }
    const toml::array* a = n->as_array();
    if (!a || a->empty())
      fail(toml_place(source, n->source()) + "key 'study." + key + "' must be a non-empty array of numbers");
    for (const auto& e : *a) {
      if (auto d = e.value<double>())
        out.push_back(*d);
      else
        fail(toml_place(source, e.source()) + "key 'study." + key + "' must hold numbers");
    }
    return out;
  }
  std::int64_t int_of(const char* key, std::int64_t dflt, std::int64_t lo) const {
    const toml::node* n = st->get(key);
    if (!n) return dflt;
    if (!n->is_integer())
      fail(toml_place(source, n->source()) + "key 'study." + key + "' must be an integer");
    const std::int64_t v = **n->as_integer();
    if (v < lo)
      fail(toml_place(source, n->source()) + "key 'study." + key + "' must be >= " + std::to_string(lo));
    return v;
  }

  /// `x_rows`: one array per point, one number per x key; the first column is the x axis.
  void x_rows(const toml::node* rows, StudySpec& spec) const {
    if (const toml::node* xv = st->get("x_values"))
      fail(toml_place(source, xv->source()) + "give either 'study.x_values' or 'study.x_rows', not both");
    const toml::array* a = rows->as_array();
    if (!a || a->empty())
      fail(toml_place(source, rows->source()) +
           "key 'study.x_rows' must be a non-empty array of arrays of numbers");
    for (const auto& r : *a) {
      const toml::array* ra = r.as_array();
      if (!ra || ra->size() != spec.x_keys.size())
        fail(toml_place(source, r.source()) + "each row of 'study.x_rows' must hold one number per x key (" +
             std::to_string(spec.x_keys.size()) + ")");
      std::vector<double> row;
      for (const auto& e : *ra) {
        if (auto d = e.value<double>())
          row.push_back(*d);
        else
          fail(toml_place(source, e.source()) + "key 'study.x_rows' must hold numbers");
      }
      spec.x_values.push_back(row.front());
      spec.x_rows.push_back(std::move(row));
    }
  }
};

}  // namespace

StudySpec load_study(const std::filesystem::path& file) {
  StudySpec spec;
  spec.source = file.string();
  const toml::table root = parse_toml_file(file, "study file");
  const std::vector<std::string> known_keys = scenario_keys();
  auto check_key = [&](const std::string& k, const toml::source_region& at) {
    if (std::find(known_keys.begin(), known_keys.end(), k) == known_keys.end())
      fail(toml_place(spec.source, at) + "study sets '" + k +
           "', which is not a scenario key (see `bpm2d keys`)");
  };
  for (auto&& [k, v] : root) {
    if (k.str() != "study" && k.str() != "set")
      fail(toml_place(spec.source, v.source()) + "unknown section '" + std::string(k.str()) +
           "' (a study file has [study] and [set])");
  }
  const toml::table* st = root["study"].as_table();
  if (!st) fail(spec.source + ": missing [study] section");
  const StudyTable table{st, spec.source};
  static const std::vector<std::string> study_keys = {
      "name",     "base",   "seeds",   "first_seed",  "jobs",          "metrics",      "x_keys",
      "x_values", "x_rows", "x_label", "series_keys", "series_values", "series_label", "keep_runs"};
  for (auto&& [k, v] : *st)
    if (std::find(study_keys.begin(), study_keys.end(), std::string(k.str())) == study_keys.end())
      fail(toml_place(spec.source, v.source()) + "unknown key 'study." + std::string(k.str()) + "'");

  spec.name = table.string_of("name", true);
  const std::string base = table.string_of("base", true);
  spec.seeds = static_cast<int>(table.int_of("seeds", 10, 1));
  spec.first_seed = static_cast<std::uint64_t>(table.int_of("first_seed", 1, 0));
  spec.jobs = static_cast<int>(table.int_of("jobs", 2, 1));
  spec.metrics = table.strings_of("metrics", true);
  spec.x_keys = table.strings_of("x_keys", true);
  if (const toml::node* rows = st->get("x_rows")) {
    table.x_rows(rows, spec);
  } else {
    spec.x_values = table.numbers_of("x_values", true);
  }
  spec.x_label = table.string_of("x_label", false);
  spec.series_keys = table.strings_of("series_keys", false);
  spec.series_values = table.numbers_of("series_values", !spec.series_keys.empty());
  spec.series_label = table.string_of("series_label", false);
  if (const toml::node* n = st->get("keep_runs")) {
    if (!n->is_boolean())
      fail(toml_place(spec.source, n->source()) + "key 'study.keep_runs' must be true or false");
    spec.keep_runs = **n->as_boolean();
  }
  for (const auto& k : spec.x_keys) check_key(k, st->get("x_keys")->source());
  for (const auto& k : spec.series_keys) check_key(k, st->get("series_keys")->source());

  // The base: a file beside the study file, else a built-in scenario.
  const Scenario b = load_base_scenario(file, base);
  toml::table t = toml::parse(scenario_to_toml(b));
  if (const toml::table* set = root["set"].as_table()) {
    for (auto&& [k, v] : *set) {
      check_key(std::string(k.str()), v.source());
      set_path(t, std::string(k.str()), v);
    }
  }
  std::ostringstream text;
  text << t;
  spec.base = load_scenario_string(text.str(), spec.source + " (base with [set])");
  // Every metric must be one a summary gives (lab/summary_metrics.h).
  for (const auto& m : spec.metrics)
    if (find_summary_metric(m) == nullptr)
      fail(toml_place(spec.source, st->get("metrics")->source()) + unknown_summary_metric(m));
  return spec;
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
