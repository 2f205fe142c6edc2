// The envelope fits (lab/envelope.h) against envelopes made from their own closed forms: a
// Mohr-Coulomb material of c = 10 MPa and phi = 30 deg (q = 3, UCS = 2 c sqrt(3)), a Hoek-Brown
// one of sigma_ci = 50 MPa and m_i = 10, both recovered exactly without scatter and within their
// standard errors with it; too few points or no friction give no fit.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "lab/envelope.h"

namespace bpm2d {
namespace {

constexpr double kMPa = 1e6;

std::vector<EnvelopePoint> points_of(double (*sigma1)(double), const std::vector<double>& noise = {}) {
  std::vector<EnvelopePoint> p;
  const double s3[] = {0.0, 2.0, 5.0, 10.0, 20.0};
  std::size_t k = 0;
  for (const double s : s3)
    for (int seed = 0; seed < 3; ++seed, ++k)
      p.push_back({s * kMPa, sigma1(s * kMPa) + (noise.empty() ? 0.0 : noise[k % noise.size()] * kMPa)});
  return p;
}

double coulomb(double s3) {  // c = 10 MPa, phi = 30 deg: q = 3, UCS = 2 c sqrt(q)
  return 2.0 * 10 * kMPa * std::sqrt(3.0) + 3.0 * s3;
}
double hoek(double s3) { return s3 + std::sqrt(10.0 * 50 * kMPa * s3 + 50 * kMPa * 50 * kMPa); }

TEST(Envelope, MohrCoulombRecoversCohesionAndFrictionAngle) {
  const MohrCoulombFit f = fit_mohr_coulomb(points_of(coulomb));
  ASSERT_TRUE(f.valid);
  EXPECT_NEAR(f.q, 3.0, 1e-9);
  EXPECT_NEAR(f.friction_deg, 30.0, 1e-7);
  EXPECT_NEAR(f.cohesion, 10 * kMPa, 1e-3);
  EXPECT_NEAR(f.rms, 0.0, 1e-3);
  // With scatter: within three standard errors, and the errors are not nil.
  const MohrCoulombFit g = fit_mohr_coulomb(points_of(coulomb, {1.5, -0.7, -0.8, 0.4, -1.1, 0.9, 0.2}));
  ASSERT_TRUE(g.valid);
  EXPECT_GT(g.se_friction_deg, 0.0);
  EXPECT_GT(g.se_cohesion, 0.0);
  EXPECT_NEAR(g.friction_deg, 30.0, 3 * g.se_friction_deg);
  EXPECT_NEAR(g.cohesion, 10 * kMPa, 3 * g.se_cohesion);
  EXPECT_GT(g.rms, 0.3 * kMPa);
}

TEST(Envelope, HoekBrownRecoversSigmaCiAndMi) {
  const HoekBrownFit f = fit_hoek_brown(points_of(hoek));
  ASSERT_TRUE(f.valid);
  EXPECT_NEAR(f.sigma_ci, 50 * kMPa, 1e-2);
  EXPECT_NEAR(f.m_i, 10.0, 1e-9);
  EXPECT_NEAR(hoek_brown_sigma1(f, 7 * kMPa), hoek(7 * kMPa), 1e-3);
  const HoekBrownFit g = fit_hoek_brown(points_of(hoek, {1.5, -0.7, -0.8, 0.4, -1.1, 0.9, 0.2}));
  ASSERT_TRUE(g.valid);
  EXPECT_NEAR(g.sigma_ci, 50 * kMPa, 3 * g.se_sigma_ci);
  EXPECT_NEAR(g.m_i, 10.0, 3 * g.se_m_i);
  // A Mohr-Coulomb line through a curved envelope misfits it more than Hoek-Brown does.
  EXPECT_GT(fit_mohr_coulomb(points_of(hoek)).rms, 10 * f.rms + 0.1 * kMPa);
}

TEST(Envelope, NoFitWithoutTwoConfinementsOrWithoutFriction) {
  EXPECT_FALSE(fit_mohr_coulomb({{0, 30 * kMPa}, {0, 31 * kMPa}, {0, 29 * kMPa}}).valid);
  EXPECT_FALSE(fit_hoek_brown({{0, 30 * kMPa}, {5 * kMPa, 40 * kMPa}}).valid);
  // sigma_1 - sigma_3 constant (q = 1): a friction angle of nil is no Mohr-Coulomb fit.
  const MohrCoulombFit f = fit_mohr_coulomb({{0, 30 * kMPa}, {5 * kMPa, 35 * kMPa}, {10 * kMPa, 40 * kMPa}});
  EXPECT_FALSE(f.valid);
  EXPECT_NEAR(f.q, 1.0, 1e-9);
}

}  // namespace
}  // namespace bpm2d
