// Failure envelopes of confined tests: the peak sigma_1 against the confinement sigma_3 of each
// run, fitted by Mohr-Coulomb (a line sigma_1 = UCS + q sigma_3) and by the Hoek-Brown criterion
// for intact rock (sigma_1 = sigma_3 + sqrt(m_i sigma_ci sigma_3 + sigma_ci^2), Hoek and Brown
// 1980, fitted as they suggest: (sigma_1 - sigma_3)^2 is linear in sigma_3). Each parameter comes
// with its standard error from the regression (propagated to first order), and each fit with the
// root-mean-square misfit of sigma_1. The derivations are in src/lab/README.md ("Confined tests").
#pragma once

#include <cstddef>
#include <vector>

namespace bpm2d {

/// One run's point of the envelope: its confinement and its peak axial stress, Pa.
struct EnvelopePoint {
  double sigma3 = 0.0, sigma1 = 0.0;
};

/// Least squares y = intercept + slope x with the standard errors of both and their covariance
/// (from the residual variance over n - 2 degrees of freedom; NaN with fewer than 3 points or
/// one x).
struct LineFit {
  double intercept = 0.0, slope = 0.0;
  double se_intercept = 0.0, se_slope = 0.0, covariance = 0.0;
  std::size_t n = 0;
};
LineFit fit_line_with_errors(const std::vector<double>& x, const std::vector<double>& y);

/// sigma_1 = ucs + q sigma_3; friction angle phi from q = (1 + sin phi) / (1 - sin phi) and
/// cohesion c = ucs / (2 sqrt(q)); standard errors propagated from the line's; rms in Pa. `valid`
/// false when q <= 1 (no positive friction angle) or fewer than three points on two confinements.
struct MohrCoulombFit {
  bool valid = false;
  double ucs = 0.0, q = 0.0;
  double friction_deg = 0.0, cohesion = 0.0;
  double se_ucs = 0.0, se_q = 0.0, se_friction_deg = 0.0, se_cohesion = 0.0;
  double rms = 0.0;
};
MohrCoulombFit fit_mohr_coulomb(const std::vector<EnvelopePoint>& points);
double mohr_coulomb_sigma1(const MohrCoulombFit& f, double sigma3);

/// Hoek-Brown for intact rock (s = 1, a = 1/2): sigma_ci and m_i from the line (sigma_1 -
/// sigma_3)^2 = sigma_ci^2 + m_i sigma_ci sigma_3; `valid` false when the line's intercept is not
/// positive or fewer than three points on two confinements.
struct HoekBrownFit {
  bool valid = false;
  double sigma_ci = 0.0, m_i = 0.0;
  double se_sigma_ci = 0.0, se_m_i = 0.0;
  double rms = 0.0;
};
HoekBrownFit fit_hoek_brown(const std::vector<EnvelopePoint>& points);
double hoek_brown_sigma1(const HoekBrownFit& f, double sigma3);

}  // namespace bpm2d
