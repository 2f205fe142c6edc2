// Scenario files: the built-ins load, bad keys are refused with file:line:col and the key, aliases,
// defaults, the cross-field guards, the round trip through scenario_to_toml and the key docs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include "scenario/scenario.h"
#include "scenario/scenario_schema.h"

namespace bpm2d {
namespace {

std::filesystem::path scenario_dir() {
#ifdef BPM2D_SOURCE_DIR
  return std::filesystem::path(BPM2D_SOURCE_DIR) / "assets" / "scenarios";
#else
  return std::filesystem::path(__FILE__).parent_path().parent_path() / "assets" / "scenarios";
#endif
}

/// The message of the ScenarioError that loading `text` throws ("" and a failure if none).
std::string error_of(const std::string& text, const std::string& source = "x.toml") {
  try {
    load_scenario_string(text, source);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a ScenarioError for:\n" << text;
  return {};
}

/// Field-wise equality of two scenarios (all fields but `source`), written out independently of
/// the schema table so that a field the table forgets shows up here.
void expect_same(const Scenario& a, const Scenario& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.description, b.description);
  EXPECT_EQ(a.flat_joint.scope, b.flat_joint.scope);
  EXPECT_EQ(a.flat_joint.elements, b.flat_joint.elements);
  EXPECT_EQ(a.seed, b.seed);
  const MaterialSettings &ma = a.material, &mb = b.material;
  EXPECT_EQ(ma.density, mb.density);
  EXPECT_EQ(ma.Ec, mb.Ec);
  EXPECT_EQ(ma.kn_ks, mb.kn_ks);
  EXPECT_EQ(ma.mu, mb.mu);
  EXPECT_EQ(ma.pb_Ec, mb.pb_Ec);
  EXPECT_EQ(ma.pb_kn_ks, mb.pb_kn_ks);
  EXPECT_EQ(ma.pb_lambda, mb.pb_lambda);
  EXPECT_EQ(ma.pb_tensile.mean, mb.pb_tensile.mean);
  EXPECT_EQ(ma.pb_tensile.std, mb.pb_tensile.std);
  EXPECT_EQ(ma.pb_shear.mean, mb.pb_shear.mean);
  EXPECT_EQ(ma.pb_shear.std, mb.pb_shear.std);
  EXPECT_EQ(ma.pb_softening, mb.pb_softening);
  const SpecimenSettings &ga = a.specimen, &gb = b.specimen;
  EXPECT_EQ(ga.shape, gb.shape);
  EXPECT_EQ(ga.width, gb.width);
  EXPECT_EQ(ga.height, gb.height);
  EXPECT_EQ(ga.diameter, gb.diameter);
  EXPECT_EQ(ga.rmin, gb.rmin);
  EXPECT_EQ(ga.rmax_over_rmin, gb.rmax_over_rmin);
  EXPECT_EQ(ga.porosity, gb.porosity);
  EXPECT_EQ(ga.isotropic_stress, gb.isotropic_stress);
  EXPECT_EQ(ga.isotropic_tolerance, gb.isotropic_tolerance);
  EXPECT_EQ(ga.bond_gap_ratio, gb.bond_gap_ratio);
  EXPECT_EQ(ga.min_contacts, gb.min_contacts);
  EXPECT_EQ(ga.remove_loose_grains, gb.remove_loose_grains);
  EXPECT_EQ(a.solver.damping, b.solver.damping);
  EXPECT_EQ(a.solver.dt_safety, b.solver.dt_safety);
  EXPECT_EQ(a.solver.dt, b.solver.dt);
  EXPECT_EQ(a.solver.mass_scale, b.solver.mass_scale);
  EXPECT_EQ(a.solver.fix_rotation, b.solver.fix_rotation);
  EXPECT_EQ(a.solver.threads, b.solver.threads);
  EXPECT_EQ(a.solver.parallel_min_particles, b.solver.parallel_min_particles);
  EXPECT_EQ(a.wall.kn_factor, b.wall.kn_factor);
  EXPECT_EQ(a.test.kind, b.test.kind);
  EXPECT_EQ(a.test.platen_velocity, b.test.platen_velocity);
  EXPECT_EQ(a.test.ramp_strain, b.test.ramp_strain);
  EXPECT_EQ(a.test.stop_fraction, b.test.stop_fraction);
  EXPECT_EQ(a.test.max_axial_strain, b.test.max_axial_strain);
  EXPECT_EQ(a.test.record_every, b.test.record_every);
  EXPECT_EQ(a.test.platen_friction, b.test.platen_friction);
  EXPECT_EQ(a.test.jaw_radius_ratio, b.test.jaw_radius_ratio);
  EXPECT_EQ(a.test.loading_arc_deg, b.test.loading_arc_deg);
  EXPECT_EQ(a.reference.lab_peak, b.reference.lab_peak);
  EXPECT_EQ(a.reference.lab_crack_damage_over_peak, b.reference.lab_crack_damage_over_peak);
  EXPECT_EQ(a.reference.paper_crack_damage_over_peak, b.reference.paper_crack_damage_over_peak);
  EXPECT_EQ(a.output.dir, b.output.dir);
}

double particle_estimate(const SpecimenSettings& g) {
  const double rmax = g.rmin * g.rmax_over_rmin;
  const double area =
      g.shape == SpecimenShape::Disk ? std::numbers::pi * g.diameter * g.diameter / 4 : g.width * g.height;
  const double mean_r2 = (g.rmin * g.rmin + g.rmin * rmax + rmax * rmax) / 3;
  return (1 - g.porosity) * area / (std::numbers::pi * mean_r2);
}

// --- the built-in scenario files ---

TEST(Scenario, BuiltinFilesLoad) {
  for (const char* stem : {"biotite_ucs", "quartz_ucs", "biotite_brazilian", "small_ucs"}) {
    const auto file = scenario_dir() / (std::string(stem) + ".toml");
    SCOPED_TRACE(file.string());
    Scenario s;
    ASSERT_NO_THROW(s = load_scenario_file(file));
    EXPECT_EQ(s.name, stem);  // the embedded name is the file stem
    EXPECT_EQ(s.source, file.string());
    EXPECT_EQ(s.specimen.rmax_over_rmin, 1.66);
    EXPECT_EQ(s.material.density, 3210.0);
  }
}

TEST(Scenario, BuiltinValuesFollowThePaperTables) {
  const Scenario b = load_scenario_file(scenario_dir() / "biotite_ucs.toml");
  EXPECT_EQ(b.material.Ec, 16.9e9);  // decimal unit scaling: exactly the double nearest 16.9e9
  EXPECT_EQ(b.material.pb_Ec, 16.9e9);
  EXPECT_EQ(b.material.kn_ks, 2.5);
  EXPECT_EQ(b.material.pb_tensile.mean, 30e6);
  EXPECT_EQ(b.material.pb_tensile.std, 8e6);
  EXPECT_EQ(b.material.pb_shear.mean, 30e6);
  EXPECT_EQ(b.specimen.rmin, 0.45e-3);
  EXPECT_EQ(b.specimen.width, 0.050);
  EXPECT_EQ(b.specimen.height, 0.100);
  EXPECT_EQ(b.test.kind, TestKind::Uniaxial);
  EXPECT_NEAR(particle_estimate(b.specimen), 3732, 200);  // the paper's 3,732 particles

  const Scenario q = load_scenario_file(scenario_dir() / "quartz_ucs.toml");
  EXPECT_EQ(q.material.Ec, 47.88e9);
  EXPECT_EQ(q.material.pb_kn_ks, 0.6);
  EXPECT_EQ(q.material.pb_tensile.mean, 60e6);
  EXPECT_EQ(q.material.pb_shear.std, 0.0);

  const Scenario z = load_scenario_file(scenario_dir() / "biotite_brazilian.toml");
  EXPECT_EQ(z.test.kind, TestKind::Brazilian);
  EXPECT_EQ(z.specimen.shape, SpecimenShape::Disk);
  EXPECT_EQ(z.specimen.diameter, 0.050);

  const Scenario small = load_scenario_file(scenario_dir() / "small_ucs.toml");
  EXPECT_EQ(small.seed, 7u);
  EXPECT_EQ(small.specimen.rmin, 0.25e-3);
  EXPECT_LE(particle_estimate(small.specimen), 700);
  EXPECT_GE(particle_estimate(small.specimen), 200);
}

// --- refusals ---

TEST(Scenario, MisspelledKeyNamesFileLineKeyAndSuggestion) {
  const auto file = std::filesystem::path(::testing::TempDir()) / "bpm2d_misspelled.toml";
  {
    std::ofstream out(file);
    out << "name = \"x\"\n[material]\nEc_Gpa = 16.9\n";
  }
  std::string msg;
  try {
    load_scenario_file(file);
    ADD_FAILURE() << "accepted a misspelled key";
  } catch (const ScenarioError& e) {
    msg = e.what();
  }
  std::filesystem::remove(file);
  EXPECT_NE(msg.find(file.string() + ":3:1:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("unknown key 'material.Ec_Gpa'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("did you mean 'material.Ec_GPa'?"), std::string::npos) << msg;
}

TEST(Scenario, SuggestionsLookInOtherSectionsAndAtSections) {
  // A key in the wrong section: suggested where it lives.
  EXPECT_NE(error_of("[material]\nRmin_mm = 0.3\n").find("did you mean 'specimen.Rmin_mm'"),
            std::string::npos);
  // A PFC-style misspelling of an alias.
  EXPECT_NE(error_of("[material]\nemodd = 1e9\n").find("'material.emod' (alias of 'material.Ec_GPa')"),
            std::string::npos);
  // An unknown section is an unknown key.
  const std::string sec = error_of("[materail]\nEc_GPa = 16.9\n");
  EXPECT_NE(sec.find("x.toml:1:2: unknown key 'materail'"), std::string::npos) << sec;
  EXPECT_NE(sec.find("did you mean 'material'"), std::string::npos) << sec;
  // Nothing near: no suggestion, but still refused.
  const std::string far = error_of("[solver]\nzzzzzzzzzzzz = 1\n");
  EXPECT_NE(far.find("unknown key 'solver.zzzzzzzzzzzz'"), std::string::npos) << far;
  EXPECT_EQ(far.find("did you mean"), std::string::npos) << far;
}

TEST(Scenario, WrongTypeIsRefused) {
  EXPECT_EQ(error_of("\n\n[material]\nEc_GPa = \"16.9\"\n"),
            "x.toml:4:1: key 'material.Ec_GPa' must be a number, got string");
  EXPECT_NE(error_of("seed = 1.5\n").find("key 'seed' must be an integer, got float"), std::string::npos);
  EXPECT_NE(error_of("[solver]\nfix_rotation = 1\n").find("must be a boolean (true or false), got integer"),
            std::string::npos);
  EXPECT_NE(error_of("material = 3\n").find("key 'material' must be a table"), std::string::npos);
}

TEST(Scenario, IntegerIsAcceptedWhereAFloatIsExpected) {
  const Scenario s = load_scenario_string("[material]\nEc_GPa = 17\n", "x.toml");
  EXPECT_EQ(s.material.Ec, 17e9);
}

TEST(Scenario, OutOfRangeIsRefused) {
  EXPECT_EQ(error_of("[material]\nEc_GPa = -1\n"), "x.toml:2:10: key 'material.Ec_GPa' must be > 0, got -1");
  EXPECT_NE(error_of("[specimen]\nRmax_over_Rmin = 0.9\n")
                .find("key 'specimen.Rmax_over_Rmin' must be >= 1, got 0.9"),
            std::string::npos);
  EXPECT_EQ(error_of("[specimen]\n\nporosity = 1.2\n"),
            "x.toml:3:12: key 'specimen.porosity' must be in (0, 1), got 1.2");
  EXPECT_NE(error_of("[specimen]\nmin_contacts = 7\n").find("must be in [0, 6], got 7"), std::string::npos);
  EXPECT_NE(error_of("[solver]\nthreads = 99999999999\n").find("must be <= 2147483647"), std::string::npos);
  EXPECT_NE(error_of("[material]\nemod = -5\n").find("key 'material.emod' must be > 0 Pa, got -5"),
            std::string::npos);
  EXPECT_NE(error_of("[material]\nEc_GPa = nan\n").find("finite"), std::string::npos);
  const std::string fast = error_of("[test]\nplaten_velocity_m_s = 5\n");
  EXPECT_NE(fast.find("must be in (0, 1], got 5"), std::string::npos) << fast;
  EXPECT_NE(fast.find("quasi-static"), std::string::npos) << fast;
  EXPECT_NE(error_of("name = \"my run\"\n").find("key 'name' may only hold"), std::string::npos);
}

TEST(Scenario, DuplicateViaAliasIsRefused) {
  EXPECT_EQ(error_of("[material]\nEc_GPa = 16.9\nkn_ks = 2.5\nemod = 16.9e9\n"),
            "x.toml:2:1: key 'material.Ec_GPa' given twice (also as alias 'emod' at line 4)");
  EXPECT_NE(error_of("[material]\npb_ten = 1e6\npb_nstrength = 2e6\n")
                .find("key 'material.pb_tensile_MPa' given twice (here as alias 'pb_ten', also as alias "
                      "'pb_nstrength' at line 3)"),
            std::string::npos);
}

TEST(Scenario, PfcAliasesGiveTheSameValues) {
  const Scenario paper = load_scenario_string(
      "[material]\nEc_GPa = 16.9\nkn_ks = 2.5\nmu = 0.1\npb_Ec_GPa = 16.9\npb_kn_ks = 2.5\n"
      "pb_lambda = 1.0\npb_tensile_MPa = 30\npb_shear_MPa = 30\n",
      "paper.toml");
  const Scenario pfc = load_scenario_string(
      "[material]\nemod = 16.9e9\nkratio = 2.5\nfric = 0.1\npb_emod = 16.9e9\npb_kratio = 2.5\n"
      "pb_rmul = 1.0\npb_ten = 30e6\npb_coh = 30e6\n",
      "pfc.toml");
  expect_same(paper, pfc);
  EXPECT_EQ(pfc.material.Ec, 16.9e9);
  const Scenario old = load_scenario_string("[material]\npb_nstrength = 3e7\npb_sstrength = 3e7\n", "o");
  EXPECT_EQ(old.material.pb_tensile.mean, 30e6);
  EXPECT_EQ(old.material.pb_shear.mean, 30e6);
}

TEST(Scenario, UnknownEnumValueIsRefused) {
  EXPECT_EQ(error_of("\n\n\n\n[test]\nkind = \"ucs\"\n"),
            "x.toml:6:8: key 'test.kind' must be one of \"uniaxial\", \"brazilian\", \"biaxial\", got "
            "\"ucs\"");
  EXPECT_NE(error_of("[specimen]\nshape = \"disc\"\n").find("did you mean \"disk\"?"), std::string::npos);
  EXPECT_EQ(error_of("[flat_joint]\nscope = \"mica\"\n"),
            "x.toml:2:9: key 'flat_joint.scope' must be one of \"none\", \"matrix\", \"matrix_interface\", "
            "\"all\", got \"mica\"");
  EXPECT_NE(
      error_of("[flat_joint]\nelements = 5\n").find("key 'flat_joint.elements' must be in [1, 4], got 5"),
      std::string::npos);
  EXPECT_NE(error_of("[test]\n\nplaten_friction = -0.2\n")
                .find("x.toml:3:19: key 'test.platen_friction' must be in [0, 10], got -0.2"),
            std::string::npos);
}

TEST(Scenario, CurvedJawsAreForABrazilianDiskAndWiderThanIt) {
  const std::string disk = "[specimen]\nshape = \"disk\"\n[test]\nkind = \"brazilian\"\n";
  EXPECT_NE(error_of(disk + "jaw_radius_ratio = 1.0\n")
                .find("x.toml:5:1: key 'test.jaw_radius_ratio' = 1: a jaw must be wider"),
            std::string::npos)
      << error_of(disk + "jaw_radius_ratio = 1.0\n");
  EXPECT_NE(error_of("[test]\njaw_radius_ratio = 1.5\n").find("curved jaws load a Brazilian disk"),
            std::string::npos);
  EXPECT_NO_THROW(load_scenario_string(disk + "jaw_radius_ratio = 1.5\n", "x.toml"));
}

TEST(Scenario, LoadingArcsAreForABrazilianDiskWithoutJaws) {
  const std::string disk = "[specimen]\nshape = \"disk\"\n[test]\nkind = \"brazilian\"\n";
  EXPECT_NE(
      error_of(disk + "jaw_radius_ratio = 1.5\nloading_arc_deg = 10\n")
          .find("x.toml:6:1: key 'test.loading_arc_deg' = 10: a Brazilian disk is loaded by jaws or by arcs"),
      std::string::npos)
      << error_of(disk + "jaw_radius_ratio = 1.5\nloading_arc_deg = 10\n");
  EXPECT_NE(error_of("[test]\nloading_arc_deg = 10\n").find("loading arcs load a Brazilian disk"),
            std::string::npos);
  EXPECT_NE(error_of(disk + "loading_arc_deg = 120\n")
                .find("key 'test.loading_arc_deg' must be in [0, 90], got 120"),
            std::string::npos);
  EXPECT_NO_THROW(load_scenario_string(disk + "loading_arc_deg = 10\n", "x.toml"));
}

TEST(Scenario, SyntaxErrorHasLine) {
  const std::string msg = error_of("[material]\nEc_GPa = 16.9\nmu = = 0.1\n");
  EXPECT_EQ(msg.rfind("x.toml:3:", 0), 0u) << msg;
  EXPECT_NE(msg.find("TOML syntax error: "), std::string::npos) << msg;
}

TEST(Scenario, MissingFileIsRefused) {
  try {
    load_scenario_file("no/such/scenario.toml");
    ADD_FAILURE() << "opened a missing file";
  } catch (const ScenarioError& e) {
    EXPECT_STREQ(e.what(), "cannot open scenario file 'no/such/scenario.toml': no such file");
  }
}

TEST(Scenario, AllProblemsAreListedInFileOrder) {
  const std::string msg = error_of("[specimen]\nporosity = 2\n[material]\nEc_GPa = -1\nfoo = 1\n");
  const auto a = msg.find("x.toml:2:"), b = msg.find("x.toml:4:"), c = msg.find("x.toml:5:");
  ASSERT_NE(a, std::string::npos) << msg;
  ASSERT_NE(b, std::string::npos) << msg;
  ASSERT_NE(c, std::string::npos) << msg;
  EXPECT_LT(a, b);
  EXPECT_LT(b, c);
}

TEST(Scenario, CrossFieldGuards) {
  // Far too many particles: the message gives the estimate.
  const std::string many = error_of("[specimen]\nRmin_mm = 0.005\n");
  EXPECT_NE(many.find("x.toml:2:1: key 'specimen.Rmin_mm'"), std::string::npos) << many;
  EXPECT_NE(many.find("more than 2,000,000"), std::string::npos) << many;
  EXPECT_NE(many.find("gives about 2.9"), std::string::npos) << many;  // 2.99e7 particles
  // Far too few.
  const std::string few = error_of(
      "[specimen]\nRmin_mm = 1\nRmax_over_Rmin = 1\nwidth_mm = 10\nheight_mm = 10\nporosity = 0.9\n");
  EXPECT_NE(few.find("fewer than 20"), std::string::npos) << few;
  // Specimen narrower than 10 Rmax.
  const std::string narrow = error_of("[specimen]\nwidth_mm = 5\n");
  EXPECT_NE(narrow.find("x.toml:2:1: key 'specimen.width_mm' must be at least 10 x Rmax = 7.47 mm"),
            std::string::npos)
      << narrow;
  // The procedure needs its specimen shape.
  EXPECT_NE(error_of("[test]\nkind = \"brazilian\"\n").find("needs specimen.shape = \"disk\""),
            std::string::npos);
  // A strength cut at or above its mean: named with its line.
  const std::string cut = error_of("[joint_material]\npb_shear_MPa = 15\npb_shear_min_MPa = 15\n");
  EXPECT_NE(cut.find("x.toml:3:1: key 'joint_material.pb_shear_min_MPa' = 15 must be below "
                     "'joint_material.pb_shear_MPa' = 15"),
            std::string::npos)
      << cut;
}

// --- round trip, defaults, docs ---

TEST(Scenario, RoundTripThroughToml) {
  for (const char* stem : {"biotite_ucs", "quartz_ucs", "biotite_brazilian", "small_ucs"}) {
    SCOPED_TRACE(stem);
    const Scenario s = load_scenario_file(scenario_dir() / (std::string(stem) + ".toml"));
    expect_same(load_scenario_string(scenario_to_toml(s), "saved.toml"), s);
  }
  // Every field away from its default, including awkward doubles and strings.
  Scenario s;
  s.name = "odd-run_2";
  s.description = "quotes \" and \\ backslash\nand a new line, \t tab, unicode \xC2\xB5m";
  s.seed = 123456789012345ull;
  s.material = {2650.5, 1e10 / 3.0, 1.7, 0.35, 12.3456789e9, 3.3, 0.7, {12.5e6, 1.25e6}, {45e6, 0.1e6}};
  s.specimen.shape = SpecimenShape::Disk;
  s.specimen.width = 0.0612;
  s.specimen.height = 0.1234;
  s.specimen.diameter = 0.0421;
  s.specimen.rmin = 0.31e-3;
  s.specimen.rmax_over_rmin = 1.5;
  s.specimen.porosity = 0.123;
  s.specimen.isotropic_stress = 0.25e6;
  s.specimen.isotropic_tolerance = 0.3;
  s.specimen.bond_gap_ratio = 2e-3;
  s.specimen.min_contacts = 2;
  s.specimen.remove_loose_grains = true;
  s.solver.damping = 0.5;
  s.solver.dt_safety = 0.9;
  s.solver.dt = 1.5e-8;
  s.solver.mass_scale = 10.0;
  s.solver.fix_rotation = true;
  s.flat_joint = {FlatJointScope::MatrixInterface, 3};
  s.solver.threads = 2;
  s.solver.parallel_min_particles = 500;
  s.wall.kn_factor = 2.0 / 3.0;
  s.test = {TestKind::Brazilian, 0.05, 1e-4, 0.7, 0.02, 10, 0.3};
  s.output.dir = "out/run 1";
  const std::string text = scenario_to_toml(s);
  Scenario back;
  ASSERT_NO_THROW(back = load_scenario_string(text, "saved.toml")) << text;
  expect_same(back, s);
  EXPECT_EQ(scenario_to_toml(back), text);
}

TEST(Scenario, DefaultsWhenKeysAreAbsent) {
  const Scenario defaults;
  const Scenario empty = load_scenario_string("", "<empty>");
  expect_same(empty, defaults);
  EXPECT_EQ(empty.source, "<empty>");
  Scenario expected;
  expected.material.Ec = 20e9;
  expected.specimen.width = 0.040;
  expect_same(load_scenario_string("[material]\nEc_GPa = 20\n[specimen]\nwidth_mm = 40\n", "p"), expected);
}

TEST(Scenario, KeysMarkdownListsEveryKey) {
  const std::vector<std::string> keys = scenario_keys();
  // The keys this layer promises (an independent list: a key dropped from the table fails here).
  for (const char* k : {"name",
                        "description",
                        "seed",
                        "material.density_kg_m3",
                        "material.Ec_GPa",
                        "material.kn_ks",
                        "material.mu",
                        "material.pb_Ec_GPa",
                        "material.pb_kn_ks",
                        "material.pb_lambda",
                        "material.pb_tensile_MPa",
                        "material.pb_tensile_std_MPa",
                        "material.pb_shear_MPa",
                        "material.pb_shear_std_MPa",
                        "material.pb_tensile_min_MPa",
                        "material.pb_shear_min_MPa",
                        "material.pb_softening",
                        "clump.interface_strength_scale",
                        "flat_joint.scope",
                        "flat_joint.elements",
                        "specimen.shape",
                        "specimen.width_mm",
                        "specimen.height_mm",
                        "specimen.diameter_mm",
                        "specimen.Rmin_mm",
                        "specimen.Rmax_over_Rmin",
                        "specimen.porosity",
                        "specimen.isotropic_stress_MPa",
                        "specimen.isotropic_tolerance",
                        "specimen.bond_gap_ratio",
                        "specimen.min_contacts",
                        "solver.damping",
                        "solver.dt_safety",
                        "solver.dt_s",
                        "solver.mass_scale",
                        "solver.fix_rotation",
                        "solver.threads",
                        "solver.parallel_min_particles",
                        "wall.kn_factor",
                        "test.kind",
                        "test.platen_velocity_m_s",
                        "test.ramp_strain",
                        "test.stop_fraction",
                        "test.max_axial_strain",
                        "test.record_every",
                        "test.platen_friction",
                        "output.dir"}) {
    EXPECT_NE(std::find(keys.begin(), keys.end(), k), keys.end()) << k;
  }
  const std::string md = scenario_keys_markdown();
  for (const std::string& k : keys) EXPECT_NE(md.find("| `" + k + "` |"), std::string::npos) << k;
  EXPECT_NE(md.find("`emod` (Pa)"), std::string::npos);
  EXPECT_NE(md.find("| `16.9` |"), std::string::npos);  // the Ec default, in GPa
  // The saved TOML holds every key too.
  const std::string toml = scenario_to_toml(Scenario{});
  for (const std::string& k : keys) {
    const std::string leaf = k.substr(k.find('.') + 1);
    EXPECT_NE(toml.find("\n" + leaf + " = "), std::string::npos) << k;
  }
}

}  // namespace
}  // namespace bpm2d
