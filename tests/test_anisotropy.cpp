// Jaeger's single plane of weakness against its closed forms, its fit, and the comparison of a
// predicted anisotropy with a measured one (lab/anisotropy.h).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "lab/anisotropy.h"

namespace bpm2d {
namespace {

TEST(Jaeger, IntactAcrossAndAlongThePlanesAndLowestAt45PlusHalfPhi) {
  const JaegerParams p{40.0, 6.0, 0.5};  // phi_w = 26.57 deg
  EXPECT_EQ(jaeger_strength(p, 0.0), 40.0);
  EXPECT_EQ(jaeger_strength(p, 90.0), 40.0);
  EXPECT_EQ(jaeger_strength(p, 20.0), 40.0);  // tan 20 deg < mu_w: the planes cannot slide
  const double phi = std::atan(p.friction) * 180.0 / std::numbers::pi;
  // The least sliding strength, 2 S_w (mu_w + sqrt(1 + mu_w^2)), at beta = 45 + phi_w / 2.
  const double lowest = 2.0 * p.cohesion * (p.friction + std::sqrt(1.0 + p.friction * p.friction));
  EXPECT_NEAR(jaeger_strength(p, 45.0 + phi / 2.0), lowest, 1e-9 * lowest);
  for (double a = 1.0; a < 90.0; a += 1.0) EXPECT_GE(jaeger_strength(p, a), lowest * (1.0 - 1e-12)) << a;
}

TEST(Jaeger, AFitRecoversThePlanesFromSevenAngles) {
  const JaegerParams p{38.0, 5.0, std::tan(30.0 * std::numbers::pi / 180.0)};
  std::vector<double> angle, strength;
  for (double a = 0.0; a <= 90.0; a += 15.0) {
    angle.push_back(a);
    strength.push_back(jaeger_strength(p, a));
  }
  const JaegerFit fit = fit_jaeger(angle, strength);
  ASSERT_TRUE(fit.valid);
  EXPECT_LT(fit.rms, 0.01 * 38.0);
  EXPECT_NEAR(fit.params.intact, 38.0, 0.2);
  // Seven angles fix the sliding curve where it is below the intact strength: 45, 60, 75 deg.
  for (double a : {45.0, 60.0, 75.0})
    EXPECT_NEAR(jaeger_strength(fit.params, a), jaeger_strength(p, a), 0.2) << a;
  EXPECT_FALSE(fit_jaeger({0.0, 90.0}, {30.0, 20.0}).valid);  // two points do not fix three parameters
}

TEST(Anisotropy, AComparisonReadsTheErrorsAtTheAnglesNotCalibratedAt) {
  const std::vector<double> angle = {0, 30, 45, 60, 90}, measured = {30, 24, 20, 22, 26};
  // Predicted every 15 deg: exact at 0 and 90 (its calibration), 10 % high between.
  const std::vector<double> pa = {0, 15, 30, 45, 60, 75, 90};
  const std::vector<double> pm = {30, 28, 26.4, 22, 24.2, 25, 26}, ps = {1, 1, 1, 2, 1, 1, 1};
  const AnisotropyComparison c = compare_anisotropy(angle, measured, pa, pm, ps, {0, 90});
  ASSERT_EQ(c.rows.size(), 5u);
  EXPECT_TRUE(c.rows[0].calibrated);
  EXPECT_FALSE(c.rows[2].calibrated);
  EXPECT_NEAR(c.mean_abs_error_intermediate, 10.0, 1e-9);
  EXPECT_EQ(c.measured_min_angle, 45.0);
  EXPECT_EQ(c.predicted_min_angle, 45.0);
  EXPECT_NEAR(c.measured_min_over_max, 20.0 / 30.0, 1e-12);
  EXPECT_NEAR(c.predicted_min_over_max, 22.0 / 30.0, 1e-12);
  // Between two predicted angles the prediction is read on the line between them.
  const AnisotropyComparison d = compare_anisotropy({0, 37.5, 90}, {30, 22, 26}, pa, pm, ps, {0, 90});
  EXPECT_NEAR(d.rows[1].predicted, 0.5 * (26.4 + 22.0), 1e-12);
  EXPECT_NEAR(d.rows[1].predicted_sd, 1.5, 1e-12);
  EXPECT_THROW(compare_anisotropy({0, 45, 100}, {30, 20, 26}, pa, pm, ps, {0, 90}), std::invalid_argument);
  EXPECT_TRUE(c.jaeger.valid);
  EXPECT_GT(c.jaeger_mean_abs_error_intermediate, 0.0);
}

}  // namespace
}  // namespace bpm2d
