// Loading a scenario: read the file, apply the keys through the schema (scenario_schema.cpp), then
// the checks that need several keys at once. Any problem throws ScenarioError listing every problem
// found, one per line, each as "file:line:col: message"; a half-read scenario is never returned.
#include "scenario/scenario.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <initializer_list>
#include <numbers>
#include <sstream>
#include <system_error>
#include <vector>

#include "lab/format.h"
#include "lab/input_file.h"
#include "scenario/scenario_schema.h"

namespace bpm2d {
namespace {

constexpr double kMinSizeOverRmax = 10.0;    ///< a specimen at least 10 particles across
constexpr double kMaxParticles = 2'000'000;  ///< beyond this a run is a mistake, not a study
constexpr double kMinParticles = 20;

/// The place of the first of `keys` that the file gave (a cross-field error names that line).
SourcePlace first_given(const ScenarioKeysRead& r, std::initializer_list<const char*> keys) {
  for (const char* k : keys) {
    if (const auto it = r.given.find(k); it != r.given.end()) return it->second;
  }
  return {};
}

bool is_given(const ScenarioKeysRead& r, const char* key) { return r.given.count(key) != 0; }

/// More joint planes than this across a specimen is a spacing written in the wrong unit.
constexpr double kMaxJointPlanes = 1000.0;

}  // namespace

namespace {

/// The specimen: wide enough for its particles, and a particle count the solver can take.
void check_specimen_size(ScenarioKeysRead& r) {
  const Scenario& s = r.scenario;
  const SpecimenSettings& g = s.specimen;
  const double rmax = g.rmin * g.rmax_over_rmin;
  const bool disk = g.shape == SpecimenShape::Disk;

  // At least kMinSizeOverRmax x Rmax across in each direction.
  struct Dim {
    const char* key;
    double value;
  };
  const std::vector<Dim> dims =
      disk ? std::vector<Dim>{{"specimen.diameter_mm", g.diameter}}
           : std::vector<Dim>{{"specimen.width_mm", g.width}, {"specimen.height_mm", g.height}};
  for (const Dim& d : dims) {
    if (d.value >= kMinSizeOverRmax * rmax) continue;
    const SourcePlace at = first_given(r, {d.key, "specimen.Rmin_mm", "specimen.Rmax_over_Rmin"});
    r.issues.push_back({at, "key '" + std::string(d.key) + "'" + (is_given(r, d.key) ? "" : " (default)") +
                                " must be at least " + format_number("%g", kMinSizeOverRmax) +
                                " x Rmax = " + significant(kMinSizeOverRmax * rmax * 1e3) +
                                " mm (Rmax = Rmin_mm x Rmax_over_Rmin = " + significant(g.rmin * 1e3) +
                                " x " + significant(g.rmax_over_rmin) + "), got " +
                                significant(d.value * 1e3)});
  }

  // Particle count: N = (1 - porosity) area / (pi E[R^2]), radii uniform in [Rmin, Rmax].
  const double area = disk ? std::numbers::pi * g.diameter * g.diameter / 4.0 : g.width * g.height;
  const double mean_r2 = (g.rmin * g.rmin + g.rmin * rmax + rmax * rmax) / 3.0;
  const double n = (1.0 - g.porosity) * area / (std::numbers::pi * mean_r2);
  if (n > kMaxParticles || n < kMinParticles) {
    const bool many = n > kMaxParticles;
    const SourcePlace at =
        first_given(r, {"specimen.Rmin_mm", disk ? "specimen.diameter_mm" : "specimen.width_mm",
                        "specimen.height_mm", "specimen.Rmax_over_Rmin", "specimen.porosity"});
    const std::string size =
        disk ? significant(g.diameter * 1e3) + " mm disk"
             : significant(g.width * 1e3) + " x " + significant(g.height * 1e3) + " mm specimen";
    r.issues.push_back({at, "key 'specimen.Rmin_mm' = " + significant(g.rmin * 1e3) + " gives about " +
                                format_number(n < 1e7 ? "%.0f" : "%.3g", n) + " particles in a " + size +
                                " (estimate (1 - porosity) area / (pi E[R^2])); " +
                                (many ? "more than 2,000,000: raise specimen.Rmin_mm or shrink the specimen"
                                      : "fewer than 20: lower specimen.Rmin_mm or enlarge the specimen")});
  }
}

/// Flaws, strength distributions, clumps and joint planes that can be drawn as asked.
void check_materials_and_geometry(ScenarioKeysRead& r) {
  const Scenario& s = r.scenario;
  const SpecimenSettings& g = s.specimen;
  const bool disk = g.shape == SpecimenShape::Disk;

  // Flaws: one bond cannot be both an open crack and random damage.
  if (s.flaws.open_fraction + s.flaws.damage_fraction >= 1.0) {
    const SourcePlace at = first_given(r, {"flaws.damage_fraction", "flaws.open_fraction"});
    r.issues.push_back({at, "keys 'flaws.open_fraction' + 'flaws.damage_fraction' = " +
                                significant(s.flaws.open_fraction + s.flaws.damage_fraction) +
                                " must stay below 1 (they take different bonds)"});
  }

  // A strength cut must lie below the mean, or (nearly) every draw would be redrawn.
  struct Cut {
    const char* section;
    const MaterialSettings& m;
  };
  for (const Cut& c : {Cut{"material", s.material}, Cut{"clump_material", s.clump_material},
                       Cut{"joint_material", s.joint_material}}) {
    for (const auto& [name, st] :
         {std::pair{"pb_tensile", &c.m.pb_tensile}, std::pair{"pb_shear", &c.m.pb_shear}}) {
      if (st->min < st->mean) continue;
      const std::string min_key = std::string(c.section) + "." + name + "_min_MPa";
      const std::string mean_key = std::string(c.section) + "." + name + "_MPa";
      const SourcePlace at = first_given(r, {min_key.c_str(), mean_key.c_str()});
      r.issues.push_back({at, "key '" + min_key + "' = " + significant(st->min / 1e6) + " must be below '" +
                                  mean_key + "' = " + significant(st->mean / 1e6) +
                                  " (the mean of the strength distribution)"});
    }
  }

  // Clumps and joint planes whose geometry cannot be built as asked. A value drawn uniform in
  // [mean - spread, mean + spread] (mm keys) needs its spread below its mean.
  const auto spread_below_mean = [&](const char* spread_key, double spread, const char* mean_key, double mean,
                                     const char* what) {
    if (spread < mean) return;
    r.issues.push_back({first_given(r, {spread_key, mean_key}),
                        "key '" + std::string(spread_key) + "' = " + significant(spread * 1e3) +
                            " must be below '" + mean_key + "' = " + significant(mean * 1e3) + " (" + what +
                            " are drawn in [mean - spread, mean + spread])"});
  };
  if (s.clumps.content > 0.0) {
    const ClumpSettings& c = s.clumps;
    spread_below_mean("clump.radius_spread_mm", c.radius_spread, "clump.radius_mm", c.radius, "radii");
    if (c.radius < g.rmin) {
      const SourcePlace at = first_given(r, {"clump.radius_mm", "specimen.Rmin_mm"});
      r.issues.push_back({at, "key 'clump.radius_mm' = " + significant(c.radius * 1e3) +
                                  " is below 'specimen.Rmin_mm' = " + significant(g.rmin * 1e3) +
                                  ": a clump smaller than one particle holds no grain"});
    }
  }
  if (s.joints.enabled) {
    const JointSettings& j = s.joints;
    spread_below_mean("joint.spacing_spread_mm", j.spacing_spread, "joint.spacing_mm", j.spacing, "spacings");
    const double extent = disk ? g.diameter : std::hypot(g.width, g.height);
    if (extent / j.spacing > kMaxJointPlanes) {
      const SourcePlace at = first_given(r, {"joint.spacing_mm"});
      r.issues.push_back({at, "key 'joint.spacing_mm' = " + significant(j.spacing * 1e3) +
                                  " would cut the specimen with about " +
                                  format_number("%.0f", extent / j.spacing) + " planes, more than " +
                                  format_number("%.0f", kMaxJointPlanes) + " (is it in mm?)"});
    }
  }
}

/// The test and its specimen: each procedure loads the shape it is made for.
void check_procedure(ScenarioKeysRead& r) {
  const Scenario& s = r.scenario;
  const bool disk = s.specimen.shape == SpecimenShape::Disk;
  // The procedure needs its specimen: a Brazilian test loads a disk across a diameter, a uniaxial
  // test a rectangle between its short sides.
  const bool brazilian = s.test.kind == TestKind::Brazilian;
  if (brazilian != disk) {
    const SourcePlace at = first_given(r, {"test.kind", "specimen.shape"});
    r.issues.push_back(
        {at, std::string("key 'test.kind' = ") +
                 (brazilian                          ? "\"brazilian\" needs specimen.shape = \"disk\""
                  : s.test.kind == TestKind::Biaxial ? "\"biaxial\" needs specimen.shape = \"rectangle\""
                                                     : "\"uniaxial\" needs specimen.shape = \"rectangle\"") +
                 ", got \"" + (disk ? "disk" : "rectangle") + "\""});
  }
  const bool biaxial = s.test.kind == TestKind::Biaxial;
  if (s.test.confining_stress > 0.0 && !biaxial) {
    const SourcePlace at = first_given(r, {"test.confining_stress_MPa"});
    r.issues.push_back(
        {at, "key 'test.confining_stress_MPa' = " + significant(s.test.confining_stress / 1e6) +
                 ": only a biaxial test (test.kind = \"biaxial\") has lateral walls to confine it"});
  }
  const double jaw = s.test.jaw_radius_ratio;
  if (jaw > 0.0 && (!brazilian || jaw <= 1.0)) {
    const SourcePlace at = first_given(r, {"test.jaw_radius_ratio"});
    r.issues.push_back(
        {at,
         "key 'test.jaw_radius_ratio' = " + significant(jaw) +
             (brazilian
                  ? ": a jaw must be wider than the disk it holds (0: flat platens, or above 1; ISRM: 1.5)"
                  : ": curved jaws load a Brazilian disk; a uniaxial test has flat platens (0)")});
  }
  const double arc = s.test.loading_arc_deg;
  if (arc > 0.0 && (!brazilian || jaw > 0.0)) {
    const SourcePlace at = first_given(r, {"test.loading_arc_deg"});
    r.issues.push_back(
        {at,
         "key 'test.loading_arc_deg' = " + significant(arc) +
             (brazilian
                  ? ": a Brazilian disk is loaded by jaws or by arcs, not both (test.jaw_radius_ratio = 0)"
                  : ": loading arcs load a Brazilian disk; a uniaxial test has flat platens (0)")});
  }
}

}  // namespace

void check_whole_scenario(ScenarioKeysRead& r) {
  check_specimen_size(r);
  check_materials_and_geometry(r);
  check_procedure(r);
}

Scenario checked_scenario(ScenarioKeysRead r, const std::string& source_name) {
  if (r.issues.empty()) check_whole_scenario(r);  // cross-field checks only on values that passed their own
  if (!r.issues.empty()) refuse_issues(r.issues, source_name);
  r.scenario.source = source_name;
  return std::move(r.scenario);
}

Scenario load_scenario_string(const std::string& text, const std::string& source_name) {
  ScenarioKeysRead r = read_scenario_keys(text, source_name);
  for (const auto& [key, place] : r.given) r.scenario.key_lines[key] = place.line;
  return checked_scenario(std::move(r), source_name);
}

Scenario with_overrides(const Scenario& base, const std::vector<std::pair<std::string, double>>& set,
                        const std::string& source_name) {
  ScenarioKeysRead r = keys_read_from(base);
  r.issues = set_scenario_numbers(r.scenario, set);
  return checked_scenario(std::move(r), source_name);
}

Scenario load_scenario_file(const std::filesystem::path& file) {
  std::string text;
  try {
    text = read_input_file(file, "scenario file");
  } catch (const InputError& e) {
    throw ScenarioError(e.what());
  }
  Scenario s = load_scenario_string(text, file.string());
  // An empty file (or one of comments) would run every default silently: a scenario names what it
  // changes, and a run of the defaults is a built-in name (`bpm2d scenarios`).
  if (s.key_lines.empty())
    throw ScenarioError(file.string() +
                        ": the scenario file holds no keys (it is empty or only comments); "
                        "write the keys it changes (`bpm2d keys` lists them), or give a built-in "
                        "scenario's name (`bpm2d scenarios`)");
  return s;
}

Scenario builtin_scenario(const std::string& name) {
  std::string names;
  for (const auto& [n, text] : embedded_scenarios()) {
    if (n == name) return load_scenario_string(std::string(text), "<builtin:" + name + ">");
    names += (names.empty() ? "" : ", ") + std::string(n);
  }
  throw ScenarioError("no built-in scenario '" + name + "' (built-in: " + names + ")");
}

Scenario resolve_scenario(const std::string& arg) {
  // With no scenario: the calibrated DanBa schist, sample 1 (the paper's own model).
  if (arg.empty()) return builtin_scenario("danba_calibrated_sample1_ucs");
  if (std::filesystem::exists(arg)) return load_scenario_file(arg);
  if (arg.find('/') == std::string::npos && arg.find(".toml") == std::string::npos)
    return builtin_scenario(arg);
  throw ScenarioError("cannot open scenario file '" + arg + "'");
}

}  // namespace bpm2d
