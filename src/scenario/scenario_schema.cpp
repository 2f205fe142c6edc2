// The scenario's key table (the engine is key_table.h): each entry its canonical path (section.key,
// the unit word in the key), kind, unit and scale to SI, allowed range, one-line doc, aliases (PFC
// names, with their own units) and an accessor into Scenario. Defaults are never written here: they
// are read from a default-constructed Scenario, so they live in one place, the settings structs.
// The [[timeline]] events are timeline_schema.cpp's.
#include "scenario/scenario_schema.h"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

#include "lab/format.h"
#include "scenario/timeline_schema.h"

namespace bpm2d {

namespace {

using schema::above;
using schema::Alias;
using schema::at_least;
using schema::between;
using schema::bool_key;
using schema::choice_key;
using schema::even_between;
using schema::integer_key;
using schema::Kind;
using schema::Range;
using schema::real_key;
using schema::text_key;
using schema::text_list_key;
using schema::Value;
using KeySpec = schema::Key<Scenario>;

#define BPM2D_MATERIAL(member) \
  [mat](auto& s) -> auto& { return mat(s).member; }

/// The paper's eq. 1 set of micro-properties (grain + cement) under [section]. `mat` is a generic
/// accessor to the MaterialSettings it fills. A further material (clumps, joints) is one more call.
template <class Access>
void add_material_keys(std::vector<KeySpec>& t, const std::string& section, Access mat) {
  const auto key = [&section](const char* name) { return section + "." + name; };
  t.push_back(real_key<Scenario>(key("density_kg_m3"), "kg/m^3", 0, above(0), "particle density",
                                 BPM2D_MATERIAL(density), {{"density", 0, "kg/m^3"}}));
  t.push_back(real_key<Scenario>(key("Ec_GPa"), "GPa", 9, above(0),
                                 "contact modulus Ec (paper eq. 3: particle kn = 2 t Ec)", BPM2D_MATERIAL(Ec),
                                 {{"emod", 0, "Pa"}}));
  t.push_back(real_key<Scenario>(key("kn_ks"), "-", 0, above(0), "contact normal to shear stiffness ratio",
                                 BPM2D_MATERIAL(kn_ks), {{"kratio", 0, "-"}}));
  t.push_back(real_key<Scenario>(key("mu"), "-", 0, at_least(0), "contact friction coefficient",
                                 BPM2D_MATERIAL(mu), {{"fric", 0, "-"}}));
  t.push_back(real_key<Scenario>(key("pb_Ec_GPa"), "GPa", 9, at_least(0),
                                 "parallel-bond modulus (bond kn = pb_Ec / (RA + RB)); 0 = no bond stiffness",
                                 BPM2D_MATERIAL(pb_Ec), {{"pb_emod", 0, "Pa"}}));
  t.push_back(real_key<Scenario>(key("pb_kn_ks"), "-", 0, above(0), "bond normal to shear stiffness ratio",
                                 BPM2D_MATERIAL(pb_kn_ks), {{"pb_kratio", 0, "-"}}));
  t.push_back(real_key<Scenario>(key("pb_lambda"), "-", 0, between('(', 0, 2, ']'),
                                 "bond radius multiplier, R_bar = lambda min(RA, RB)",
                                 BPM2D_MATERIAL(pb_lambda), {{"pb_rmul", 0, "-"}, {"pb_radius", 0, "-"}}));
  t.push_back(real_key<Scenario>(key("pb_tensile_MPa"), "MPa", 6, above(0),
                                 "bond tensile strength sigma_c, mean of a normal distribution",
                                 BPM2D_MATERIAL(pb_tensile.mean),
                                 {{"pb_ten", 0, "Pa"}, {"pb_nstrength", 0, "Pa"}}));
  t.push_back(real_key<Scenario>(key("pb_tensile_std_MPa"), "MPa", 6, at_least(0),
                                 "standard deviation of the bond tensile strength",
                                 BPM2D_MATERIAL(pb_tensile.std)));
  t.push_back(
      real_key<Scenario>(key("pb_tensile_min_MPa"), "MPa", 6, at_least(0),
                         "lower cut of the bond tensile strength distribution: draws at or below it are "
                         "redrawn (0 = positive values only); must be below pb_tensile_MPa",
                         BPM2D_MATERIAL(pb_tensile.min)));
  t.push_back(real_key<Scenario>(
      key("pb_shear_MPa"), "MPa", 6, above(0), "bond shear strength tau_c, mean of a normal distribution",
      BPM2D_MATERIAL(pb_shear.mean), {{"pb_coh", 0, "Pa"}, {"pb_sstrength", 0, "Pa"}}));
  t.push_back(real_key<Scenario>(key("pb_shear_std_MPa"), "MPa", 6, at_least(0),
                                 "standard deviation of the bond shear strength",
                                 BPM2D_MATERIAL(pb_shear.std)));
  t.push_back(
      real_key<Scenario>(key("pb_shear_min_MPa"), "MPa", 6, at_least(0),
                         "lower cut of the bond shear strength distribution: draws at or below it are "
                         "redrawn (0 = positive values only); must be below pb_shear_MPa",
                         BPM2D_MATERIAL(pb_shear.min)));
  t.push_back(real_key<Scenario>(key("pb_kn_Pa_m"), "Pa/m", 0, at_least(0),
                                 "bond normal stiffness per area, given directly (Table 5's j_pb_kn); 0 = "
                                 "pb_Ec / (RA + RB)",
                                 BPM2D_MATERIAL(pb_kn), {{"pb_kn", 0, "Pa/m"}}));
  t.push_back(
      real_key<Scenario>(key("pb_softening"), "-", 0, between('[', 0, 100, ']'),
                         "bond tension-softening factor zeta: at its tensile strength a bond softens "
                         "linearly to zero over zeta times its elastic opening, then breaks; 0 = brittle "
                         "(the paper's bond; not a parameter of the paper)",
                         BPM2D_MATERIAL(pb_softening)));
}

}  // namespace

std::string check_scenario_name(const std::string& s) {
  if (s.empty()) return "must not be empty";
  for (const char c : s) {
    const bool ok =
        (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
    if (!ok) return "may only hold letters, digits, '_' and '-'";
  }
  return {};
}

namespace {

std::vector<KeySpec> build_schema() {
  std::vector<KeySpec> t;
  // Top level.
  t.push_back(text_key<Scenario>("name", "scenario name, [A-Za-z0-9_-]+ (names the output folder)",
                                 BPM2D_KEY_FIELD(name), check_scenario_name, "[A-Za-z0-9_-]+"));
  t.push_back(text_key<Scenario>("description", "free text", BPM2D_KEY_FIELD(description)));
  t.push_back(integer_key<Scenario>("seed", at_least(0), "random seed (packing, radii, bond strengths)",
                                    BPM2D_KEY_FIELD(seed)));

  // [material]: the base (unclumped) material. Other material sections (clumps, joints) are one line each.
  add_material_keys(t, "material", BPM2D_KEY_FIELD(material));
  add_material_keys(t, "clump_material", BPM2D_KEY_FIELD(clump_material));
  add_material_keys(t, "joint_material", BPM2D_KEY_FIELD(joint_material));

  // [clump]: stiff grains as rigid clumps (paper section 2.1).
  t.push_back(real_key<Scenario>("clump.content", "-", 0, between('[', 0, 1, ')'),
                                 "target clumped fraction of the solid area; 0 = no clumps",
                                 BPM2D_KEY_FIELD(clumps.content)));
  t.push_back(real_key<Scenario>("clump.radius_mm", "mm", -3, above(0),
                                 "mean clump radius (member centres "
                                 "lie within it from the seed's centre)",
                                 BPM2D_KEY_FIELD(clumps.radius)));
  t.push_back(real_key<Scenario>("clump.radius_spread_mm", "mm", -3, at_least(0),
                                 "clump radius drawn uniform in [radius - spread, radius + spread]",
                                 BPM2D_KEY_FIELD(clumps.radius_spread)));
  t.push_back(choice_key<Scenario, InterfaceRule>("clump.interface_stiffness",
                                                  "stiffness of clump-matrix pairs",
                                                  {{"series", InterfaceRule::Series},
                                                   {"clump", InterfaceRule::Clump},
                                                   {"matrix", InterfaceRule::Matrix},
                                                   {"weaker", InterfaceRule::Weaker}},
                                                  BPM2D_KEY_FIELD(clumps.interface_stiffness)));
  t.push_back(choice_key<Scenario, InterfaceRule>(
      "clump.interface_strength", "bond strength and friction of clump-matrix pairs",
      {{"weaker", InterfaceRule::Weaker}, {"clump", InterfaceRule::Clump}, {"matrix", InterfaceRule::Matrix}},
      BPM2D_KEY_FIELD(clumps.interface_strength)));
  t.push_back(
      real_key<Scenario>("clump.interface_strength_scale", "-", 0, between('(', 0, 10, ']'),
                         "multiplies the bond strengths of clump-matrix pairs after interface_strength "
                         "(not in the paper; 1 = the rule's values)",
                         BPM2D_KEY_FIELD(clumps.interface_strength_scale)));

  // [joint]: joint planes for the schistosity (paper section 3).
  t.push_back(bool_key<Scenario>("joint.enabled", "cut the specimen by a set of parallel joint planes",
                                 BPM2D_KEY_FIELD(joints.enabled)));
  t.push_back(real_key<Scenario>("joint.dip_deg", "deg", 0, between('[', 0, 180, ']'),
                                 "angle between the planes and the platens (0: sample 1, 90: sample 2)",
                                 BPM2D_KEY_FIELD(joints.dip_deg)));
  t.push_back(real_key<Scenario>("joint.spacing_mm", "mm", -3, above(0), "mean distance between planes",
                                 BPM2D_KEY_FIELD(joints.spacing)));
  t.push_back(real_key<Scenario>("joint.spacing_spread_mm", "mm", -3, at_least(0),
                                 "spacing drawn uniform in [spacing - spread, spacing + spread]",
                                 BPM2D_KEY_FIELD(joints.spacing_spread)));
  t.push_back(bool_key<Scenario>(
      "joint.smooth",
      "smooth-joint model (Mas Ivars et al. 2011): joint pairs act along the plane's "
      "normal and slide along the plane, instead of the paper's bonds along the centre line",
      BPM2D_KEY_FIELD(joints.smooth)));
  t.push_back(bool_key<Scenario>("joint.unclumped_only",
                                 "only pairs of two unclumped particles take joint properties (the paper)",
                                 BPM2D_KEY_FIELD(joints.unclumped_only)));

  // [flaws]: pre-existing open microcracks and random damage (core/flaws.h; issue #5).
  t.push_back(
      real_key<Scenario>("flaws.open_fraction", "-", 0, between('[', 0, 1, ')'),
                         "fraction of the bonds (not inside clumps) made open cracks: unbonded, with an "
                         "aperture to close before they carry load",
                         BPM2D_KEY_FIELD(flaws.open_fraction)));
  t.push_back(real_key<Scenario>("flaws.aperture_max_um", "um", -6, at_least(0),
                                 "open-crack apertures drawn uniform in [0, aperture_max]",
                                 BPM2D_KEY_FIELD(flaws.aperture_max)));
  t.push_back(
      real_key<Scenario>("flaws.normal_deg", "deg", 0, between('[', 0, 180, ']'),
                         "preferred crack normal from the loading axis (0: cracks perpendicular to the load)",
                         BPM2D_KEY_FIELD(flaws.normal_deg)));
  t.push_back(real_key<Scenario>("flaws.concentration", "-", 0, between('[', 0, 100, ']'),
                                 "weight |cos(angle to the preferred normal)|^concentration; 0 = isotropic",
                                 BPM2D_KEY_FIELD(flaws.concentration)));
  t.push_back(bool_key<Scenario>(
      "flaws.conjugate",
      "two crack sets, normals about +normal_deg and -normal_deg (symmetric about the load)",
      BPM2D_KEY_FIELD(flaws.conjugate)));
  t.push_back(
      real_key<Scenario>("flaws.damage_fraction", "-", 0, between('[', 0, 1, ')'),
                         "fraction of the bonds broken at random with no aperture (pre-existing damage)",
                         BPM2D_KEY_FIELD(flaws.damage_fraction)));
  t.push_back(real_key<Scenario>("flaws.bridged_normal_ratio", "-", 0, between('[', 0, 1, ']'),
                                 "0: open cracks lose their bond; > 0: they stay bridged, the bond's normal "
                                 "stiffness scaled by this ratio (shear stiffness and strengths kept)",
                                 BPM2D_KEY_FIELD(flaws.bridged_normal_ratio)));

  // [flat_joint]: flat-joint interfaces (core/flat_joint.h; Potyondy 2012), not in the paper.
  t.push_back(choice_key<Scenario, FlatJointScope>(
      "flat_joint.scope",
      "bonded pairs made flat joints (Potyondy 2012) instead of parallel bond + contact; not in the paper",
      {{"none", FlatJointScope::None},
       {"matrix", FlatJointScope::Matrix},
       {"matrix_interface", FlatJointScope::MatrixInterface},
       {"all", FlatJointScope::All}},
      BPM2D_KEY_FIELD(flat_joint.scope)));
  t.push_back(integer_key<Scenario>("flat_joint.elements", between('[', 1, 4, ']'),
                                    "elements per flat-joint interface (each breaks on its own)",
                                    BPM2D_KEY_FIELD(flat_joint.elements)));

  // [specimen]: genesis (Potyondy & Cundall 2004, section 3.1).
  t.push_back(choice_key<Scenario, SpecimenShape>(
      "specimen.shape", "specimen outline",
      {{"rectangle", SpecimenShape::Rectangle}, {"disk", SpecimenShape::Disk}},
      BPM2D_KEY_FIELD(specimen.shape)));
  t.push_back(real_key<Scenario>("specimen.width_mm", "mm", -3, above(0), "rectangle width",
                                 BPM2D_KEY_FIELD(specimen.width)));
  t.push_back(real_key<Scenario>("specimen.height_mm", "mm", -3, above(0),
                                 "rectangle height (along the loading axis)",
                                 BPM2D_KEY_FIELD(specimen.height)));
  t.push_back(real_key<Scenario>("specimen.diameter_mm", "mm", -3, above(0), "disk diameter",
                                 BPM2D_KEY_FIELD(specimen.diameter)));
  t.push_back(real_key<Scenario>("specimen.Rmin_mm", "mm", -3, above(0), "smallest particle radius",
                                 BPM2D_KEY_FIELD(specimen.rmin)));
  t.push_back(real_key<Scenario>("specimen.Rmax_over_Rmin", "-", 0, at_least(1),
                                 "largest over smallest radius (radii uniform in [Rmin, Rmax])",
                                 BPM2D_KEY_FIELD(specimen.rmax_over_rmin)));
  t.push_back(real_key<Scenario>("specimen.porosity", "-", 0, between('(', 0, 1, ')'),
                                 "2D porosity of the initial packing", BPM2D_KEY_FIELD(specimen.porosity)));
  t.push_back(real_key<Scenario>("specimen.isotropic_stress_MPa", "MPa", 6, at_least(0),
                                 "isotropic stress installed before bonding",
                                 BPM2D_KEY_FIELD(specimen.isotropic_stress)));
  t.push_back(real_key<Scenario>("specimen.isotropic_tolerance", "-", 0, between('(', 0, 1, ']'),
                                 "relative tolerance on the installed isotropic stress",
                                 BPM2D_KEY_FIELD(specimen.isotropic_tolerance)));
  t.push_back(real_key<Scenario>("specimen.bond_gap_ratio", "-", 0, at_least(0),
                                 "bond the pairs whose gap < ratio * min(RA, RB)",
                                 BPM2D_KEY_FIELD(specimen.bond_gap_ratio)));
  t.push_back(integer_key<Scenario>("specimen.min_contacts", between('[', 0, 6, ']'),
                                    "floater elimination: fewest contacts a particle must have",
                                    BPM2D_KEY_FIELD(specimen.min_contacts)));
  t.push_back(
      bool_key<Scenario>("specimen.remove_loose_grains",
                         "remove the unbonded grains left standing above or below the specimen, where the "
                         "platens go (they would otherwise close a gap before loading it)",
                         BPM2D_KEY_FIELD(specimen.remove_loose_grains)));
  t.push_back(
      bool_key<Scenario>("specimen.relax_with_body_scaling",
                         "the relaxation after bonding runs with per-body density scaling (fewer steps to "
                         "rest; the same packing and bonds, another relaxed state)",
                         BPM2D_KEY_FIELD(specimen.relax_with_body_scaling)));
  t.push_back(
      bool_key<Scenario>("specimen.genesis_density_scaling",
                         "expansion and isotropic stress by dynamic relaxation: every particle's mass "
                         "scaled to one critical step (fewer steps; another packing of the same "
                         "statistics)",
                         BPM2D_KEY_FIELD(specimen.genesis_density_scaling)));
  t.push_back(
      real_key<Scenario>("specimen.expansion_rest_ratio", "-", 0, between('(', 0, 0.5, ']'),
                         "unbalanced-force ratio that ends each radius-expansion stage but the "
                         "last (the packing is not yet jammed there; 0.01 = the specimens made before)",
                         BPM2D_KEY_FIELD(specimen.expansion_rest_ratio)));
  t.push_back(choice_key<Scenario, EquilibriumMeasure>(
      "specimen.equilibrium",
      "what genesis's equilibrium test sums: \"bodies\" (a clump's net force as one rigid grain, "
      "as PFC counts it) or \"particles\" (every clump member alone, the specimens made before; "
      "the same without clumps)",
      {{"bodies", EquilibriumMeasure::Bodies}, {"particles", EquilibriumMeasure::Particles}},
      BPM2D_KEY_FIELD(specimen.equilibrium)));

  // [solver]: time stepping.
  t.push_back(real_key<Scenario>("solver.damping", "-", 0, between('[', 0, 1, ')'),
                                 "local non-viscous damping alpha", BPM2D_KEY_FIELD(solver.damping)));
  t.push_back(real_key<Scenario>("solver.dt_safety", "-", 0, between('(', 0, 1, ']'),
                                 "time step = dt_safety * critical step", BPM2D_KEY_FIELD(solver.dt_safety)));
  t.push_back(real_key<Scenario>("solver.dt_s", "s", 0, at_least(0), "fixed time step; 0 = automatic",
                                 BPM2D_KEY_FIELD(solver.dt)));
  t.push_back(real_key<Scenario>("solver.mass_scale", "-", 0, at_least(1),
                                 "density scaling for quasi-static runs; 1 = off",
                                 BPM2D_KEY_FIELD(solver.mass_scale)));
  t.push_back(bool_key<Scenario>("solver.body_scaling",
                                 "per-body density scaling: each body's inertia raised so its critical step "
                                 "reaches the unclumped particles' (quasi-static runs)",
                                 BPM2D_KEY_FIELD(solver.body_scaling)));
  t.push_back(bool_key<Scenario>("solver.fix_rotation", "freeze all particle rotations (paper Fig. 8)",
                                 BPM2D_KEY_FIELD(solver.fix_rotation)));
  t.push_back(integer_key<Scenario>("solver.threads", at_least(0), "OpenMP threads; 0 = all cores",
                                    BPM2D_KEY_FIELD(solver.threads)));
  t.push_back(bool_key<Scenario>("solver.adapt_threads",
                                 "time one thread against `threads` every 2,000 steps and use the faster (a "
                                 "competing process can make more threads slower); same results either way",
                                 BPM2D_KEY_FIELD(solver.adapt_threads)));
  t.push_back(integer_key<Scenario>("solver.parallel_min_particles", at_least(0),
                                    "below this particle count the step runs serially (same results)",
                                    BPM2D_KEY_FIELD(solver.parallel_min_particles)));

  // [wall]: rigid platens and genesis box.
  t.push_back(real_key<Scenario>("wall.kn_factor", "-", 0, above(0),
                                 "wall normal stiffness over the particle kn = 2 t Ec",
                                 BPM2D_KEY_FIELD(wall.kn_factor)));

  // [test]: the laboratory procedure.
  t.push_back(choice_key<Scenario, TestKind>(
      "test.kind", "laboratory test",
      {{"uniaxial", TestKind::Uniaxial}, {"brazilian", TestKind::Brazilian}, {"biaxial", TestKind::Biaxial}},
      BPM2D_KEY_FIELD(test.kind)));
  t.push_back(real_key<Scenario>("test.platen_velocity_m_s", "m/s", 0, between('(', 0, 1, ']'),
                                 "speed of each platen (closing speed is twice this)",
                                 BPM2D_KEY_FIELD(test.platen_velocity)));
  t.back().hint =
      "a platen faster than 1 m/s does not load the specimen quasi-statically (a stress wave crosses it "
      "instead); 0.02 m/s is the default";
  t.push_back(real_key<Scenario>("test.ramp_strain", "-", 0, at_least(0),
                                 "axial strain over which the platen velocity ramps up",
                                 BPM2D_KEY_FIELD(test.ramp_strain)));
  t.push_back(real_key<Scenario>("test.stop_fraction", "-", 0, between('(', 0, 1, ')'),
                                 "stop once the stress falls below this fraction of the peak",
                                 BPM2D_KEY_FIELD(test.stop_fraction)));
  t.push_back(real_key<Scenario>("test.max_axial_strain", "-", 0, between('(', 0, 0.5, ']'),
                                 "hard stop at this axial strain", BPM2D_KEY_FIELD(test.max_axial_strain)));
  t.push_back(real_key<Scenario>("test.platen_friction", "-", 0, between('[', 0, 10, ']'),
                                 "Coulomb friction between platens and particles (0: frictionless platens)",
                                 BPM2D_KEY_FIELD(test.platen_friction)));
  t.push_back(real_key<Scenario>(
      "test.jaw_radius_ratio", "-", 0, between('[', 0, 100, ']'),
      "Brazilian test: 0, flat platens; > 1, curved jaws of this radius over the disk's (ISRM: 1.5)",
      BPM2D_KEY_FIELD(test.jaw_radius_ratio)));
  t.back().hint = "a jaw must be wider than the disk it holds: 0 (flat) or above 1; ISRM suggests 1.5";
  t.push_back(real_key<Scenario>(
      "test.loading_arc_deg", "deg", 0, between('[', 0, 90, ']'),
      "Brazilian test: 0, platens or jaws; > 0, the disk's rim particles within half this angle of "
      "the loaded diameter are held and moved as loading arcs",
      BPM2D_KEY_FIELD(test.loading_arc_deg)));
  t.back().hint = "ISRM's jaws touch a disk over about 10 deg at failure; 0 loads it with platens or jaws";
  t.push_back(real_key<Scenario>("test.confining_stress_MPa", "MPa", 6, between('[', 0, 1000, ']'),
                                 "biaxial test: the confining stress the lateral walls hold (servo)",
                                 BPM2D_KEY_FIELD(test.confining_stress)));
  t.push_back(
      real_key<Scenario>("test.servo_gain", "-", 0, between('(', 0, 1, ')'),
                         "biaxial test: the servo's share of the stress error corrected per step (PFC2D's "
                         "alpha; stable below 1)",
                         BPM2D_KEY_FIELD(test.servo_gain)));
  t.push_back(
      real_key<Scenario>("test.servo_integral", "-", 0, between('[', 0, 0.2, ']'),
                         "biaxial test: the servo's integral gain, the share of the stress error added "
                         "to each wall's integral term per step (0: PFC2D's proportional servo)",
                         BPM2D_KEY_FIELD(test.servo_integral)));
  t.push_back(
      real_key<Scenario>("test.stop_strain_over_peak", "-", 0, at_least(0),
                         "also stop once the axial strain passes this many times the peak's with the stress "
                         "below the peak (0: off; a confined specimen's residual plateau)",
                         BPM2D_KEY_FIELD(test.stop_strain_over_peak)));
  t.push_back(integer_key<Scenario>("test.record_every", at_least(1),
                                    "steps between samples of the time series",
                                    BPM2D_KEY_FIELD(test.record_every)));
  t.push_back(
      integer_key<Scenario>("test.max_steps", at_least(1),
                            "the test stops as failed after this many steps without reaching its stop",
                            BPM2D_KEY_FIELD(test.max_steps)));
  t.push_back(
      real_key<Scenario>("test.max_wall_s", "s", 0, above(0),
                         "the test stops as failed after this much wall-clock time (a limit, not a result: "
                         "where it stops depends on the machine)",
                         BPM2D_KEY_FIELD(test.max_wall_seconds)));

  // [output]
  t.push_back(real_key<Scenario>(
      "reference.lab_peak_MPa", "MPa", 6, at_least(0),
      "the laboratory's peak strength, compared with the run's in summary.json (0: not given)",
      BPM2D_KEY_FIELD(reference.lab_peak)));
  t.push_back(real_key<Scenario>("reference.lab_crack_initiation_over_peak", "-", 0, between('[', 0, 1, ']'),
                                 "the laboratory's crack initiation / peak (0: not given)",
                                 BPM2D_KEY_FIELD(reference.lab_crack_initiation_over_peak)));
  t.push_back(
      real_key<Scenario>("reference.lab_crack_damage_over_peak", "-", 0, between('[', 0, 1, ']'),
                         "the laboratory's crack damage / peak, read at the volumetric strain reversal; "
                         "compared with the run's volumetric reversal (0: not given)",
                         BPM2D_KEY_FIELD(reference.lab_crack_damage_over_peak)));
  t.push_back(real_key<Scenario>("reference.paper_crack_initiation_over_peak", "-", 0,
                                 between('[', 0, 1, ']'),
                                 "a published model's crack initiation / peak (0: not given)",
                                 BPM2D_KEY_FIELD(reference.paper_crack_initiation_over_peak)));
  t.push_back(
      real_key<Scenario>("reference.paper_crack_damage_over_peak", "-", 0, between('[', 0, 1, ']'),
                         "a published model's crack damage / peak, read from its crack count; compared with "
                         "the run's crack_damage_over_peak (0: not given)",
                         BPM2D_KEY_FIELD(reference.paper_crack_damage_over_peak)));
  t.push_back(text_key<Scenario>("output.dir", "output folder; empty = captures/<name>",
                                 BPM2D_KEY_FIELD(output.dir)));

  // [render]: the defaults of every picture (timeline.h RenderScenario).
  t.push_back(integer_key<Scenario>("render.width", even_between(16, 3840),
                                    "image width (px), captures and videos", BPM2D_KEY_FIELD(render.width)));
  t.push_back(integer_key<Scenario>("render.height", even_between(16, 2160), "image height (px)",
                                    BPM2D_KEY_FIELD(render.height)));
  t.push_back(text_list_key<Scenario>("render.layers", "layers drawn unless an event names its own",
                                      BPM2D_KEY_FIELD(render.layers), check_layer_names,
                                      "layer names, e.g. [\"clumps\", \"cracks\"]", layer_names_text()));
  t.push_back(integer_key<Scenario>("render.fps", between('[', 1, 240, ']'), "video frame rate",
                                    BPM2D_KEY_FIELD(render.fps)));
  t.push_back(bool_key<Scenario>("render.crack_by_kind",
                                 "colour cracks by contact kind instead of tension/shear",
                                 BPM2D_KEY_FIELD(render.crack_by_kind)));
  t.push_back(bool_key<Scenario>("render.inset", "stress-strain and crack-count inset",
                                 BPM2D_KEY_FIELD(render.inset)));
  t.push_back(bool_key<Scenario>("render.panel",
                                 "ImGui state panel in captures and videos (always on in live.png)",
                                 BPM2D_KEY_FIELD(render.panel)));
  t.push_back(real_key<Scenario>("render.video_every_strain", "-", 0, between('(', 0, 0.5, ']'),
                                 "default video frame spacing in axial strain (1e-4 = 0.01 %)",
                                 BPM2D_KEY_FIELD(render.video_every_strain)));
  return t;
}

#undef BPM2D_MATERIAL

const schema::KeyTable<Scenario>& schema_table() {
  static const schema::KeyTable<Scenario> table(build_schema(), {"timeline"},
                                                " (`bpm2d keys` lists them all)");
  return table;
}

const std::vector<KeySpec>& table_keys() { return schema_table().keys(); }

}  // namespace

// ---------------------------------------------------------------------------------------------
// Public

ScenarioKeysRead read_scenario_keys(const std::string& text, const std::string& source_name,
                                    const Scenario& start) {
  ScenarioKeysRead r = keys_read_from(start);
  toml::table root;
  try {
    root = toml::parse(text, source_name);
  } catch (const toml::parse_error& err) {
    r.issues.push_back({place_of(err.source()), "TOML syntax error: " + std::string(err.description())});
    return r;
  }
  for (const auto& [path, place] : schema_table().read(root, r.scenario, r.issues, false))
    r.given[path] = place;
  read_timeline(root, r.scenario.timeline, r.issues);
  std::stable_sort(r.issues.begin(), r.issues.end(), [](const ScenarioIssue& a, const ScenarioIssue& b) {
    return a.place.line != b.place.line ? a.place.line < b.place.line : a.place.column < b.place.column;
  });
  return r;
}

ScenarioKeysRead keys_read_from(const Scenario& start) {
  ScenarioKeysRead r;
  r.scenario = start;
  for (const auto& [key, line] : start.key_lines) r.given.emplace(key, SourcePlace{});
  return r;
}

std::vector<ScenarioIssue> set_scenario_numbers(Scenario& s,
                                                const std::vector<std::pair<std::string, double>>& set) {
  schema::KeysRead r;
  std::vector<ScenarioIssue> issues;
  for (const auto& [path, v] : set) {
    const KeySpec* k = schema_table().find(path);
    if (!k) {
      issues.push_back({{}, "unknown key '" + path + "' (`bpm2d keys` lists them all)"});
      continue;
    }
    // The value as a file would hold it for this key: true or false, an integer, or a number.
    const toml::key key(path);
    switch (k->kind) {
      case Kind::Boolean:
        schema_table().reader().read_path(path, key, toml::value<bool>(v != 0.0), r, issues);
        break;
      case Kind::Integer:
        schema_table().reader().read_path(path, key, toml::value<std::int64_t>(std::llround(v)), r, issues);
        break;
      case Kind::Real: schema_table().reader().read_path(path, key, toml::value<double>(v), r, issues); break;
      case Kind::Text:
      case Kind::Choice: issues.push_back({{}, "key '" + path + "' takes text, not a number"}); break;
      default:
        issues.push_back({{}, "key '" + path + "' takes an " + schema::type_text(*k) + ", not a number"});
    }
  }
  schema_table().apply(r, s);
  return issues;
}

std::vector<ScenarioIssue> set_scenario_keys(Scenario& s, const toml::table& set) {
  schema::KeysRead r;
  std::vector<ScenarioIssue> issues;
  for (const auto& [key, node] : set)
    schema_table().reader().read_path(std::string(key.str()), key, node, r, issues);
  schema_table().apply(r, s);
  for (const auto& [path, place] : r.given) s.key_lines[path] = place.line;
  return issues;
}

std::optional<double> scenario_number(const Scenario& s, const std::string& path) {
  const auto f = schema_table().reader().find(path);
  if (!f) return std::nullopt;
  const KeySpec& k = table_keys()[f->first];
  const Value v = k.get(s);
  switch (k.kind) {
    case Kind::Real: return schema::in_key_units(std::get<double>(v), f->second ? f->second->pow10 : k.pow10);
    case Kind::Integer: return static_cast<double>(std::get<std::int64_t>(v));
    case Kind::Boolean: return std::get<bool>(v) ? 1.0 : 0.0;
    default: return std::nullopt;
  }
}

std::vector<std::string> scenario_keys() {
  std::vector<std::string> keys;
  for (const KeySpec& k : table_keys()) keys.push_back(k.path);
  return keys;
}

std::string check_scenario_keys(const std::vector<std::string>& keys) {
  for (const std::string& k : keys)
    if (const KeySpec* spec = schema_table().find(k); !spec || spec->path != k)
      return "holds '" + k + "', which is not a scenario key (see `bpm2d keys`)";
  return {};
}

std::string scenario_keys_markdown() { return schema::keys_markdown(table_keys(), Scenario{}); }

std::string scenario_to_toml(const Scenario& scenario) {
  std::ostringstream out;
  out << "# bpm2d scenario, fully resolved: every key, in scenario units (`bpm2d keys` documents them).\n";
  std::string section;
  // Top-level keys must come before any [section]: write them first.
  for (const bool top : {true, false}) {
    for (const KeySpec& k : table_keys()) {
      if (k.section().empty() != top) continue;
      if (k.section() != section) {
        section = k.section();
        out << "\n[" << section << "]\n";
      }
      out << k.name() << " = " << schema::value_text(k, k.get(scenario)) << "  # "
          << (k.unit.empty() || k.unit == "-" ? "" : k.unit + ": ") << k.doc << "\n";
    }
  }
  out << timeline_to_toml(scenario.timeline);  // after every section: [[timeline]]
  return out.str();
}

}  // namespace bpm2d
