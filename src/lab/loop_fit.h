// The loop's fitting numerics (app/loop.h gives the loop's steps): what the fit steers by,
// measured the same way on the data and on a simulated curve; how one evaluation over seeds is
// scored against the data; which of two evaluations is better; and the scales and effect
// parameters the fit varies, as overrides of the calibrated experiment.
#pragma once

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "lab/experiment.h"
#include "lab/loop_analysis.h"
#include "lab/measured_curve.h"

namespace bpm2d {

/// The line axial strain = eps0 + stress / E over a stress window (fractions of the curve's own
/// peak), the peak, the end of closure (Martin) and the pre-peak non-linearity (axial strain at
/// 90 % of peak over the line's value there).
struct CurveFeatures {
  double E = kNaN, eps0 = kNaN, peak = 0.0, closure = 0.0, nonlin = kNaN, nu = kNaN;
  /// Apparent Poisson's ratio at low stress: -lateral / axial strain at 10 % of the peak. Negative
  /// when the specimen first narrows under load (closing cracks stiff in shear, like GGG's).
  double nu_low = kNaN;
};

CurveFeatures curve_features(const MeasuredCurve& c, double lo_f, double hi_f);

/// The upper end of the crack damage stress over the peak strength in the laboratory (Bieniawski;
/// the paper's section 4.2 gives 70-85 %).
inline constexpr double kCrackDamageMaxOverPeak = 0.85;

/// The normal stiffness ratio of bridged cracks (flaws.bridged_normal_ratio) when the loop adds
/// them: a choice, not a fit (one more free parameter than the data's closure can fix).
inline constexpr double kBridgedNormalRatio = 0.01;

/// What the loop fits to: a measured curve (with its Martin regions) or key-value targets, and the
/// features the fit steers by.
struct LoopData {
  bool curve_mode = true;
  MeasuredCurve measured;         ///< curve mode
  MartinRegions regions;          ///< of `measured`
  KeyTargets targets;             ///< targets mode
  double lo_f = 0.3, hi_f = 0.6;  ///< the feature window (the data's E fit window in curve mode)
  CurveFeatures meas;             ///< the data's
  bool unfailed = false;          ///< the measured record unloads without failing (curve mode)
};

/// A measured curve as the loop's data: its regions, its E fit window as the feature window, and
/// for a record that unloads without failing, the least strength its crack damage allows.
LoopData loop_data(const MeasuredCurve& measured);
/// Key-value targets as the loop's data.
LoopData loop_data(const KeyTargets& targets);

/// One configuration run over the seeds, scored against the data.
struct LoopEval {
  std::string label;
  Overrides set;
  std::vector<std::vector<Sample>> series;              ///< per seed
  std::vector<CurveError> curve;                        ///< per seed (curve mode)
  std::vector<TargetError> target;                      ///< per seed (targets mode)
  double error = 0.0, scatter = 0.0, peak_error = 0.0;  ///< mean and sample std over seeds
  CurveFeatures feat;                                   ///< mean over seeds
};

/// The evaluation of `set` whose runs gave `series` (one per seed): its errors against the data
/// (curve_error or target_error), their mean and scatter over seeds, and the mean features.
LoopEval score_evaluation(const LoopData& data, const std::string& label, const Overrides& set,
                          std::vector<std::vector<Sample>> series);

/// The fit keeps the evaluation with the smallest error among those whose peak is within 5 % of
/// the data's (the calibration's job is not to be undone by the effect); failing that, the
/// smallest error plus peak error.
bool better(const LoopEval& a, const LoopEval& b);

/// The scales and effect parameters the fit varies.
struct FitState {
  double e_scale = 1.0, s_scale = 1.0;
  double open_fraction = 0.0, aperture = 0.0, normal_deg = 0.0, concentration = 0.0;
  double bridged = 0.0;    ///< flaws.bridged_normal_ratio
  bool conjugate = false;  ///< flaws.conjugate
  double damage = 0.0;
};

/// The keys the scales multiply, with their calibrated values.
struct FitKeys {
  std::vector<std::string> modulus, strength;  ///< strength includes the std keys
  std::map<std::string, double> base;          ///< their calibrated values
};

/// The moduli and strength keys of each material section of an experiment: its matrix, and its
/// clump and joint materials where it has them.
std::vector<std::string> material_sections(const Experiment& e);

/// A fit state as overrides of the calibrated experiment.
Overrides overrides_of(const FitKeys& k, const FitState& st);

double mean_of(const std::vector<double>& v);
/// Sample standard deviation (0 for fewer than two values).
double std_of(const std::vector<double>& v);
inline double finite_or(double v, double d) { return std::isfinite(v) ? v : d; }

}  // namespace bpm2d
