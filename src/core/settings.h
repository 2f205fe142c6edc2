// Settings for the World and its laws: plain structs, SI units inside, defaults on every field.
// The scenario schema (src/app/scenario_schema.cpp) fills these from TOML keys that carry their unit
// (Ec_GPa, Rmin_mm, ...) and validates them; runtime state is then built from them.
#pragma once

#include <cstdint>
#include <string>

namespace bpm2d {

/// A strength drawn per bond from normal(mean, std), truncated to positive values.
struct StrengthSettings {
  double mean = 30e6;  ///< Pa
  double std = 0.0;    ///< Pa
};

/// Micro-properties of one material (the paper's eq. 1 sets: grain + cement).
struct MaterialSettings {
  double density = 3210.0;     ///< kg/m^3
  double Ec = 16.9e9;          ///< Pa, particle (contact) modulus; kn_p = 2 t Ec
  double kn_ks = 2.5;          ///< contact normal/shear stiffness ratio
  double mu = 0.1;             ///< contact friction coefficient
  double pb_Ec = 16.9e9;       ///< Pa, parallel-bond modulus; kn_bar = pb_Ec / (RA + RB)
  double pb_kn_ks = 2.5;       ///< bond normal/shear stiffness ratio
  double pb_lambda = 1.0;      ///< bond radius multiplier, R_bar = lambda min(RA, RB)
  StrengthSettings pb_tensile{30e6, 8e6};  ///< sigma_c
  StrengthSettings pb_shear{30e6, 8e6};    ///< tau_c
};

enum class SpecimenShape : std::uint8_t { Rectangle, Disk };

/// Specimen genesis (Potyondy & Cundall 2004, section 3.1).
struct GenesisSettings {
  SpecimenShape shape = SpecimenShape::Rectangle;
  double width = 0.050;            ///< m (rectangle)
  double height = 0.100;           ///< m (rectangle)
  double diameter = 0.050;         ///< m (disk)
  double rmin = 0.45e-3;           ///< m
  double rmax_over_rmin = 1.66;    ///< -
  double porosity = 0.16;          ///< 2D porosity of the initial packing, in (0, 1)
  double isotropic_stress = 0.1e6; ///< Pa, installed before bonding
  double isotropic_tolerance = 0.5;///< relative tolerance on the installed isotropic stress
  double bond_gap_ratio = 1e-3;    ///< bond pairs whose gap < ratio * min(RA, RB)
  int min_contacts = 3;            ///< floater elimination threshold
};

/// Time stepping.
struct StepSettings {
  double damping = 0.7;       ///< local non-viscous damping alpha, in [0, 1)
  double dt_safety = 0.8;     ///< dt = safety * dt_crit, in (0, 1]
  double dt = 0.0;            ///< s; 0 = automatic (safety * critical)
  double mass_scale = 1.0;    ///< density scaling for quasi-static runs (>= 1; 1 = off)
  bool fix_rotation = false;  ///< freeze all particle rotations (paper Fig. 8)
  int threads = 0;            ///< OpenMP threads; 0 = all cores
  int parallel_min_particles = 2000;  ///< below this the step runs serially (same results)
};

/// Rigid walls (platens and genesis box): linear normal springs, frictionless.
struct WallSettings {
  double kn_factor = 1.0;  ///< wall stiffness = kn_factor * (particle kn_p = 2 t Ec)
};

}  // namespace bpm2d
