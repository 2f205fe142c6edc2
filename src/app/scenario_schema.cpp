// The scenario schema: ONE table of keys drives parsing, defaults, validation messages, the
// `bpm2d keys` documentation and scenario_to_toml.
//
// Each entry: canonical path (section.key, the unit word in the key), value kind, unit and its scale to
// SI (a power of ten), allowed range, one-line doc, aliases (PFC names, with their own units) and an
// accessor into Scenario. Defaults are never written here: they are read from a default-constructed
// Scenario, so they live in one place, the settings structs.
//
// Unit scaling is done in decimal (the shortest decimal of the value with its exponent shifted), not
// by a floating-point multiply: "Ec_GPa = 16.9" gives exactly the double nearest 16.9e9, as the
// struct default 16.9e9 does, and saving then loading gives the same bits back.
//
// Alternatives rejected: a schema per section struct (the field list would be written again for
// saving and for docs); pointer-to-member chains (nested members need two hops; an accessor lambda
// covers both const and mutable use and a material section prefix).
#include "app/scenario_schema.h"

#include <toml++/toml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <optional>
#include <set>
#include <sstream>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>

#include "app/timeline_schema.h"
#include "app/toml_file.h"
#include "lab/format.h"

namespace bpm2d {

std::string toml_string(const std::string& s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (ch) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (c < 0x20 || c == 0x7F) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04X", c);
          out += buf;
        } else {
          out += ch;
        }
    }
  }
  return out + "\"";
}

namespace {

// ---------------------------------------------------------------------------------------------
// Numbers

/// The value times 10^k, computed on the shortest decimal of the value (exact for the values people
/// write: any decimal of up to 15 significant digits comes back as the double nearest it).
double shift10(double v, int k) {
  if (k == 0 || v == 0.0 || !std::isfinite(v)) return v;
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::scientific);
  std::string s(buf, res.ptr);
  const auto e = s.find('e');
  const int exponent = std::stoi(s.substr(e + 1)) + k;
  s = s.substr(0, e) + "e" + std::to_string(exponent);
  double out = 0.0;
  const auto back = std::from_chars(s.data(), s.data() + s.size(), out);
  if (back.ec == std::errc::result_out_of_range) return v * std::pow(10.0, k);  // over/underflow
  return out;
}

// ---------------------------------------------------------------------------------------------
// The table

enum class Kind { Real, Integer, Boolean, Text, Choice };

using Value = std::variant<double, std::int64_t, bool, std::string>;

struct Bound {
  double value;
  bool open;  ///< exclusive
};

struct Range {
  std::optional<Bound> lo, hi;

  bool contains(double v) const {  // false for NaN
    if (lo && !(lo->open ? v > lo->value : v >= lo->value)) return false;
    if (hi && !(hi->open ? v < hi->value : v <= hi->value)) return false;
    return true;
  }
  /// "(0, 1]", "> 0", ">= 1", "any"; bounds shifted by 10^k (for an alias in other units).
  std::string text(int k = 0) const {
    const auto b = [k](const Bound& x) { return number_text(shift10(x.value, k)); };
    if (lo && hi) {
      return std::string(lo->open ? "(" : "[") + b(*lo) + ", " + b(*hi) + (hi->open ? ")" : "]");
    }
    if (lo) return std::string(lo->open ? "> " : ">= ") + b(*lo);
    if (hi) return std::string(hi->open ? "< " : "<= ") + b(*hi);
    return "any";
  }
  bool two_sided() const { return lo && hi; }
};

Range above(double lo) { return {Bound{lo, true}, std::nullopt}; }
Range at_least(double lo) { return {Bound{lo, false}, std::nullopt}; }
/// between('(', 0, 1, ']') is (0, 1].
Range between(char left, double lo, double hi, char right) {
  return {Bound{lo, left == '('}, Bound{hi, right == ')'}};
}

struct Alias {
  std::string name;  ///< key name within the section
  int pow10 = 0;     ///< SI = value * 10^pow10
  std::string unit;
};

struct KeySpec {
  std::string path;  ///< "section.key", or "key" at the top level
  Kind kind = Kind::Real;
  std::string unit;  ///< "GPa", "-" (dimensionless), "" (not a number)
  int pow10 = 0;     ///< SI = value * 10^pow10
  Range range;
  std::string doc;
  std::vector<Alias> aliases;
  std::vector<std::string> choices;                                 ///< Kind::Choice
  std::string hint;                                                 ///< appended to an out-of-range message
  std::function<std::string(const std::string&)> check_text;        ///< Kind::Text: problem or ""
  std::string allowed_text = "any";                                 ///< Kind::Text: what check_text allows
  std::int64_t int_max = std::numeric_limits<std::int64_t>::max();  ///< Kind::Integer: the field's type
  std::function<void(Scenario&, const Value&)> set;                 ///< SI value in
  std::function<Value(const Scenario&)> get;                        ///< SI value out

  std::string section() const {
    const auto dot = path.find('.');
    return dot == std::string::npos ? std::string() : path.substr(0, dot);
  }
  std::string name() const {
    const auto dot = path.find('.');
    return dot == std::string::npos ? path : path.substr(dot + 1);
  }
};

// `field` is a generic accessor, [](auto& s) -> auto& { return s.x.y; }, usable on const and
// mutable scenarios alike.
template <class Access>
KeySpec real_key(std::string path, std::string unit, int pow10, Range range, std::string doc, Access field,
                 std::vector<Alias> aliases = {}) {
  KeySpec k;
  k.path = std::move(path);
  k.kind = Kind::Real;
  k.unit = std::move(unit);
  k.pow10 = pow10;
  k.range = range;
  k.doc = std::move(doc);
  k.aliases = std::move(aliases);
  k.set = [field](Scenario& s, const Value& v) { field(s) = std::get<double>(v); };
  k.get = [field](const Scenario& s) { return Value{static_cast<double>(field(s))}; };
  return k;
}

