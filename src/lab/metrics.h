// What is measured from a test's time series (paper sections 2.2, 2.3.2, 4.2, 4.4; PHYSICS.md).
#pragma once

#include <cstdint>
#include <vector>

namespace bpm2d {

/// One sample of a platen test. Compression positive, lateral expansion negative.
struct Sample {
  std::int64_t step = 0;
  double time = 0.0;            ///< s
  double axial_strain = 0.0;    ///< platen gap change / initial gap
  double lateral_strain = 0.0;  ///< gauge width change / initial width (expansion negative)
  double axial_stress = 0.0;    ///< Pa: mean platen force / (W t) (UCS) or 2F/(pi D t) (Brazilian)
  double platen_force = 0.0;    ///< N per metre of thickness, mean of the two platens
  std::int64_t cracks_tension = 0;
  std::int64_t cracks_shear = 0;
  std::int64_t cracks() const { return cracks_tension + cracks_shear; }
  /// 2D volumetric strain (area change): axial + lateral.
  double volumetric_2d() const { return axial_strain + lateral_strain; }
  /// The paper's eq. 5 (cylinder form): axial + 2 lateral.
  double volumetric_eq5() const { return axial_strain + 2.0 * lateral_strain; }
};

struct Metrics {
  std::size_t peak_index = 0;
  double peak_stress = 0.0;         ///< Pa
  double peak_strain = 0.0;
  double youngs_modulus = 0.0;      ///< Pa, secant from the start to 50 % of peak
  double poisson_ratio = 0.0;       ///< -d(lateral)/d(axial) over the same range
  double crack_initiation = 0.0;    ///< Pa, stress when the crack count reaches 2 % of that at peak
  double crack_damage = 0.0;        ///< Pa, crack-acceleration point (hinge fit, see metrics.cpp)
  std::size_t initiation_index = 0; ///< the samples of crack initiation and crack damage
  std::size_t damage_index = 0;
  double crack_damage_volumetric_2d = 0.0;   ///< Pa, stress at the 2D volumetric-strain reversal
  double crack_damage_volumetric_eq5 = 0.0;  ///< Pa, same with the paper's eq. 5
  std::int64_t cracks_at_peak = 0;
  std::int64_t cracks_tension = 0;  ///< at the end of the test
  std::int64_t cracks_shear = 0;
  bool has_peak = false;            ///< a post-peak drop was seen
};

/// initiation_fraction: the crack-count fraction of the count at peak for crack initiation (0.02).
Metrics analyze(const std::vector<Sample>& series, double initiation_fraction = 0.02);

/// Crack-acceleration point on the pre-peak crack count vs axial strain: the hinge of the
/// continuous two-segment least-squares fit N = c0 + c1 (e - e_b) + c2 max(0, e - e_b), with e_b over
/// the samples between crack initiation and peak. Returns the sample index of the hinge.
std::size_t crack_acceleration_index(const std::vector<Sample>& series, std::size_t first,
                                     std::size_t last);

}  // namespace bpm2d
