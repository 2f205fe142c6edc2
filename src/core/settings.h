// Settings for the World and its laws: plain structs, SI units inside, defaults on every field.
// The scenario schema (src/app/scenario_schema.cpp) fills these from TOML keys that carry their unit
// (Ec_GPa, Rmin_mm, ...) and validates them; runtime state is then built from them.
#pragma once

#include <cstdint>
#include <string>

namespace bpm2d {

/// A strength drawn per bond from normal(mean, std), truncated (by redrawing) to values above
/// `min`; min = 0 keeps only the positive values, as PFC does. A min above 0 cuts off the weak
/// tail of the distribution; mean and std stay those of the untruncated normal.
struct StrengthSettings {
  double mean = 30e6;  ///< Pa
  double std = 0.0;    ///< Pa
  double min = 0.0;    ///< Pa, below mean
};

/// Micro-properties of one material (the paper's eq. 1 sets: grain + cement).
struct MaterialSettings {
  double density = 3210.0;                 ///< kg/m^3
  double Ec = 16.9e9;                      ///< Pa, particle (contact) modulus; kn_p = 2 t Ec
  double kn_ks = 2.5;                      ///< contact normal/shear stiffness ratio
  double mu = 0.1;                         ///< contact friction coefficient
  double pb_Ec = 16.9e9;                   ///< Pa, parallel-bond modulus; kn_bar = pb_Ec / (RA + RB)
  double pb_kn_ks = 2.5;                   ///< bond normal/shear stiffness ratio
  double pb_lambda = 1.0;                  ///< bond radius multiplier, R_bar = lambda min(RA, RB)
  StrengthSettings pb_tensile{30e6, 8e6};  ///< sigma_c
  StrengthSettings pb_shear{30e6, 8e6};    ///< tau_c
  /// Pa/m; when > 0 the bond normal stiffness is this value, not pb_Ec / (RA + RB) (the paper
  /// gives the joint bond stiffness this way: j_pb_kn = 8.5e12 Pa/m, Table 5).
  double pb_kn = 0.0;
  /// Bond tension-softening factor zeta (core/parallel_bond.h): a bond at its tensile strength
  /// softens linearly to zero over zeta times its elastic opening at strength; 0 = brittle (the
  /// paper's and Potyondy and Cundall's bond). Not a parameter of the paper.
  double pb_softening = 0.0;
};

/// How a pair joining two different materials (a clump and the matrix) gets its properties.
enum class InterfaceRule : std::uint8_t {
  Series,  ///< stiffness: the two halves in series (kn = 1/(1/knA + 1/knB), bond 1/(RA/EA + RB/EB))
  Clump,   ///< the clump material's values
  Matrix,  ///< the matrix (unclumped) material's values
  Weaker,  ///< the smaller of the two values, property by property
};

/// Clumps: rigid groups of particles for stiff grains (quartz), paper section 2.1.
struct ClumpSettings {
  double content = 0.0;            ///< target clumped fraction of the solid area, in [0, 1); 0 = none
  double radius = 0.64e-3;         ///< m, mean clump radius
  double radius_spread = 0.32e-3;  ///< m, radius drawn uniform in [radius - spread, radius + spread]
  /// Stiffness rule at clump-matrix pairs (contact and bond); strengths follow interface_strength.
  InterfaceRule interface_stiffness = InterfaceRule::Series;
  /// Strength (and friction) rule at clump-matrix pairs. Weaker by default: the cement between a
  /// quartz grain and mica is no stronger than mica's, which lets cracks start at grain boundaries
  /// (paper Fig. 26). Pairs between two different clumps use the clump material.
  InterfaceRule interface_strength = InterfaceRule::Weaker;
  /// Multiplies the bond strengths (tensile and shear) of clump-matrix pairs after the strength
  /// rule: a quartz-mica boundary weaker (or stronger) than either mineral. 1 = the rule's values.
  /// Not a parameter of the paper.
  double interface_strength_scale = 1.0;
};

/// Joint planes (schistosity), paper section 3.
struct JointSettings {
  bool enabled = false;
  double dip_deg = 0.0;            ///< angle between the planes and the platens (0 = sample 1)
  double spacing = 2e-3;           ///< m, mean distance between planes
  double spacing_spread = 0.2e-3;  ///< m, spacing drawn uniform in [spacing - spread, + spread]
  /// true: only pairs of two unclumped particles take joint properties (the paper: "the rest
  /// unclumped particles were divided by joint planes"); false: every pair a plane separates.
  bool unclumped_only = true;
  /// false: pairs on a plane take the joint set in the paper's model (linear contact and parallel
  /// bond along the centre line); true: the smooth-joint model along the plane (smooth_joint.h).
  bool smooth = false;
};

/// Which bonded pairs a flat joint (flat_joint.h; Potyondy 2012) takes over. Not in the paper.
enum class FlatJointScope : std::uint8_t {
  None,             ///< the paper's parallel bonds everywhere
  Matrix,           ///< mica-mica pairs
  MatrixInterface,  ///< mica-mica and quartz-mica pairs
  All,              ///< every bonded pair (joint-plane pairs too, unless smooth joints)
};

struct FlatJointSettings {
  FlatJointScope scope = FlatJointScope::None;
  int elements = 2;  ///< elements per interface, 1..4
};

enum class SpecimenShape : std::uint8_t { Rectangle, Disk };

/// What "in equilibrium" sums when genesis cycles until the unbalanced-force ratio is small
/// (World::unbalanced_force_ratio). Bodies: each free particle's net force and each clump's net
/// force on the rigid body, as PFC counts a clump (one body). Particles: each particle's own net
/// force, clump members one by one, the measure before clumps counted as bodies; a member's net
/// force is its share of the grain's contact forces and does not vanish when the grain is at
/// rest, so with clumps this ratio stays near 0.9 and the relaxation runs to its step cap.
enum class EquilibriumMeasure : std::uint8_t { Bodies, Particles };

/// Specimen genesis (Potyondy & Cundall 2004, section 3.1).
struct SpecimenSettings {
  SpecimenShape shape = SpecimenShape::Rectangle;
  double width = 0.050;              ///< m (rectangle)
  double height = 0.100;             ///< m (rectangle)
  double diameter = 0.050;           ///< m (disk)
  double rmin = 0.45e-3;             ///< m
  double rmax_over_rmin = 1.66;      ///< -
  double porosity = 0.16;            ///< 2D porosity of the initial packing, in (0, 1)
  double isotropic_stress = 0.1e6;   ///< Pa, installed before bonding
  double isotropic_tolerance = 0.5;  ///< relative tolerance on the installed isotropic stress
  double bond_gap_ratio = 1e-3;      ///< bond pairs whose gap < ratio * min(RA, RB)
  int min_contacts = 3;              ///< floater elimination threshold
  /// Remove the unbonded grains left standing above or below the specimen, where the platens go
  /// (remove_protruding_loose_grains, genesis.h): a platen resting on one closes a gap before it
  /// loads the specimen. A specimen without any is left exactly as it was.
  bool remove_loose_grains = true;
  /// The equilibrium test of every cycling stage (EquilibriumMeasure). The same for specimens
  /// without clumps; with clumps, Particles reproduces the specimens made before bodies counted.
  EquilibriumMeasure equilibrium = EquilibriumMeasure::Bodies;
  /// The relaxation after bonding runs with per-body density scaling (SolverSettings::body_scaling's
  /// rule): it only has to reach rest, and the clumps' rotation no longer sets its time step. The
  /// packing and the bonds are the same; the relaxed state is another one at rest. Off: the
  /// specimens made before, bit for bit.
  bool relax_with_body_scaling = false;
  /// Genesis before bonding (expansion, isotropic stress) as a dynamic relaxation: each particle's
  /// mass and inertia scaled, lighter or heavier, so that all share the stiffest particle's critical
  /// step, and the frictionless packing's inert shear springs left out of that step (about 16 %
  /// longer); the masses are fictitious there, as the packing is a static answer, so its residual
  /// velocities are zeroed before the floaters are re-seated. DanBa, 60 seeds:
  /// these stages' 30,800 steps become 19,400 (src/core/README.md, "Genesis by dynamic
  /// relaxation"). Off: the specimens made before, bit for bit.
  bool genesis_density_scaling = false;
  /// The unbalanced-force ratio that ends each radius-expansion stage but the last (genesis.cpp,
  /// stage 2). Below the last stage the packing is looser than jammed (DanBa: wall stress under
  /// 8 kPa, against 17.7 MPa after the last stage and 0.1 MPa installed): a stage only lets the
  /// overlaps of its radius step die away, and there is no stress to bring to rest. The last stage,
  /// the isotropic stress and the relaxation keep their ratios. 0.01: the specimens made before.
  /// 0.03 saves 5,600 of DanBa's steps but 0.3 s only, and a new packing that failed the 10-seed
  /// no-change check (src/core/README.md, "Genesis"): no built-in scenario sets it.
  double expansion_rest_ratio = 1e-2;
};

/// Time stepping.
struct SolverSettings {
  double damping = 0.7;     ///< local non-viscous damping alpha, in [0, 1)
  double dt_safety = 0.8;   ///< dt = safety * dt_crit, in (0, 1]
  double dt = 0.0;          ///< s; 0 = automatic (safety * critical)
  double mass_scale = 1.0;  ///< density scaling for quasi-static runs (>= 1; 1 = off)
  /// Per-body density scaling (PFC's quasi-static practice): every body, a particle or a clump,
  /// gets its own translational and rotational inertial mass, raised where needed so that its
  /// critical step is at least the smallest translational critical step of an unclumped particle;
  /// the time step then follows that particle instead of the stiffest clump rotation. Gravity-free
  /// quasi-static loading only: the inertia changes, the stiffnesses and strengths do not.
  bool body_scaling = false;
  bool fix_rotation = false;  ///< freeze all particle rotations (paper Fig. 8)
  int threads = 0;            ///< OpenMP threads; 0 = all cores
  /// Let the step switch between one thread and `threads` by timing both now and then
  /// (thread_governor.h); results are the same either way.
  bool adapt_threads = true;
  int parallel_min_particles = 2000;  ///< below this the step runs serially (same results)
};

/// Rigid walls (platens and genesis box): linear normal springs, frictionless.
struct WallSettings {
  double kn_factor = 1.0;  ///< wall stiffness = kn_factor * (particle kn_p = 2 t Ec)
};

/// t: the disks' thickness (m). 2D disks of unit thickness, so forces are per metre.
inline constexpr double kThickness = 1.0;

/// A particle's normal stiffness kn_p = 2 t Ec (pairs combine theirs in series: t Ec for equal
/// disks), and its shear stiffness kn_p / (kn/ks).
inline double particle_kn(const MaterialSettings& m) { return 2.0 * kThickness * m.Ec; }
inline double particle_ks(const MaterialSettings& m) { return 2.0 * kThickness * m.Ec / m.kn_ks; }

/// A platen's or genesis wall's normal stiffness: kn_factor times the particle's 2 t Ec (not in
/// series with it; src/core/README.md says what that does to E).
inline double wall_kn(const WallSettings& w, const MaterialSettings& m) { return w.kn_factor * 2.0 * m.Ec; }

}  // namespace bpm2d
