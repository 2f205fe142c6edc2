// Settings of the laboratory procedures: plain structs, SI units, defaults on every field.
#pragma once

#include <cstdint>

namespace bpm2d {

/// Biaxial: a rectangle between two platens and two lateral walls held at a confining stress by
/// a servo (PFC2D's classic biaxial test, rigid walls), loaded axially by the platens.
enum class TestKind : std::uint8_t { Uniaxial, Brazilian, Biaxial };

/// Uniaxial compression (UCS), Brazilian and biaxial loading: both platens move towards each other.
struct TestSettings {
  TestKind kind = TestKind::Uniaxial;
  double platen_velocity = 0.02;   ///< m/s, each platen (closing speed is twice this)
  double ramp_strain = 2e-4;       ///< platen velocity ramps up linearly over this axial strain
  double stop_fraction = 0.8;      ///< stop once stress falls below this fraction of peak (post-peak)
  double max_axial_strain = 0.03;  ///< hard stop
  int record_every = 50;           ///< steps between samples of the time series
  /// Coulomb friction between the platens and the particles (0: frictionless, as in Potyondy and
  /// Cundall 2004). The platens' shear stiffness is their normal stiffness over the matrix kn/ks.
  double platen_friction = 0.0;
  /// Brazilian test only: 0, flat platens; > 0, curved jaws of this many times the disk's radius
  /// (ISRM's suggested method: 1.5), so the load spreads over an arc instead of a rim particle.
  double jaw_radius_ratio = 0.0;
  /// Brazilian test only: 0, the platens (flat or jaws) load the disk; > 0, deg, loading arcs: the
  /// disk's rim particles within half this angle of the loaded diameter, top and bottom, are held
  /// (PFC's fix on x, y and rotation) and moved at the platen velocity, keeping their bonds to the
  /// disk, so the load enters over an arc of this angle and the disk has no rigid-body mode to
  /// drift in. The load is the force the disk exerts on each arc.
  double loading_arc_deg = 0.0;
  /// Biaxial test only: the confining stress (Pa) the lateral walls hold. Before the axial loading
  /// the platens and the lateral walls servo the specimen to it (isotropic), then the platens load
  /// at platen_velocity while the lateral walls keep it.
  double confining_stress = 0.0;
  /// Biaxial test only: the servo's gain alpha (PFC2D's rule): a wall moves u = alpha A (sigma
  /// target - sigma) / (k_wall N dt) per unit time, N its particle contacts, so one step corrects
  /// alpha of the stress error (stable below 1), at most 10 times the platen velocity.
  double servo_gain = 0.5;
  /// Biaxial test only, during the loading: the servo's integral gain beta: each step a wall adds
  /// beta of its stress error to an integral term that drives it with the error (0: PFC2D's
  /// proportional servo, which trails a specimen that widens at a steady rate). The default,
  /// servo_gain / 5, is just below the loop's critical damping (beta = alpha / 4 for a wall
  /// against a spring: src/lab/README.md, "Confined tests").
  double servo_integral = 0.1;
  /// Stop once the axial strain passes this many times the strain of the peak so far with the
  /// stress below that peak (0: off): a confined specimen that no longer softens to stop_fraction
  /// ends on its residual plateau instead of running to max_axial_strain.
  double stop_strain_over_peak = 0.0;
  /// Limits that end a test which would otherwise run on (a loading far too slow, a stop that is
  /// never met): the test stops as failed (TestFailed) with what it has. Generous defaults: 100
  /// times the steps of the slowest committed test (420,550), a day of wall-clock time.
  std::int64_t max_steps = 50'000'000;
  double max_wall_seconds = 86'400.0;
};

}  // namespace bpm2d