template <class Access>
KeySpec integer_key(std::string path, Range range, std::string doc, Access field) {
  KeySpec k;
  k.path = std::move(path);
  k.kind = Kind::Integer;
  k.unit = "-";
  k.range = range;
  k.doc = std::move(doc);
  using T = std::remove_cvref_t<decltype(field(std::declval<Scenario&>()))>;
  if constexpr (std::numeric_limits<T>::max() < std::numeric_limits<std::int64_t>::max()) {
    k.int_max = static_cast<std::int64_t>(std::numeric_limits<T>::max());
  }
  k.set = [field](Scenario& s, const Value& v) { field(s) = static_cast<T>(std::get<std::int64_t>(v)); };
  k.get = [field](const Scenario& s) { return Value{static_cast<std::int64_t>(field(s))}; };
  return k;
}

template <class Access>
KeySpec bool_key(std::string path, std::string doc, Access field) {
  KeySpec k;
  k.path = std::move(path);
  k.kind = Kind::Boolean;
  k.doc = std::move(doc);
  k.set = [field](Scenario& s, const Value& v) { field(s) = std::get<bool>(v); };
  k.get = [field](const Scenario& s) { return Value{static_cast<bool>(field(s))}; };
  return k;
}

template <class Access>
KeySpec text_key(std::string path, std::string doc, Access field,
                 std::function<std::string(const std::string&)> check = {}, std::string allowed = "any") {
  KeySpec k;
  k.path = std::move(path);
  k.kind = Kind::Text;
  k.doc = std::move(doc);
  k.check_text = std::move(check);
  k.allowed_text = std::move(allowed);
  k.set = [field](Scenario& s, const Value& v) { field(s) = std::get<std::string>(v); };
  k.get = [field](const Scenario& s) { return Value{std::string(field(s))}; };
  return k;
}

template <class E, class Access>
KeySpec choice_key(std::string path, std::string doc, std::vector<std::pair<std::string, E>> options,
                   Access field) {
  KeySpec k;
  k.path = std::move(path);
  k.kind = Kind::Choice;
  k.doc = std::move(doc);
  for (const auto& o : options) k.choices.push_back(o.first);
  k.set = [field, options](Scenario& s, const Value& v) {
    for (const auto& o : options) {
      if (o.first == std::get<std::string>(v)) field(s) = o.second;
    }
  };
  k.get = [field, options](const Scenario& s) {
    for (const auto& o : options) {
      if (o.second == field(s)) return Value{o.first};
    }
    return Value{std::string("?")};
  };
  return k;
}

#define BPM2D_FIELD(member) \
  [](auto& s) -> auto& { return s.member; }
#define BPM2D_MATERIAL(member) \
  [mat](auto& s) -> auto& { return mat(s).member; }

/// The paper's eq. 1 set of micro-properties (grain + cement) under [section]. `mat` is a generic
/// accessor to the MaterialSettings it fills. A further material (clumps, joints) is one more call.
template <class Access>
void add_material_keys(std::vector<KeySpec>& t, const std::string& section, Access mat) {
  const auto key = [&section](const char* name) { return section + "." + name; };
  t.push_back(real_key(key("density_kg_m3"), "kg/m^3", 0, above(0), "particle density",
                       BPM2D_MATERIAL(density), {{"density", 0, "kg/m^3"}}));
  t.push_back(real_key(key("Ec_GPa"), "GPa", 9, above(0),
                       "contact modulus Ec (paper eq. 3: particle kn = 2 t Ec)", BPM2D_MATERIAL(Ec),
                       {{"emod", 0, "Pa"}}));
  t.push_back(real_key(key("kn_ks"), "-", 0, above(0), "contact normal to shear stiffness ratio",
                       BPM2D_MATERIAL(kn_ks), {{"kratio", 0, "-"}}));
  t.push_back(real_key(key("mu"), "-", 0, at_least(0), "contact friction coefficient", BPM2D_MATERIAL(mu),
                       {{"fric", 0, "-"}}));
  t.push_back(real_key(key("pb_Ec_GPa"), "GPa", 9, at_least(0),
                       "parallel-bond modulus (bond kn = pb_Ec / (RA + RB)); 0 = no bond stiffness",
                       BPM2D_MATERIAL(pb_Ec), {{"pb_emod", 0, "Pa"}}));
  t.push_back(real_key(key("pb_kn_ks"), "-", 0, above(0), "bond normal to shear stiffness ratio",
                       BPM2D_MATERIAL(pb_kn_ks), {{"pb_kratio", 0, "-"}}));
  t.push_back(real_key(key("pb_lambda"), "-", 0, between('(', 0, 2, ']'),
                       "bond radius multiplier, R_bar = lambda min(RA, RB)", BPM2D_MATERIAL(pb_lambda),
                       {{"pb_rmul", 0, "-"}, {"pb_radius", 0, "-"}}));
  t.push_back(real_key(key("pb_tensile_MPa"), "MPa", 6, above(0),
                       "bond tensile strength sigma_c, mean of a normal distribution",
                       BPM2D_MATERIAL(pb_tensile.mean), {{"pb_ten", 0, "Pa"}, {"pb_nstrength", 0, "Pa"}}));
  t.push_back(real_key(key("pb_tensile_std_MPa"), "MPa", 6, at_least(0),
                       "standard deviation of the bond tensile strength", BPM2D_MATERIAL(pb_tensile.std)));
  t.push_back(real_key(key("pb_tensile_min_MPa"), "MPa", 6, at_least(0),
                       "lower cut of the bond tensile strength distribution: draws at or below it are "
                       "redrawn (0 = positive values only); must be below pb_tensile_MPa",
                       BPM2D_MATERIAL(pb_tensile.min)));
  t.push_back(real_key(key("pb_shear_MPa"), "MPa", 6, above(0),
                       "bond shear strength tau_c, mean of a normal distribution",
                       BPM2D_MATERIAL(pb_shear.mean), {{"pb_coh", 0, "Pa"}, {"pb_sstrength", 0, "Pa"}}));
  t.push_back(real_key(key("pb_shear_std_MPa"), "MPa", 6, at_least(0),
                       "standard deviation of the bond shear strength", BPM2D_MATERIAL(pb_shear.std)));
  t.push_back(real_key(key("pb_shear_min_MPa"), "MPa", 6, at_least(0),
                       "lower cut of the bond shear strength distribution: draws at or below it are "
                       "redrawn (0 = positive values only); must be below pb_shear_MPa",
                       BPM2D_MATERIAL(pb_shear.min)));
  t.push_back(real_key(key("pb_kn_Pa_m"), "Pa/m", 0, at_least(0),
                       "bond normal stiffness per area, given directly (Table 5's j_pb_kn); 0 = "
                       "pb_Ec / (RA + RB)",
                       BPM2D_MATERIAL(pb_kn), {{"pb_kn", 0, "Pa/m"}}));
  t.push_back(real_key(key("pb_softening"), "-", 0, between('[', 0, 100, ']'),
                       "bond tension-softening factor zeta: at its tensile strength a bond softens "
                       "linearly to zero over zeta times its elastic opening, then breaks; 0 = brittle "
                       "(the paper's bond; not a parameter of the paper)",
                       BPM2D_MATERIAL(pb_softening)));
}

