#include "lab/anisotropy.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <tuple>
#include <utility>

#include "lab/measured_curve.h"

namespace bpm2d {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

/// The planes' sliding strength per unit S_w at angle_deg: 2 / ((1 - mu cot b) sin 2b), or
/// infinity where they cannot slide.
double sliding_per_cohesion(double mu, double angle_deg) {
  const double b = angle_deg * kDeg;
  if (angle_deg <= 0.0 || angle_deg >= 90.0) return std::numeric_limits<double>::infinity();
  const double d = (1.0 - mu / std::tan(b)) * std::sin(2.0 * b);
  return d > 0.0 ? 2.0 / d : std::numeric_limits<double>::infinity();
}

/// For fixed mu_w and S_w, the intact strength that minimises the squared error, and that error.
/// A point is intact where its sliding strength s_i = S_w g_i is at least the intact strength I;
/// between two consecutive s_i the intact points are fixed, the best I there is their mean
/// clamped to the interval. `cuts` is scratch, kept by the caller between calls.
std::pair<double, double> best_intact(const std::vector<double>& sliding, const std::vector<double>& u,
                                      std::vector<double>& cuts) {
  const std::size_t n = u.size();
  cuts.assign(sliding.begin(), sliding.end());
  cuts.push_back(0.0);
  cuts.push_back(std::numeric_limits<double>::infinity());
  std::sort(cuts.begin(), cuts.end());
  double best_i = 0.0, best_e = std::numeric_limits<double>::infinity();
  for (std::size_t c = 0; c + 1 < cuts.size(); ++c) {
    const double lo = cuts[c], hi = cuts[c + 1];
    if (!(hi > lo)) continue;
    double sum = 0.0;
    int count = 0;
    for (std::size_t i = 0; i < n; ++i)
      if (sliding[i] >= hi) {  // intact for every I in (lo, hi]
        sum += u[i];
        ++count;
      }
    const double intact = std::clamp(count > 0 ? sum / count : lo, lo, hi);  // hi may be infinite
    double e = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double model = std::min(intact, sliding[i]);
      e += (model - u[i]) * (model - u[i]);
    }
    if (e < best_e) {
      best_e = e;
      best_i = intact;
    }
  }
  return {best_i, best_e};
}
}  // namespace

double jaeger_strength(const JaegerParams& p, double angle_deg) {
  return std::min(p.intact, p.cohesion * sliding_per_cohesion(p.friction, angle_deg));
}

JaegerFit fit_jaeger(const std::vector<double>& angle_deg, const std::vector<double>& strength) {
  JaegerFit fit;
  const std::size_t n = strength.size();
  if (n < 3 || angle_deg.size() != n) return fit;
  const double top = *std::max_element(strength.begin(), strength.end());
  if (!(top > 0.0)) return fit;
  double best = std::numeric_limits<double>::infinity();
  std::vector<double> cohesions(1000);  // 0.002 top .. 2 top, 0.7 % apart
  for (int j = 1; j <= 1000; ++j) cohesions[j - 1] = 2.0 * top * std::pow(1e-3, 1.0 - j / 1000.0);
  std::vector<double> g(n), sliding(n), cuts;
  for (int k = 0; k < 700; ++k) {
    const double mu = std::tan(0.1 * k * kDeg);
    for (std::size_t i = 0; i < n; ++i) g[i] = sliding_per_cohesion(mu, angle_deg[i]);
    for (const double cohesion : cohesions) {
      for (std::size_t i = 0; i < n; ++i) sliding[i] = cohesion * g[i];
      const auto [intact, e] = best_intact(sliding, strength, cuts);
      if (e < best) {
        best = e;
        fit.params = {intact, cohesion, mu};
      }
    }
  }
  fit.rms = std::sqrt(best / static_cast<double>(n));
  fit.valid = true;
  return fit;
}

AnisotropyComparison compare_anisotropy(const std::vector<double>& angle, const std::vector<double>& measured,
                                        const std::vector<double>& pred_angle,
                                        const std::vector<double>& pred_mean,
                                        const std::vector<double>& pred_sd,
                                        const std::vector<double>& calibrated) {
  if (angle.size() != measured.size() || angle.size() < 3)
    throw std::invalid_argument("anisotropy: three measured angles or more, each with its strength");
  if (pred_angle.size() != pred_mean.size() || pred_angle.size() != pred_sd.size() || pred_angle.empty())
    throw std::invalid_argument(
        "anisotropy: a prediction needs a mean and a standard deviation at each angle");
  AnisotropyComparison out;
  out.jaeger = fit_jaeger(angle, measured);
  double err = 0.0, jerr = 0.0;
  int count = 0;
  for (std::size_t i = 0; i < angle.size(); ++i) {
    const double a = angle[i];
    if (a < pred_angle.front() - 1e-9 || a > pred_angle.back() + 1e-9)
      throw std::invalid_argument("anisotropy: the measured angle " + std::to_string(a) +
                                  " deg lies outside the predicted angles");
    AnisotropyRow r;
    r.angle = a;
    r.measured = measured[i];
    r.predicted = interpolate(pred_angle, pred_mean, a);  // on the line between two predicted angles
    r.predicted_sd = interpolate(pred_angle, pred_sd, a);
    r.jaeger = jaeger_strength(out.jaeger.params, a);
    r.calibrated =
        std::any_of(calibrated.begin(), calibrated.end(), [&](double c) { return std::fabs(c - a) < 1e-9; });
    if (!r.calibrated) {
      err += std::fabs(r.predicted - r.measured) / r.measured;
      jerr += std::fabs(r.jaeger - r.measured) / r.measured;
      ++count;
    }
    out.rows.push_back(r);
  }
  out.mean_abs_error_intermediate = count > 0 ? 100.0 * err / count : 0.0;
  out.jaeger_mean_abs_error_intermediate = count > 0 ? 100.0 * jerr / count : 0.0;
  const auto lowest = [&](auto value) {
    std::size_t m = 0;
    double lo = value(out.rows[0]), most = lo;
    for (std::size_t i = 1; i < out.rows.size(); ++i) {
      const double v = value(out.rows[i]);
      if (v < lo) {
        lo = v;
        m = i;
      }
      most = std::max(most, v);
    }
    return std::pair<double, double>{out.rows[m].angle, lo / most};
  };
  std::tie(out.measured_min_angle, out.measured_min_over_max) =
      lowest([](const AnisotropyRow& r) { return r.measured; });
  std::tie(out.predicted_min_angle, out.predicted_min_over_max) =
      lowest([](const AnisotropyRow& r) { return r.predicted; });
  return out;
}

}  // namespace bpm2d
