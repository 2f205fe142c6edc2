#include "lab/envelope.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "lab/least_squares.h"

namespace bpm2d {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDeg = 180.0 / std::numbers::pi;

/// At least three points on at least two confinements: a line and a residual to judge it by.
bool fittable(const std::vector<EnvelopePoint>& points) {
  if (points.size() < 3) return false;
  return std::any_of(points.begin(), points.end(),
                     [&](const EnvelopePoint& p) { return p.sigma3 != points.front().sigma3; });
}

double rms_of(const std::vector<EnvelopePoint>& points, const auto& sigma1) {
  double s = 0.0;
  for (const EnvelopePoint& p : points) s += std::pow(sigma1(p.sigma3) - p.sigma1, 2);
  return std::sqrt(s / static_cast<double>(points.size()));
}
}  // namespace

LineFit fit_line_with_errors(const std::vector<double>& x, const std::vector<double>& y) {
  LineFit f;
  f.n = x.size();
  const double n = static_cast<double>(x.size());
  double mx = 0.0;
  for (const double v : x) mx += v;
  mx /= n;
  double sxx = 0.0;
  for (const double v : x) sxx += (v - mx) * (v - mx);
  if (x.size() < 3 || !(sxx > 0.0)) {
    f.intercept = f.slope = f.se_intercept = f.se_slope = f.covariance = kNaN;
    return f;
  }
  const Line line = fit_line(x, y, 0, x.size() - 1);  // the curve analyses' least squares
  f.slope = line.slope;
  f.intercept = line.intercept;
  double ss = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double r = y[i] - f.intercept - f.slope * x[i];
    ss += r * r;
  }
  const double s2 = ss / (n - 2.0);
  f.se_slope = std::sqrt(s2 / sxx);
  f.se_intercept = std::sqrt(s2 * (1.0 / n + mx * mx / sxx));
  f.covariance = -mx * s2 / sxx;
  return f;
}

MohrCoulombFit fit_mohr_coulomb(const std::vector<EnvelopePoint>& points) {
  MohrCoulombFit f;
  if (!fittable(points)) return f;
  std::vector<double> x, y;
  for (const EnvelopePoint& p : points) x.push_back(p.sigma3), y.push_back(p.sigma1);
  const LineFit line = fit_line_with_errors(x, y);
  f.ucs = line.intercept, f.q = line.slope;
  f.se_ucs = line.se_intercept, f.se_q = line.se_slope;
  f.rms = rms_of(points, [&](double s3) { return f.ucs + f.q * s3; });
  if (!(f.q > 1.0)) return f;
  f.valid = true;
  const double rq = std::sqrt(f.q);
  // phi = 2 atan(sqrt q) - 90 deg; d phi / d q = 1 / ((1 + q) sqrt q)
  f.friction_deg = (2.0 * std::atan(rq)) * kDeg - 90.0;
  f.se_friction_deg = line.se_slope / ((1.0 + f.q) * rq) * kDeg;
  // c = ucs / (2 sqrt q); its gradient (1 / (2 sqrt q), -ucs / (4 q^1.5)) with the line's covariance
  f.cohesion = f.ucs / (2.0 * rq);
  const double du = 1.0 / (2.0 * rq), dq = -f.ucs / (4.0 * f.q * rq);
  f.se_cohesion =
      std::sqrt(std::max(0.0, du * du * line.se_intercept * line.se_intercept +
                                  dq * dq * line.se_slope * line.se_slope + 2.0 * du * dq * line.covariance));
  return f;
}

double mohr_coulomb_sigma1(const MohrCoulombFit& f, double sigma3) { return f.ucs + f.q * sigma3; }

HoekBrownFit fit_hoek_brown(const std::vector<EnvelopePoint>& points) {
  HoekBrownFit f;
  if (!fittable(points)) return f;
  std::vector<double> x, y;
  for (const EnvelopePoint& p : points)
    x.push_back(p.sigma3), y.push_back((p.sigma1 - p.sigma3) * (p.sigma1 - p.sigma3));
  const LineFit line = fit_line_with_errors(x, y);
  if (!(line.intercept > 0.0)) return f;
  f.valid = true;
  f.sigma_ci = std::sqrt(line.intercept);
  f.m_i = line.slope / f.sigma_ci;
  // sigma_ci = sqrt(A): d/dA = 1 / (2 sigma_ci); m_i = B / sqrt(A): d/dB = 1 / sigma_ci, d/dA = -m_i / (2 A)
  f.se_sigma_ci = line.se_intercept / (2.0 * f.sigma_ci);
  const double dA = -f.m_i / (2.0 * line.intercept), dB = 1.0 / f.sigma_ci;
  f.se_m_i =
      std::sqrt(std::max(0.0, dA * dA * line.se_intercept * line.se_intercept +
                                  dB * dB * line.se_slope * line.se_slope + 2.0 * dA * dB * line.covariance));
  f.rms = rms_of(points, [&](double s3) { return hoek_brown_sigma1(f, s3); });
  return f;
}

double hoek_brown_sigma1(const HoekBrownFit& f, double sigma3) {
  return sigma3 + std::sqrt(std::max(0.0, f.m_i * f.sigma_ci * sigma3 + f.sigma_ci * f.sigma_ci));
}

}  // namespace bpm2d
