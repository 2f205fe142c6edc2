// Strength against the angle of the planes of weakness: Jaeger's single plane of weakness (the
// classical theory) and the comparison of a model's predicted strengths with measured ones.
//
// The angle is the one the studies vary, joint.dip_deg: between the planes and the platens, so
// also between the planes' normal and the load. Jaeger (1960; Jaeger, Cook and Zimmerman,
// "Fundamentals of Rock Mechanics", 4th ed., section 4.6): the planes slide when the shear stress
// on them reaches S_w + mu_w sigma_n; under uniaxial load at angle beta that is
//   sigma_1 = 2 S_w / ((1 - mu_w cot beta) sin 2 beta)   for tan beta > mu_w, beta < 90 deg,
// and the rock fails through its intact strength where that is lower, or where the planes cannot
// slide (beta <= atan mu_w, and beta = 90). The strength is the intact one at 0 and 90 deg, and
// lowest at beta = 45 + phi_w / 2: the theory cannot be calibrated from 0 and 90 deg alone.
#pragma once

#include <string>
#include <vector>

namespace bpm2d {

struct JaegerParams {
  double intact = 0.0;    ///< MPa, the strength across the planes' influence
  double cohesion = 0.0;  ///< MPa, S_w of the planes
  double friction = 0.0;  ///< mu_w = tan phi_w of the planes
};

/// Jaeger's uniaxial strength (MPa) at angle_deg between the planes and the platens.
double jaeger_strength(const JaegerParams& p, double angle_deg);

struct JaegerFit {
  JaegerParams params;
  double rms = 0.0;  ///< MPa, over the points
  bool valid = false;
};

/// Least squares over (intact, S_w, phi_w): phi_w on a 0.1-degree grid in [0, 70), S_w on a
/// logarithmic grid of 1,000 steps (0.7 % apart) in [0.002, 2] max(strength), and for each pair the best
/// intact strength exactly (the squared error is piecewise quadratic in it). Needs three points or more.
JaegerFit fit_jaeger(const std::vector<double>& angle_deg, const std::vector<double>& strength);

/// One angle of a comparison: the measured strength, the model's prediction (mean and standard
/// deviation over seeds, linear between the predicted angles) and Jaeger's best fit there.
struct AnisotropyRow {
  double angle = 0.0, measured = 0.0, predicted = 0.0, predicted_sd = 0.0, jaeger = 0.0;
  bool calibrated = false;  ///< an angle the model was calibrated at
};

struct AnisotropyComparison {
  std::vector<AnisotropyRow> rows;
  JaegerFit jaeger;  ///< fitted to every measured angle
  double mean_abs_error_intermediate =
      0.0;  ///< %, |predicted - measured| / measured, angles not calibrated at
  double jaeger_mean_abs_error_intermediate = 0.0;             ///< % likewise for Jaeger's fit
  double measured_min_angle = 0.0, predicted_min_angle = 0.0;  ///< deg, angle of the lowest strength
  double measured_min_over_max = 0.0, predicted_min_over_max = 0.0;
};

/// Compares a prediction over angles (`pred_angle` ascending, covering every measured angle) with
/// measured strengths; `calibrated` lists the angles the model was fitted at. Throws
/// std::invalid_argument on a measured angle outside the prediction or fewer than three points.
AnisotropyComparison compare_anisotropy(const std::vector<double>& angle, const std::vector<double>& measured,
                                        const std::vector<double>& pred_angle,
                                        const std::vector<double>& pred_mean,
                                        const std::vector<double>& pred_sd,
                                        const std::vector<double>& calibrated);

}  // namespace bpm2d
