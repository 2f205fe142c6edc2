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

/// The continuous three-segment least-squares fit of crack count vs axial strain between crack
/// initiation and peak (crack_three_segment_fit below).
struct ThreeSegmentFit {
  bool found = false;            ///< false: too few samples or no fit with both rates rising
  std::size_t first_hinge = 0;   ///< sample indices of e1 and e2
  std::size_t second_hinge = 0;
  double first_rise_z = 0.0;     ///< z of the rate rise at e1: cracks from e1 to e2 against the rate before e1 (Poisson)
};

struct Metrics {
  std::size_t peak_index = 0;
  double peak_stress = 0.0;         ///< Pa
  double peak_strain = 0.0;
  double youngs_modulus = 0.0;      ///< Pa, secant from the start to 50 % of peak
  double poisson_ratio = 0.0;       ///< -d(lateral)/d(axial) over the same range
  double crack_initiation = 0.0;    ///< Pa, stress when the crack count reaches 2 % of that at peak
  /// Pa, "the point that the crack numbers start to accelerate" (paper section 4.4): the first bend
  /// of crack_fit where its rate rise passes kCrackRateRiseZ; otherwise (one bend, or a first bend
  /// on counting noise) the two-segment hinge.
  double crack_damage = 0.0;
  double crack_damage_two_segment = 0.0;  ///< Pa, the hinge of the two-segment fit (the earlier reading)
  std::size_t initiation_index = 0; ///< the samples of crack initiation and crack damage
  std::size_t damage_index = 0;
  std::size_t damage_two_segment_index = 0;
  ThreeSegmentFit crack_fit;        ///< the fit crack damage was read from (found = false: none)
  double crack_damage_volumetric_2d = 0.0;   ///< Pa, stress at the 2D volumetric-strain reversal
  double crack_damage_volumetric_eq5 = 0.0;  ///< Pa, same with the paper's eq. 5
  std::int64_t cracks_at_peak = 0;
  std::int64_t cracks_tension = 0;  ///< at the end of the test
  std::int64_t cracks_shear = 0;
  bool has_peak = false;            ///< a post-peak drop was seen
  /// A stress as a fraction of the peak (0 when there is no peak).
  double over_peak(double stress) const { return peak_stress > 0 ? stress / peak_stress : 0.0; }
};

/// initiation_fraction: the crack-count fraction of the count at peak for crack initiation (0.02).
Metrics analyze(const std::vector<Sample>& series, double initiation_fraction = 0.02);

/// The two-segment reading of crack damage on the pre-peak crack count vs axial strain: the hinge
/// of the continuous two-segment least-squares fit N = c0 + c1 (e - e_b) + c2 max(0, e - e_b),
/// c2 > 0, with e_b over the samples between crack initiation (first) and peak (last). Returns the
/// sample index of the hinge. On a curve that accelerates all the way to the peak this finds
/// where the final burst takes over, not where the acceleration starts.
std::size_t crack_acceleration_index(const std::vector<Sample>& series, std::size_t first,
                                     std::size_t last);

/// The continuous three-segment least-squares fit of crack count vs axial strain from first to
/// last: N = c0 + c1 (e - e1) + c2 max(0, e - e1) + c3 max(0, e - e2), e1 < e2, c2 > 0 and c3 > 0
/// (the rate rises at both bends), hinges over the same samples as the two-segment fit. It
/// separates the stages of Diederichs and Kaiser's crack count, the paper's reference [39]:
/// steady cracking, accelerating cracking, and the burst before the peak.
ThreeSegmentFit crack_three_segment_fit(const std::vector<Sample>& series, std::size_t first,
                                        std::size_t last);

/// The z score a first bend needs to count as a rise in the crack rate: the cracks from e1 to e2
/// must exceed, by four standard deviations of Poisson counting, what the rate before e1 gives.
/// Four, not three, because the fit chooses the bend, so its z is the largest of many: on a
/// one-bend Poisson curve with ~40 cracks before the bend, 3 sigma passes a false first bend in
/// 7 of 400 curves and 4 sigma in 2 (test Metrics.CrackDamageIgnoresBendsWithinCountingScatter).
inline constexpr double kCrackRateRiseZ = 4.0;


}  // namespace bpm2d
