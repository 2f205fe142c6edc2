// Closing the loop with measured data (issue #5): Martin's regions of a measured curve, the error
// of a simulated curve against it, the residual's shape and the candidate effects that fit it, and
// key-value targets for rocks whose curves are not published (DanBa, paper section 4.2).
// Pure functions; no I/O.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "lab/measured_curve.h"
#include "lab/metrics.h"

namespace bpm2d {

/// Martin's regions (Martin & Chandler 1994; the paper's section 4.2) found from the data itself.
/// Boundaries in Pa and axial strain (fraction). NaN where not defined (no lateral strain).
struct MartinRegions {
  double closure_stress = 0.0, closure_strain = 0.0;  ///< end of crack closure
  double linear_end_stress = 0.0;                     ///< end of axial linearity (modulus >= 90 %)
  double fit_from_stress = 0.0, fit_to_stress = 0.0;  ///< where E_linear and nu_linear were fitted
  double crack_initiation_stress = 0.0, crack_initiation_strain = 0.0;
  double crack_damage_stress = 0.0, crack_damage_strain = 0.0;
  double peak_stress = 0.0, peak_strain = 0.0;
  double E_linear = 0.0;         ///< Pa, axial stress / axial strain over the fit window
  double nu_linear = 0.0;        ///< -d(lateral)/d(axial) over the fit window
  double initial_modulus = 0.0;  ///< Pa, tangent modulus at the start (over the first 5 % of peak)
  double max_modulus = 0.0;      ///< Pa, largest tangent modulus on the pre-peak branch
  bool has_lateral = false;
  bool volumetric_reversal = false;    ///< the volumetric strain reverses before the peak
  bool has_post_peak = false;          ///< rows after the peak at larger axial strain
  double post_peak_last_stress = 0.0;  ///< Pa, the stress at the largest axial strain after peak
  std::vector<std::string> notes;
};

/// Martin's regions of a curve (its loading_branch is taken first). The algorithm:
///  1. The branch is resampled at 200 stress levels from its first stress (not below 0) to the
///     peak. The tangent compliance d(axial strain)/d(stress) at each level is the slope of a
///     least-squares line over the levels within +-5 % of the peak stress (this is the smoothing);
///     the tangent modulus is its inverse.
///  2. Closure ends at the first level where the tangent modulus reaches 90 % of its maximum over
///     the levels whose window is complete. The axial-linear region runs from there up to the
///     last level, contiguous with the maximum, still at or above 90 %.
///  3. E_linear and nu_linear: least-squares slopes (axial strain on stress; lateral on axial) over
///     the lower half of the linear region (at least 10 % of peak wide), starting where the modulus
///     reaches 97 % of its maximum (past the closure tail), and over [that start, CI] when crack
///     initiation turns out lower than the window's top (up to 3 refits).
///  4. Crack damage: the maximum of the volumetric strain axial + 2 lateral (cylinder form, the
///     lab data's convention), after a +-5 %-of-peak moving average; at the peak when it does not
///     reverse (volumetric_reversal false).
///  5. Crack initiation: the crack volumetric strain eps_cv = eps_v - (1 - 2 nu) sigma / E (paper
///     eq. 6, eps_v not smoothed) is linear (flat with exact E, nu) below crack initiation and
///     turns dilatant (its slope falls) when cracks open. Over [fit start, crack damage] it is
///     fitted by least squares with eps_cv = c0 + c2 s + c1 max(0, s - s_b)^p, s = sigma / peak, c1
///     < 0, p = 1 or 2; the free slope c2 absorbs small errors of E and nu. The hinge s_b with the
///     smallest residual over both p is crack initiation.
///  6. Post-peak: the rows after the peak at larger axial strain (post_peak_branch).
/// Without lateral strain, steps 4-5 are skipped (CI and CD are NaN, said in notes).
MartinRegions martin_regions(const MeasuredCurve& curve);

/// The loop's error metric (issue #5), always computed the same way.
struct CurveError {
  /// Stress levels (Pa): 40 evenly spaced from 5 % to 95 % of the measured peak, on the pre-peak
  /// branches (loading_branch) of both curves. Levels above the simulated peak cannot be
  /// interpolated on its pre-peak branch; they are left out (levels_skipped, and a note).
  std::vector<double> levels;
  std::vector<double> axial_residual;    ///< simulated minus measured axial strain at each level
  std::vector<double> lateral_residual;  ///< simulated minus measured lateral (0 without lateral)
  int levels_skipped = 0;
  double measured_peak = 0.0, simulated_peak = 0.0;  ///< Pa
  double measured_peak_strain = 0.0;                 ///< the normaliser of the strain residuals
  /// RMS of the axial (lateral) residual divided by the measured axial strain at peak, percent.
  double axial_rms_pct = 0.0, lateral_rms_pct = 0.0;
  /// sqrt((axial_rms^2 + lateral_rms^2) / 2), percent; axial_rms alone when the measured curve has
  /// no lateral strain (has_lateral false).
  double error_pct = 0.0;
  /// (simulated - measured peak) / measured peak, percent. When the measured record unloads
  /// without failing (unloaded_without_failure), its maximum is only a lower bound on the strength:
  /// the error is then the shortfall alone, min(0, simulated - measured maximum) / maximum.
  double peak_error_pct = 0.0;
  bool peak_is_lower_bound = false;
  bool has_lateral = true;
  /// After the peak: simulated minus measured stress (Pa) at 10 axial-strain offsets beyond each
  /// curve's own peak strain, evenly spaced up to the shorter post-peak branch; RMS over the
  /// measured peak in percent. Empty (rms 0, has_post_peak false) when either has no post-peak.
  std::vector<double> post_peak_offsets, post_peak_stress_residual;
  double post_peak_rms_pct = 0.0;
  bool has_post_peak = false;
  std::vector<std::string> notes;
};

CurveError curve_error(const MeasuredCurve& measured, const MeasuredCurve& simulated);
CurveError curve_error(const MeasuredCurve& measured, const std::vector<Sample>& simulated);

/// One effect that could explain the residual, scored in [0, 1].
struct Candidate {
  std::string effect;
  double score = 0.0;
  std::string reason;
};

/// Names of the candidate effects (the library): "initial_crack_closure",
/// "pre_existing_random_damage", "platen_end_friction", "loading_rate",
/// "model_too_compliant", "crack_growth_before_peak", "none".
struct ResidualDiagnosis {
  bool significant = false;        ///< error_pct > 1 % or |peak_error_pct| > 2 % (the threshold)
  std::string region;              ///< Martin region where the residual changes most, or "peak strength"
  std::string component;           ///< "axial", "lateral", "axial and lateral", "peak strength", "none"
  std::string shape;               ///< one or two sentences on the residual's shape
  std::vector<Candidate> ranking;  ///< best first
  /// The decomposition behind the scores: residual / measured peak strain fitted on the normalised
  /// stress s = sigma / peak with the terms L = s (proportional), H = 1 - exp(-s / tau), tau =
  /// max(closure / peak, 0.05) / 3 (closure-shaped: built up below the closure stress, a constant
  /// offset above), Q = max(0, (s - s_ci) / (1 - s_ci))^2 (growing above crack initiation).
  double axial_L = 0.0, axial_H = 0.0, axial_Q = 0.0;  ///< coefficients (fractions of peak strain)
  double lateral_L = 0.0, lateral_H = 0.0, lateral_Q = 0.0;
};

/// The residual's region, component and shape, and the candidates ranked by how well their known
/// signature fits it. Scores come from the residual's decomposition (partial R^2 of each term times
/// its share of the fitted residual), the signs each effect implies, the measured curve's initial
/// concavity and the peak error; nothing is read from labels. See loop_analysis.cpp for each one.
ResidualDiagnosis diagnose(const MeasuredCurve& measured, const MartinRegions& regions,
                           const CurveError& error);

/// Everything the loop reports about one measured curve and one simulated run.
struct LoopReport {
  std::string source;
  std::vector<std::string> columns;  ///< columns and units read
  std::vector<std::string> notes;    ///< reader, branch and metric notes
  MartinRegions regions;             ///< of the measured curve
  CurveError error;
  double error_before_pct = 0.0;  ///< error.error_pct
  double peak_error_pct = 0.0;
  std::string residual_region, residual_component, residual_signature;
  std::vector<Candidate> ranking;
};

LoopReport loop_report(const MeasuredCurve& measured, const std::vector<Sample>& simulated);

// --- key-value targets (DanBa: the paper gives key values, not curves) ---

/// One parsed key = number pair, with the line it came from (0 if unknown).
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Target key values in SI (Pa, fraction), as a targets file gives them (app/targets_file.cpp). NaN
/// where not given.
struct KeyTargets {
  std::string source;
  double peak_stress = kNaN;
  double crack_initiation_stress = kNaN;
  double crack_damage_stress = kNaN;
  double closure_strain = kNaN;
  double peak_strain = kNaN;
  double youngs_modulus = kNaN;
  double poisson_ratio = kNaN;
  std::vector<std::string> notes;  ///< e.g. "peak_strength_MPa = 26.05 (MPa)"
};

struct TargetTerm {
  std::string key;                       ///< e.g. "peak_strength"
  double target = 0.0, simulated = 0.0;  ///< SI
  double relative_error_pct = 0.0;       ///< (simulated - target) / |target|, percent, signed
};

struct TargetError {
  std::vector<TargetTerm> terms;
  double mean_relative_error_pct = 0.0;  ///< mean of |relative_error_pct| over the given keys
};

/// Compares the given targets with a simulated series: peak, peak strain, E and nu from analyze()
/// (Metrics: secant E and nu to 50 % of peak), crack initiation = Metrics::crack_initiation (2 % of
/// the crack count at peak), crack damage = Metrics::crack_damage (crack acceleration), and closure
/// strain = martin_regions(from_samples(series)).closure_strain (0 when the model has no closure).
TargetError target_error(const KeyTargets& targets, const std::vector<Sample>& simulated);

}  // namespace bpm2d