std::string check_name(const std::string& s) {
  if (s.empty()) return "must not be empty";
  for (const char c : s) {
    const bool ok =
        (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
    if (!ok) return "may only hold letters, digits, '_' and '-'";
  }
  return {};
}

std::vector<KeySpec> build_schema() {
  std::vector<KeySpec> t;
  // Top level.
  t.push_back(text_key("name", "scenario name, [A-Za-z0-9_-]+ (names the output folder)", BPM2D_FIELD(name),
                       check_name, "[A-Za-z0-9_-]+"));
  t.push_back(text_key("description", "free text", BPM2D_FIELD(description)));
  t.push_back(
      integer_key("seed", at_least(0), "random seed (packing, radii, bond strengths)", BPM2D_FIELD(seed)));

  // [material]: the base (unclumped) material. Other material sections (clumps, joints) are one line each.
  add_material_keys(t, "material", BPM2D_FIELD(material));
  add_material_keys(t, "clump_material", BPM2D_FIELD(clump_material));
  add_material_keys(t, "joint_material", BPM2D_FIELD(joint_material));

  // [clump]: stiff grains as rigid clumps (paper section 2.1).
  t.push_back(real_key("clump.content", "-", 0, between('[', 0, 1, ')'),
                       "target clumped fraction of the solid area; 0 = no clumps",
                       BPM2D_FIELD(clumps.content)));
  t.push_back(real_key("clump.radius_mm", "mm", -3, above(0),
                       "mean clump radius (member centres "
                       "lie within it from the seed's centre)",
                       BPM2D_FIELD(clumps.radius)));
  t.push_back(real_key("clump.radius_spread_mm", "mm", -3, at_least(0),
                       "clump radius drawn uniform in [radius - spread, radius + spread]",
                       BPM2D_FIELD(clumps.radius_spread)));
  t.push_back(choice_key<InterfaceRule>("clump.interface_stiffness", "stiffness of clump-matrix pairs",
                                        {{"series", InterfaceRule::Series},
                                         {"clump", InterfaceRule::Clump},
                                         {"matrix", InterfaceRule::Matrix},
                                         {"weaker", InterfaceRule::Weaker}},
                                        BPM2D_FIELD(clumps.interface_stiffness)));
  t.push_back(choice_key<InterfaceRule>(
      "clump.interface_strength", "bond strength and friction of clump-matrix pairs",
      {{"weaker", InterfaceRule::Weaker}, {"clump", InterfaceRule::Clump}, {"matrix", InterfaceRule::Matrix}},
      BPM2D_FIELD(clumps.interface_strength)));
  t.push_back(real_key("clump.interface_strength_scale", "-", 0, between('(', 0, 10, ']'),
                       "multiplies the bond strengths of clump-matrix pairs after interface_strength "
                       "(not in the paper; 1 = the rule's values)",
                       BPM2D_FIELD(clumps.interface_strength_scale)));

  // [joint]: joint planes for the schistosity (paper section 3).
  t.push_back(bool_key("joint.enabled", "cut the specimen by a set of parallel joint planes",
                       BPM2D_FIELD(joints.enabled)));
  t.push_back(real_key("joint.dip_deg", "deg", 0, between('[', 0, 180, ']'),
                       "angle between the planes and the platens (0: sample 1, 90: sample 2)",
                       BPM2D_FIELD(joints.dip_deg)));
  t.push_back(real_key("joint.spacing_mm", "mm", -3, above(0), "mean distance between planes",
                       BPM2D_FIELD(joints.spacing)));
  t.push_back(real_key("joint.spacing_spread_mm", "mm", -3, at_least(0),
                       "spacing drawn uniform in [spacing - spread, spacing + spread]",
                       BPM2D_FIELD(joints.spacing_spread)));
  t.push_back(bool_key("joint.smooth",
                       "smooth-joint model (Mas Ivars et al. 2011): joint pairs act along the plane's "
                       "normal and slide along the plane, instead of the paper's bonds along the centre line",
                       BPM2D_FIELD(joints.smooth)));
  t.push_back(bool_key("joint.unclumped_only",
                       "only pairs of two unclumped particles take joint properties (the paper)",
                       BPM2D_FIELD(joints.unclumped_only)));

  // [flaws]: pre-existing open microcracks and random damage (core/flaws.h; issue #5).
  t.push_back(real_key("flaws.open_fraction", "-", 0, between('[', 0, 1, ')'),
                       "fraction of the bonds (not inside clumps) made open cracks: unbonded, with an "
                       "aperture to close before they carry load",
                       BPM2D_FIELD(flaws.open_fraction)));
  t.push_back(real_key("flaws.aperture_max_um", "um", -6, at_least(0),
                       "open-crack apertures drawn uniform in [0, aperture_max]",
                       BPM2D_FIELD(flaws.aperture_max)));
  t.push_back(real_key("flaws.normal_deg", "deg", 0, between('[', 0, 180, ']'),
                       "preferred crack normal from the loading axis (0: cracks perpendicular to the load)",
                       BPM2D_FIELD(flaws.normal_deg)));
  t.push_back(real_key("flaws.concentration", "-", 0, between('[', 0, 100, ']'),
                       "weight |cos(angle to the preferred normal)|^concentration; 0 = isotropic",
                       BPM2D_FIELD(flaws.concentration)));
  t.push_back(bool_key("flaws.conjugate",
                       "two crack sets, normals about +normal_deg and -normal_deg (symmetric about the load)",
                       BPM2D_FIELD(flaws.conjugate)));
  t.push_back(real_key("flaws.damage_fraction", "-", 0, between('[', 0, 1, ')'),
                       "fraction of the bonds broken at random with no aperture (pre-existing damage)",
                       BPM2D_FIELD(flaws.damage_fraction)));
  t.push_back(real_key("flaws.bridged_normal_ratio", "-", 0, between('[', 0, 1, ']'),
                       "0: open cracks lose their bond; > 0: they stay bridged, the bond's normal "
                       "stiffness scaled by this ratio (shear stiffness and strengths kept)",
                       BPM2D_FIELD(flaws.bridged_normal_ratio)));

  // [flat_joint]: flat-joint interfaces (core/flat_joint.h; Potyondy 2012), not in the paper.
  t.push_back(choice_key<FlatJointScope>(
      "flat_joint.scope",
      "bonded pairs made flat joints (Potyondy 2012) instead of parallel bond + contact; not in the paper",
      {{"none", FlatJointScope::None},
       {"matrix", FlatJointScope::Matrix},
       {"matrix_interface", FlatJointScope::MatrixInterface},
       {"all", FlatJointScope::All}},
      BPM2D_FIELD(flat_joint.scope)));
  t.push_back(integer_key("flat_joint.elements", between('[', 1, 4, ']'),
                          "elements per flat-joint interface (each breaks on its own)",
                          BPM2D_FIELD(flat_joint.elements)));

  // [specimen]: genesis (Potyondy & Cundall 2004, section 3.1).
  t.push_back(choice_key<SpecimenShape>(
      "specimen.shape", "specimen outline",
      {{"rectangle", SpecimenShape::Rectangle}, {"disk", SpecimenShape::Disk}}, BPM2D_FIELD(specimen.shape)));
  t.push_back(
      real_key("specimen.width_mm", "mm", -3, above(0), "rectangle width", BPM2D_FIELD(specimen.width)));
  t.push_back(real_key("specimen.height_mm", "mm", -3, above(0), "rectangle height (along the loading axis)",
                       BPM2D_FIELD(specimen.height)));
  t.push_back(
      real_key("specimen.diameter_mm", "mm", -3, above(0), "disk diameter", BPM2D_FIELD(specimen.diameter)));
  t.push_back(real_key("specimen.Rmin_mm", "mm", -3, above(0), "smallest particle radius",
                       BPM2D_FIELD(specimen.rmin)));
  t.push_back(real_key("specimen.Rmax_over_Rmin", "-", 0, at_least(1),
                       "largest over smallest radius (radii uniform in [Rmin, Rmax])",
                       BPM2D_FIELD(specimen.rmax_over_rmin)));
  t.push_back(real_key("specimen.porosity", "-", 0, between('(', 0, 1, ')'),
                       "2D porosity of the initial packing", BPM2D_FIELD(specimen.porosity)));
  t.push_back(real_key("specimen.isotropic_stress_MPa", "MPa", 6, at_least(0),
                       "isotropic stress installed before bonding", BPM2D_FIELD(specimen.isotropic_stress)));
  t.push_back(real_key("specimen.isotropic_tolerance", "-", 0, between('(', 0, 1, ']'),
                       "relative tolerance on the installed isotropic stress",
                       BPM2D_FIELD(specimen.isotropic_tolerance)));
  t.push_back(real_key("specimen.bond_gap_ratio", "-", 0, at_least(0),
                       "bond the pairs whose gap < ratio * min(RA, RB)",
                       BPM2D_FIELD(specimen.bond_gap_ratio)));
  t.push_back(integer_key("specimen.min_contacts", between('[', 0, 6, ']'),
                          "floater elimination: fewest contacts a particle must have",
                          BPM2D_FIELD(specimen.min_contacts)));
  t.push_back(bool_key("specimen.remove_loose_grains",
                       "remove the unbonded grains left standing above or below the specimen, where the "
                       "platens go (they would otherwise close a gap before loading it)",
                       BPM2D_FIELD(specimen.remove_loose_grains)));
  t.push_back(bool_key("specimen.relax_with_body_scaling",
                       "the relaxation after bonding runs with per-body density scaling (fewer steps to "
                       "rest; the same packing and bonds, another relaxed state)",
                       BPM2D_FIELD(specimen.relax_with_body_scaling)));
  t.push_back(choice_key<EquilibriumMeasure>(
      "specimen.equilibrium",
      "what genesis's equilibrium test sums: \"bodies\" (a clump's net force as one rigid grain, "
      "as PFC counts it) or \"particles\" (every clump member alone, the specimens made before; "
      "the same without clumps)",
      {{"bodies", EquilibriumMeasure::Bodies}, {"particles", EquilibriumMeasure::Particles}},
      BPM2D_FIELD(specimen.equilibrium)));

  // [solver]: time stepping.
  t.push_back(real_key("solver.damping", "-", 0, between('[', 0, 1, ')'), "local non-viscous damping alpha",
                       BPM2D_FIELD(solver.damping)));
  t.push_back(real_key("solver.dt_safety", "-", 0, between('(', 0, 1, ']'),
                       "time step = dt_safety * critical step", BPM2D_FIELD(solver.dt_safety)));
  t.push_back(
      real_key("solver.dt_s", "s", 0, at_least(0), "fixed time step; 0 = automatic", BPM2D_FIELD(solver.dt)));
  t.push_back(real_key("solver.mass_scale", "-", 0, at_least(1),
                       "density scaling for quasi-static runs; 1 = off", BPM2D_FIELD(solver.mass_scale)));
  t.push_back(bool_key("solver.body_scaling",
                       "per-body density scaling: each body's inertia raised so its critical step "
                       "reaches the unclumped particles' (quasi-static runs)",
                       BPM2D_FIELD(solver.body_scaling)));
  t.push_back(bool_key("solver.fix_rotation", "freeze all particle rotations (paper Fig. 8)",
                       BPM2D_FIELD(solver.fix_rotation)));
  t.push_back(integer_key("solver.threads", at_least(0), "OpenMP threads; 0 = all cores",
                          BPM2D_FIELD(solver.threads)));
  t.push_back(bool_key("solver.adapt_threads",
                       "time one thread against `threads` every 2,000 steps and use the faster (a "
                       "competing process can make more threads slower); same results either way",
                       BPM2D_FIELD(solver.adapt_threads)));
  t.push_back(integer_key("solver.parallel_min_particles", at_least(0),
                          "below this particle count the step runs serially (same results)",
                          BPM2D_FIELD(solver.parallel_min_particles)));

  // [wall]: rigid platens and genesis box.
  t.push_back(real_key("wall.kn_factor", "-", 0, above(0),
                       "wall normal stiffness over the particle kn = 2 t Ec", BPM2D_FIELD(wall.kn_factor)));

  // [test]: the laboratory procedure.
  t.push_back(choice_key<TestKind>(
      "test.kind", "laboratory test",
      {{"uniaxial", TestKind::Uniaxial}, {"brazilian", TestKind::Brazilian}, {"biaxial", TestKind::Biaxial}},
      BPM2D_FIELD(test.kind)));
  t.push_back(real_key("test.platen_velocity_m_s", "m/s", 0, between('(', 0, 1, ']'),
                       "speed of each platen (closing speed is twice this)",
                       BPM2D_FIELD(test.platen_velocity)));
  t.back().hint =
      "a platen faster than 1 m/s does not load the specimen quasi-statically (a stress wave crosses it "
      "instead); 0.02 m/s is the default";
  t.push_back(real_key("test.ramp_strain", "-", 0, at_least(0),
                       "axial strain over which the platen velocity ramps up",
                       BPM2D_FIELD(test.ramp_strain)));
  t.push_back(real_key("test.stop_fraction", "-", 0, between('(', 0, 1, ')'),
                       "stop once the stress falls below this fraction of the peak",
                       BPM2D_FIELD(test.stop_fraction)));
  t.push_back(real_key("test.max_axial_strain", "-", 0, between('(', 0, 0.5, ']'),
                       "hard stop at this axial strain", BPM2D_FIELD(test.max_axial_strain)));
  t.push_back(real_key("test.platen_friction", "-", 0, between('[', 0, 10, ']'),
                       "Coulomb friction between platens and particles (0: frictionless platens)",
                       BPM2D_FIELD(test.platen_friction)));
  t.push_back(
      real_key("test.jaw_radius_ratio", "-", 0, between('[', 0, 100, ']'),
               "Brazilian test: 0, flat platens; > 1, curved jaws of this radius over the disk's (ISRM: 1.5)",
               BPM2D_FIELD(test.jaw_radius_ratio)));
  t.back().hint = "a jaw must be wider than the disk it holds: 0 (flat) or above 1; ISRM suggests 1.5";
  t.push_back(
      real_key("test.loading_arc_deg", "deg", 0, between('[', 0, 90, ']'),
               "Brazilian test: 0, platens or jaws; > 0, the disk's rim particles within half this angle of "
               "the loaded diameter are held and moved as loading arcs",
               BPM2D_FIELD(test.loading_arc_deg)));
  t.back().hint = "ISRM's jaws touch a disk over about 10 deg at failure; 0 loads it with platens or jaws";
  t.push_back(real_key("test.confining_stress_MPa", "MPa", 6, between('[', 0, 1000, ']'),
                       "biaxial test: the confining stress the lateral walls hold (servo)",
                       BPM2D_FIELD(test.confining_stress)));
  t.push_back(real_key("test.servo_gain", "-", 0, between('(', 0, 1, ')'),
                       "biaxial test: the servo's share of the stress error corrected per step (PFC2D's "
                       "alpha; stable below 1)",
                       BPM2D_FIELD(test.servo_gain)));
  t.push_back(real_key("test.servo_integral", "-", 0, between('[', 0, 0.2, ']'),
                       "biaxial test: the servo's integral gain, the share of the stress error added "
                       "to each wall's integral term per step (0: PFC2D's proportional servo)",
                       BPM2D_FIELD(test.servo_integral)));
  t.push_back(real_key("test.stop_strain_over_peak", "-", 0, at_least(0),
                       "also stop once the axial strain passes this many times the peak's with the stress "
                       "below the peak (0: off; a confined specimen's residual plateau)",
                       BPM2D_FIELD(test.stop_strain_over_peak)));
  t.push_back(integer_key("test.record_every", at_least(1), "steps between samples of the time series",
                          BPM2D_FIELD(test.record_every)));
  t.push_back(integer_key("test.max_steps", at_least(1),
                          "the test stops as failed after this many steps without reaching its stop",
                          BPM2D_FIELD(test.max_steps)));
  t.push_back(real_key("test.max_wall_s", "s", 0, above(0),
                       "the test stops as failed after this much wall-clock time (a limit, not a result: "
                       "where it stops depends on the machine)",
                       BPM2D_FIELD(test.max_wall_seconds)));

  // [output]
  t.push_back(
      real_key("reference.lab_peak_MPa", "MPa", 6, at_least(0),
               "the laboratory's peak strength, compared with the run's in summary.json (0: not given)",
               BPM2D_FIELD(reference.lab_peak)));
  t.push_back(real_key("reference.lab_crack_initiation_over_peak", "-", 0, between('[', 0, 1, ']'),
                       "the laboratory's crack initiation / peak (0: not given)",
                       BPM2D_FIELD(reference.lab_crack_initiation_over_peak)));
  t.push_back(real_key("reference.lab_crack_damage_over_peak", "-", 0, between('[', 0, 1, ']'),
                       "the laboratory's crack damage / peak, read at the volumetric strain reversal; "
                       "compared with the run's volumetric reversal (0: not given)",
                       BPM2D_FIELD(reference.lab_crack_damage_over_peak)));
  t.push_back(real_key("reference.paper_crack_initiation_over_peak", "-", 0, between('[', 0, 1, ']'),
                       "a published model's crack initiation / peak (0: not given)",
                       BPM2D_FIELD(reference.paper_crack_initiation_over_peak)));
  t.push_back(real_key("reference.paper_crack_damage_over_peak", "-", 0, between('[', 0, 1, ']'),
                       "a published model's crack damage / peak, read from its crack count; compared with "
                       "the run's crack_damage_over_peak (0: not given)",
                       BPM2D_FIELD(reference.paper_crack_damage_over_peak)));
  t.push_back(text_key("output.dir", "output folder; empty = captures/<name>", BPM2D_FIELD(output.dir)));
  return t;
}

#undef BPM2D_FIELD
#undef BPM2D_MATERIAL

const std::vector<KeySpec>& schema() {
  static const std::vector<KeySpec> table = build_schema();
  return table;
}

// ---------------------------------------------------------------------------------------------
// Lookup and suggestions

struct Entry {
  const KeySpec* spec = nullptr;
  const Alias* alias = nullptr;  ///< null: the canonical name
};

struct Index {
  std::map<std::string, std::map<std::string, Entry>> sections;  ///< "" = top level
  std::set<std::string> section_names;                           ///< non-empty sections
};

const Index& index() {
  static const Index idx = [] {
    Index i;
    for (const KeySpec& k : schema()) {
      auto& sec = i.sections[k.section()];
      sec[k.name()] = {&k, nullptr};
      for (const Alias& a : k.aliases) sec[a.name] = {&k, &a};
      if (!k.section().empty()) i.section_names.insert(k.section());
    }
    return i;
  }();
  return idx;
}

std::string join_path(const std::string& section, const std::string& name) {
  return section.empty() ? name : section + "." + name;
}

/// "'material.Ec_GPa'" or "'material.emod' (alias of 'material.Ec_GPa')" for the nearest name, first
/// within `section`, then anywhere; empty when nothing is near enough.
std::string suggestion(const std::string& section, const std::string& bad) {
  const Index& idx = index();
  const std::size_t limit = std::max<std::size_t>(2, bad.size() / 3);
  const auto best_in = [&](bool same_section) -> std::string {
    std::size_t best = limit + 1;
    std::string found;
    const auto consider = [&](const std::string& name, const std::string& shown) {
      const std::size_t dist = edit_distance(bad, name);
      if (dist < best && dist < std::max(name.size(), bad.size())) {
        best = dist;
        found = shown;
      }
    };
    for (const auto& [sec, names] : idx.sections) {
      if (same_section && sec != section) continue;
      for (const auto& [name, entry] : names) {
        std::string shown = join_path(sec, name);  // (built by appending: GCC 12 -Wrestrict false alarm)
        shown.insert(0, 1, '\'');
        shown += '\'';
        if (entry.alias) shown += " (alias of '" + entry.spec->path + "')";
        consider(name, shown);
      }
    }
    if (!same_section || section.empty()) {
      for (const std::string& sec : idx.section_names) consider(sec, "'" + sec + "' (a section)");
      for (const std::string& sec : render_root_names()) consider(sec, "'" + sec + "' (a section)");
    }
    return found;
  };
  std::string s = best_in(true);
  if (s.empty()) s = best_in(false);
  return s;
}

// ---------------------------------------------------------------------------------------------
// Reading

SourcePlace place_of(const toml::source_region& r) {
  return {static_cast<std::uint32_t>(r.begin.line), static_cast<std::uint32_t>(r.begin.column)};
}

bool before(const SourcePlace& a, const SourcePlace& b) {
  return a.line != b.line ? a.line < b.line : a.column < b.column;
}

std::string in_quotes(const std::string& s) { return "\"" + s + "\""; }

struct Occurrence {
  SourcePlace place;
  std::string written;  ///< the name as written in its section
  bool alias = false;
};

class Reader {
 public:
  ScenarioKeysRead result;

  void read_table(const toml::table& root) {
    const Index& idx = index();
    for (const auto& [key, node] : root) {
      const std::string name(key.str());
      const auto& top = idx.sections.at("");
      if (const auto it = top.find(name); it != top.end()) {
        read_value(it->second, name, key, node);
      } else if (idx.section_names.count(name)) {
        if (const toml::table* sec = node.as_table()) {
          read_section(name, *sec);
        } else {
          issue(place_of(key.source()),
                "key '" + name + "' must be a table (a [" + name + "] section), got " + toml_type_name(node));
        }
      } else if (!is_render_root(name)) {  // [render] and [[timeline]]: timeline_schema.cpp
        unknown("", name, key);
      }
    }
    read_render_and_timeline(root, result.scenario, result.issues);
    for (const auto& [path, occ] : occurrences_) {
      result.given[path] = occ.front().place;
      if (occ.size() < 2) continue;
      std::vector<Occurrence> sorted = occ;
      std::sort(sorted.begin(), sorted.end(),
                [](const Occurrence& a, const Occurrence& b) { return before(a.place, b.place); });
      const auto how = [](const Occurrence& o) {
        return std::string(o.alias ? "as alias '" : "as '") + o.written + "'";
      };
      std::string msg = "key '" + path + "' given twice (";
      if (sorted[0].alias) msg += "here " + how(sorted[0]) + ", ";
      msg += "also " + how(sorted[1]) + " at line " + std::to_string(sorted[1].place.line) + ")";
      issue(sorted[0].place, msg);
      result.given[path] = sorted[0].place;
    }
    std::stable_sort(result.issues.begin(), result.issues.end(),
                     [](const ScenarioIssue& a, const ScenarioIssue& b) { return before(a.place, b.place); });
  }

  void issue(SourcePlace place, std::string message) { result.issues.push_back({place, std::move(message)}); }

 private:
  std::map<std::string, std::vector<Occurrence>> occurrences_;

  void read_section(const std::string& section, const toml::table& table) {
    const auto& names = index().sections.at(section);
    for (const auto& [key, node] : table) {
      const std::string name(key.str());
      if (const auto it = names.find(name); it != names.end()) {
        read_value(it->second, join_path(section, name), key, node);
      } else {
        unknown(section, name, key);
      }
    }
  }

  void unknown(const std::string& section, const std::string& name, const toml::key& key) {
    // A key name no scenario key comes near (a pasted line, a binary file) is shown cut short and
    // gets no suggestion; past the issues a reader would read, none is looked for (each costs an
    // edit distance to every key).
    constexpr std::size_t kLongest = 64;
    const std::string path = join_path(section, name);
    std::string msg =
        "unknown key '" + (path.size() > kLongest ? path.substr(0, kLongest) + "...' (" +
                                                        std::to_string(path.size()) + " characters)"
                                                  : path + "'");
    const std::string s = name.size() <= kLongest && result.issues.size() < kMaxScenarioIssuesShown
                              ? suggestion(section, name)
                              : std::string();
    msg += s.empty() ? " (`bpm2d keys` lists them all)" : " \xE2\x80\x94 did you mean " + s + "?";
    issue(place_of(key.source()), msg);
  }

 public:
  void read_value(const Entry& entry, const std::string& written_path, const toml::key& key,
                  const toml::node& node) {
    const KeySpec& spec = *entry.spec;
    const SourcePlace at_key = place_of(key.source());
    const SourcePlace at_value = place_of(node.source());
    occurrences_[spec.path].push_back({at_key, std::string(key.str()), entry.alias != nullptr});
    const std::string what = "key '" + written_path + "'";
    const std::string got = ", got " + toml_type_name(node);
    Value value;
    switch (spec.kind) {
      case Kind::Real: {
        double v = 0.0;
        if (const auto* f = node.as_floating_point()) {
          v = f->get();
        } else if (const auto* i = node.as_integer()) {
          v = static_cast<double>(i->get());
        } else {
          return issue(at_key, what + " must be a number" + got);
        }
        const int unit_pow10 = entry.alias ? entry.alias->pow10 : spec.pow10;
        const std::string& unit = entry.alias ? entry.alias->unit : spec.unit;
        if (!std::isfinite(v))
          return issue(at_value, what + " must be a finite number, got " + number_text(v));
        // The range is in the canonical key's units; check the value in those units.
        if (!spec.range.contains(shift10(v, unit_pow10 - spec.pow10))) {
          std::string msg = what + " must be " + (spec.range.two_sided() ? "in " : "") +
                            spec.range.text(spec.pow10 - unit_pow10);
          if (entry.alias && unit != "-") msg += " " + unit;
          msg += ", got " + number_text(v);
          if (!spec.hint.empty()) msg += ": " + spec.hint;
          return issue(at_value, msg);
        }
        // PFC's names take Pa: "emod = 16.9" is a modulus written in GPa, not a material of 16.9 Pa.
        if (entry.alias && unit == "Pa" && v > 0.0 && v < 1e3)
          return issue(at_value,
                       what + " is in Pa, got " + number_text(v) +
                           " Pa, which no rock has (moduli 1e9 to 1e11 Pa, strengths 1e5 to 1e9 Pa): "
                           "write it in Pa (" +
                           number_text(v) + "e9 for GPa, " + number_text(v) + "e6 for MPa), or use '" +
                           spec.path + "' in " + spec.unit);
        const double si = shift10(v, unit_pow10);
        if (!std::isfinite(si)) return issue(at_value, what + " is too large, got " + number_text(v));
        value = si;
        break;
      }
      case Kind::Integer: {
        const auto* i = node.as_integer();
        if (!i) return issue(at_key, what + " must be an integer" + got);
        const std::int64_t v = i->get();
        if (!spec.range.contains(static_cast<double>(v))) {
          return issue(at_value, what + " must be " + (spec.range.two_sided() ? "in " : "") +
                                     spec.range.text() + ", got " + std::to_string(v));
        }
        if (v > spec.int_max) {
          return issue(at_value,
                       what + " must be <= " + std::to_string(spec.int_max) + ", got " + std::to_string(v));
        }
        value = v;
        break;
      }
      case Kind::Boolean: {
        const auto* b = node.as_boolean();
        if (!b) return issue(at_key, what + " must be a boolean (true or false)" + got);
        value = b->get();
        break;
      }
      case Kind::Text: {
        const auto* s = node.as_string();
        if (!s) return issue(at_key, what + " must be a string" + got);
        if (spec.check_text) {
          if (const std::string problem = spec.check_text(s->get()); !problem.empty()) {
            return issue(at_value, what + " " + problem + ", got " + in_quotes(s->get()));
          }
        }
        value = s->get();
        break;
      }
      case Kind::Choice: {
        std::string options;
        for (const std::string& c : spec.choices) options += (options.empty() ? "" : ", ") + in_quotes(c);
        const auto* s = node.as_string();
        if (!s) return issue(at_key, what + " must be one of " + options + got);
        const std::string& v = s->get();
        if (std::find(spec.choices.begin(), spec.choices.end(), v) == spec.choices.end()) {
          std::string msg = what + " must be one of " + options + ", got " + in_quotes(v);
          const std::string near = nearest_name(v, spec.choices);
          if (!near.empty()) msg += " \xE2\x80\x94 did you mean " + in_quotes(near) + "?";
          return issue(at_key, msg);
        }
        value = v;
        break;
      }
    }
    spec.set(result.scenario, value);
  }
};

// ---------------------------------------------------------------------------------------------
// Writing

/// The value in the key's units, as a TOML float that loads back as exactly `si`.
/// An SI value in a key's units (10^pow10 SI): the value that scales back to exactly `si` where
/// one is within 8 ulps (a 16-17 digit value), so that writing it and reading it back is exact.
double in_key_units(double si, int pow10) {
  const double v = shift10(si, -pow10);
  if (shift10(v, pow10) == si) return v;
  double up = v, down = v;
  for (int i = 0; i < 8; ++i) {
    up = std::nextafter(up, std::numeric_limits<double>::infinity());
    down = std::nextafter(down, -std::numeric_limits<double>::infinity());
    if (shift10(up, pow10) == si) return up;
    if (shift10(down, pow10) == si) return down;
  }
  return v;
}

std::string toml_real(double si, int pow10) { return toml_float_text(in_key_units(si, pow10)); }

std::string value_text(const KeySpec& k, const Value& v) {
  switch (k.kind) {
    case Kind::Real: return toml_real(std::get<double>(v), k.pow10);
    case Kind::Integer: return std::to_string(std::get<std::int64_t>(v));
    case Kind::Boolean: return std::get<bool>(v) ? "true" : "false";
    case Kind::Text:
    case Kind::Choice: return toml_string(std::get<std::string>(v));
  }
  return {};
}

std::string markdown_cell(std::string s) {
  std::string out;
  for (const char c : s) {
    if (c == '|')
      out += "\\|";
    else
      out += c;
  }
  return out;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Public

ScenarioKeysRead read_scenario_keys(const std::string& text, const std::string& source_name,
                                    const Scenario& start) {
  Reader reader;
  reader.result = keys_read_from(start);
  toml::table root;
  try {
    root = toml::parse(text, source_name);
  } catch (const toml::parse_error& err) {
    reader.issue(place_of(err.source()), "TOML syntax error: " + std::string(err.description()));
    return std::move(reader.result);
  }
  reader.read_table(root);
  return std::move(reader.result);
}

ScenarioKeysRead keys_read_from(const Scenario& start) {
  ScenarioKeysRead r;
  r.scenario = start;
  for (const auto& [key, line] : start.key_lines) r.given.emplace(key, SourcePlace{});
  return r;
}

namespace {
/// The schema's entry for a key path as written (canonical or alias); null when none.
const Entry* entry_of(const std::string& path) {
  const auto dot = path.find('.');
  const std::string section = dot == std::string::npos ? "" : path.substr(0, dot);
  const std::string name = dot == std::string::npos ? path : path.substr(dot + 1);
  const auto sec = index().sections.find(section);
  if (sec == index().sections.end()) return nullptr;
  const auto it = sec->second.find(name);
  return it == sec->second.end() ? nullptr : &it->second;
}
}  // namespace

std::vector<ScenarioIssue> set_scenario_numbers(Scenario& s,
                                                const std::vector<std::pair<std::string, double>>& set) {
  Reader reader;
  reader.result.scenario = std::move(s);
  for (const auto& [path, v] : set) {
    const Entry* e = entry_of(path);
    if (!e) {
      reader.issue({}, "unknown key '" + path + "' (`bpm2d keys` lists them all)");
      continue;
    }
    // The value as a file would hold it for this key: true or false, an integer, or a number.
    const toml::key key(path);
    switch (e->spec->kind) {
      case Kind::Boolean: reader.read_value(*e, path, key, toml::value<bool>(v != 0.0)); break;
      case Kind::Integer: reader.read_value(*e, path, key, toml::value<std::int64_t>(std::llround(v))); break;
      case Kind::Real: reader.read_value(*e, path, key, toml::value<double>(v)); break;
      case Kind::Text:
      case Kind::Choice: reader.issue({}, "key '" + path + "' takes text, not a number"); break;
    }
  }
  s = std::move(reader.result.scenario);
  return std::move(reader.result.issues);
}

std::optional<double> scenario_number(const Scenario& s, const std::string& path) {
  const Entry* e = entry_of(path);
  if (!e) return std::nullopt;
  const Value v = e->spec->get(s);
  switch (e->spec->kind) {
    case Kind::Real: return in_key_units(std::get<double>(v), e->alias ? e->alias->pow10 : e->spec->pow10);
    case Kind::Integer: return static_cast<double>(std::get<std::int64_t>(v));
    case Kind::Boolean: return std::get<bool>(v) ? 1.0 : 0.0;
    case Kind::Text:
    case Kind::Choice: return std::nullopt;
  }
  return std::nullopt;
}

std::vector<std::string> scenario_keys() {
  std::vector<std::string> keys;
  for (const KeySpec& k : schema()) keys.push_back(k.path);
  return keys;
}

std::string scenario_keys_markdown() {
  const Scenario defaults;
  std::ostringstream md;
  md << "| key | type | unit | default | allowed | aliases | description |\n"
     << "|---|---|---|---|---|---|---|\n";
  for (const KeySpec& k : schema()) {
    std::string type, allowed;
    switch (k.kind) {
      case Kind::Real:
        type = "float";
        allowed = k.range.text();
        break;
      case Kind::Integer:
        type = "integer";
        allowed = k.range.text();
        break;
      case Kind::Boolean:
        type = "boolean";
        allowed = "true, false";
        break;
      case Kind::Text:
        type = "string";
        allowed = k.allowed_text;
        break;
      case Kind::Choice:
        type = "string";
        for (const std::string& c : k.choices) allowed += (allowed.empty() ? "" : ", ") + in_quotes(c);
        break;
    }
    std::string aliases;
    for (const Alias& a : k.aliases) {
      aliases += (aliases.empty() ? "" : ", ") + std::string("`") + a.name + "`";
      if (a.unit != k.unit) aliases += " (" + a.unit + ")";
    }
    md << "| `" << k.path << "` | " << type << " | " << k.unit << " | `"
       << markdown_cell(value_text(k, k.get(defaults))) << "` | " << markdown_cell(allowed) << " | "
       << aliases << " | " << markdown_cell(k.doc) << " |\n";
  }
  return md.str();
}

std::string scenario_to_toml(const Scenario& scenario) {
  std::ostringstream out;
  out << "# bpm2d scenario, fully resolved: every key, in scenario units (`bpm2d keys` documents them).\n";
  std::string section;
  // Top-level keys must come before any [section]: write them first.
  for (const bool top : {true, false}) {
    for (const KeySpec& k : schema()) {
      if (k.section().empty() != top) continue;
      if (k.section() != section) {
        section = k.section();
        out << "\n[" << section << "]\n";
      }
      out << k.name() << " = " << value_text(k, k.get(scenario)) << "  # "
          << (k.unit.empty() || k.unit == "-" ? "" : k.unit + ": ") << k.doc << "\n";
    }
  }
  out << render_and_timeline_to_toml(scenario);  // after every section: [render], [[timeline]]
  return out.str();
}

std::string format_scenario_issue(const std::string& source_name, const ScenarioIssue& issue) {
  std::string s = source_name + ":";
  if (issue.place.line > 0) {
    s += std::to_string(issue.place.line) + ":";
    if (issue.place.column > 0) s += std::to_string(issue.place.column) + ":";
  }
  return s + " " + issue.message;
}

}  // namespace bpm2d
