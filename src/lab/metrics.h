// What is measured from a test's time series (paper sections 2.2, 2.3.2, 4.2, 4.4; PHYSICS.md).
#pragma once

#include <array>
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
  bool found = false;           ///< false: too few samples or no fit with both rates rising
  std::size_t first_hinge = 0;  ///< sample indices of e1 and e2
  std::size_t second_hinge = 0;
  double first_rise_z =
      0.0;  ///< z of the rate rise at e1: cracks from e1 to e2 against the rate before e1 (Poisson)
};

struct Metrics {
  std::size_t peak_index = 0;
  double peak_stress = 0.0;  ///< Pa
  double peak_strain = 0.0;
  double youngs_modulus = 0.0;    ///< Pa, secant from the start to 50 % of peak
  double poisson_ratio = 0.0;     ///< -d(lateral)/d(axial) over the same range
  double crack_initiation = 0.0;  ///< Pa, stress when the crack count reaches 2 % of that at peak
  /// Pa, "the point that the crack numbers start to accelerate" (paper section 4.4): the first bend
  /// of crack_fit where its rate rise passes kCrackRateRiseZ; otherwise (one bend, or a first bend
  /// on counting noise) the two-segment hinge.
  double crack_damage = 0.0;
  double crack_damage_two_segment = 0.0;  ///< Pa, the hinge of the two-segment fit (the earlier reading)
  std::size_t initiation_index = 0;       ///< the samples of crack initiation and crack damage
  std::size_t damage_index = 0;
  std::size_t damage_two_segment_index = 0;
  ThreeSegmentFit crack_fit;                 ///< the fit crack damage was read from (found = false: none)
  double crack_damage_volumetric_2d = 0.0;   ///< Pa, stress at the 2D volumetric-strain reversal
  double crack_damage_volumetric_eq5 = 0.0;  ///< Pa, same with the paper's eq. 5
  std::int64_t cracks_at_peak = 0;
  std::int64_t cracks_tension = 0;  ///< at the end of the test
  std::int64_t cracks_shear = 0;
  bool has_peak = false;  ///< a post-peak drop was seen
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
std::size_t crack_acceleration_index(const std::vector<Sample>& series, std::size_t first, std::size_t last);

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

/// The first bend of the continuous four-segment least-squares fit of crack count vs axial strain
/// from first to last (three bends, the rate rising at each), on at most kFourSegmentGridPoints
/// evenly spaced samples (the fit tries every triple of them). found = false: too few samples or
/// no fit with every rate rising.
struct FourSegmentFit {
  bool found = false;
  std::array<std::size_t, 3> hinges{};  ///< sample indices of the three bends, in order
};
inline constexpr std::size_t kFourSegmentGridPoints = 60;
FourSegmentFit crack_four_segment_fit(const std::vector<Sample>& series, std::size_t first, std::size_t last);

/// How much the crack-damage reading owes to the estimator (README.md here, "Crack damage"). The
/// definitions were fixed on synthetic curves (tests/test_metrics.cpp) before they were applied to
/// any run.
///  - First bends: the two-segment hinge, the first bend of the three-segment fit and that of the
///    four-segment fit (each whether or not its rise is significant), on the series as recorded
///    and on every 2nd and every 4th sample of it (as a record_every two and four times larger
///    would give; each subsampled series analysed whole: its own peak and crack initiation).
///  - Range: the lowest and highest of those found, and crack_damage itself.
///  - Dispersion: the crack counts' variance over their mean, from the increments between the
///    four-segment fit's points against that fit (pooled: the residuals' mean square over the mean
///    fitted increment), at least 1. Poisson counting gives 1; bursts of breaks give more.
///  - Onset with K segments (K = 2, 3, 4, at each sampling): the earliest bend of the K-segment
///    fit at which the crack rate rises significantly, counting overdispersed cracks: the rate
///    from it to the next bend (or the peak) against the rate from crack initiation to it (no
///    earlier bend having passed, that stretch counts as steady), z / sqrt(dispersion) >=
///    kCrackRateRiseZ. NaN where no bend passes.
///  - A single onset: the three- and four-segment onsets found at every sampling and within
///    kSingleOnsetTolerance of the peak stress of each other, and the crack rate constant before
///    the three-segment onset of the series as recorded: from crack initiation to the onset, the
///    second half (in strain) against the first, z / sqrt(dispersion) < kConstantRateZ. A crack
///    count with one knee, or two (steady cracking, acceleration, the burst before the peak), has
///    its onset at the first knee whatever the fit and sampling, with a constant rate before it; one
///    that is convex from crack initiation to the peak has no such point: where a fit finds its
///    significant bend depends on the fit and the sampling, and the rate rises before it.
struct CrackDamageSpread {
  /// Pa, first bends by estimator (two, three, four segments) and sampling (every 1st, 2nd, 4th
  /// sample); NaN where that fit found nothing.
  std::array<std::array<double, 3>, 3> stress{};
  double low = 0.0, high = 0.0;  ///< Pa
  double dispersion = 1.0;
  /// Pa, the onsets by K = 2, 3, 4 and sampling as `stress`; NaN: no significant bend.
  std::array<std::array<double, 3>, 3> onset{};
  /// The rate rise within [crack initiation, three-segment onset]: its second half (in strain)
  /// against its first, z / sqrt(dispersion); 0 when there is no onset.
  double before_onset_rise_z = 0.0;
  bool single_onset = false;
  /// Pa, the three-segment onset when single_onset, else NaN.
  double onset_stress = 0.0;
};
/// Below this z the crack rate before the onset counts as constant. Two, not four: this is a test
/// for the absence of a rise, and a rise that is there but weaker than 4 sigma must still count
/// against a single onset; on a constant rate it is passed 2.3 % of the time (one-sided).
inline constexpr double kConstantRateZ = 2.0;
inline constexpr double kSingleOnsetTolerance = 0.05;
inline constexpr int kSpreadSamplings[3] = {1, 2, 4};

/// The spread of crack damage for a series and its analyze() result.
CrackDamageSpread crack_damage_spread(const std::vector<Sample>& series, const Metrics& m);

}  // namespace bpm2d
