// Measurement definitions on synthetic curves whose answers are known.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "lab/metrics.h"

namespace bpm2d {
namespace {

/// Linear to 60 MPa at E = 20 GPa, nu = 0.25; cracks start at 20 MPa and accelerate at 45 MPa;
/// then a drop after peak.
std::vector<Sample> synthetic() {
  std::vector<Sample> s;
  const double E = 20e9, nu = 0.25;
  for (int i = 0; i <= 600; ++i) {
    Sample a;
    a.axial_strain = i * 5e-6;
    a.axial_stress = E * a.axial_strain;
    a.lateral_strain = -nu * a.axial_strain;
    const double sig = a.axial_stress / 1e6;
    double n = 0.0;
    if (sig > 20.0) n += 2.0 * (sig - 20.0);
    if (sig > 45.0) n += 30.0 * (sig - 45.0);
    a.cracks_tension = static_cast<std::int64_t>(std::floor(n + 1e-9));
    s.push_back(a);
  }
  Sample post = s.back();
  post.axial_strain += 1e-4;
  post.axial_stress = 40e6;
  post.cracks_tension += 500;
  s.push_back(post);
  return s;
}

TEST(Metrics, SecantModulusPoissonPeak) {
  const Metrics m = analyze(synthetic());
  EXPECT_NEAR(m.peak_stress, 60e6, 1.0);
  EXPECT_TRUE(m.has_peak);
  EXPECT_NEAR(m.youngs_modulus, 20e9, 1e-6 * 20e9);
  EXPECT_NEAR(m.poisson_ratio, 0.25, 1e-9);
}

TEST(Metrics, CrackInitiationAtTwoPercentOfCracksAtPeak) {
  const std::vector<Sample> s = synthetic();
  const Metrics m = analyze(s);
  // cracks at peak = 2*40 + 30*15 = 530; 2 % = 10.6 -> 11 cracks -> 2 (sig - 20) >= 11 -> 25.5 MPa
  EXPECT_EQ(m.cracks_at_peak, 530);
  EXPECT_NEAR(m.crack_initiation / 1e6, 25.5, 0.11);
}

TEST(Metrics, CrackDamageFindsTheAcceleration) {
  const std::vector<Sample> s = synthetic();
  const Metrics m = analyze(s);
  EXPECT_NEAR(m.crack_damage / 1e6, 45.0, 1.0);
  // The indices name the samples the two stresses come from.
  EXPECT_EQ(s[m.initiation_index].axial_stress, m.crack_initiation);
  EXPECT_EQ(s[m.damage_index].axial_stress, m.crack_damage);
  EXPECT_LT(m.initiation_index, m.damage_index);
}

/// Linear to 60 MPa at 20 GPa; crack count N(sigma) given per MPa, no post-peak drop needed.
std::vector<Sample> with_counts(double (*count)(double sig_mpa, std::mt19937_64&), std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<Sample> s;
  for (int i = 0; i <= 600; ++i) {
    Sample a;
    a.axial_strain = i * 5e-6;
    a.axial_stress = 20e9 * a.axial_strain;
    a.lateral_strain = -0.25 * a.axial_strain;
    a.cracks_tension = static_cast<std::int64_t>(count(a.axial_stress / 1e6, rng));
    s.push_back(a);
  }
  return s;
}

/// Three stages: steady cracking from 20 MPa at 4 per MPa, 16 per MPa from 40 MPa, 64 per MPa from
/// 55 MPa (the burst before the peak).
double three_stage(double sig, std::mt19937_64&) {
  double n = 0.0;
  if (sig > 20.0) n += 4.0 * (sig - 20.0);
  if (sig > 40.0) n += 12.0 * (sig - 40.0);
  if (sig > 55.0) n += 48.0 * (sig - 55.0);
  return std::floor(n + 1e-9);
}

TEST(Metrics, CrackDamageIsWhereTheAccelerationStarts) {
  const std::vector<Sample> s = with_counts(three_stage, 0);
  const Metrics m = analyze(s);
  EXPECT_NEAR(m.crack_damage / 1e6, 40.0, 0.5);
  // The two-segment hinge takes the burst's bend, or splits the difference, not the start.
  EXPECT_GT(m.crack_damage_two_segment / 1e6, 47.0);
  EXPECT_EQ(s[m.damage_two_segment_index].axial_stress, m.crack_damage_two_segment);
  const ThreeSegmentFit f = crack_three_segment_fit(s, m.initiation_index, m.peak_index);
  ASSERT_TRUE(f.found);
  EXPECT_NEAR(s[f.first_hinge].axial_stress / 1e6, 40.0, 0.5);
  EXPECT_NEAR(s[f.second_hinge].axial_stress / 1e6, 55.0, 0.5);
  EXPECT_GT(f.first_rise_z, kCrackRateRiseZ);
}

/// One bend at 45 MPa: cracks as a Poisson process, 1.5 per MPa from 20 MPa, 12 per MPa above 45.
double one_bend_poisson(double sig, std::mt19937_64& rng) {
  static double n = 0.0, last = 0.0;
  if (sig == 0.0) n = last = 0.0;
  const double rate = sig > 45.0 ? 12.0 : sig > 20.0 ? 1.5 : 0.0;
  std::poisson_distribution<int> d(rate * (sig - last) + 1e-12);
  n += d(rng);
  last = sig;
  return n;
}

TEST(Metrics, CrackDamageIgnoresBendsWithinCountingScatter) {
  // On a curve with one bend, a three-segment fit can place its first bend on counting noise; the
  // reading must fall back to the single bend. With only ~40 cracks before the bend, 4 sigma (the
  // fit picks the bend, so its z is the largest of many) leaves 2 of these 400 curves with a false
  // bend, 3 sigma about 2 %: allow 1 %.
  int off = 0;
  for (std::uint64_t seed = 1; seed <= 400; ++seed) {
    const Metrics m = analyze(with_counts(one_bend_poisson, seed));
    if (std::fabs(m.crack_damage / 1e6 - 45.0) > 1.5) ++off;
  }
  EXPECT_LE(off, 4);
}

TEST(Metrics, CrackDamageOnAConvexCurveComesBeforeTheTwoSegmentHinge) {
  // A crack count that accelerates from crack initiation to the peak, N = 1000 (exp(sig/10) - 1):
  // the start of the acceleration is before the point where the final burst takes over.
  const Metrics m = analyze(with_counts(
      [](double sig, std::mt19937_64&) { return std::floor(1000.0 * (std::exp(sig / 10.0) - 1.0)); }, 0));
  EXPECT_LT(m.crack_damage, m.crack_damage_two_segment - 3e6);
  EXPECT_GT(m.crack_damage, m.crack_initiation);
}

/// Crack counts in bursts of `burst` cracks (variance / mean = burst: overdispersed as bonded
/// specimens' counts are), at `rate(sig)` cracks per MPa on average, on the curve of with_counts.
std::vector<Sample> bursts(double (*rate)(double sig_mpa), double burst, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<Sample> s;
  double n = 0.0;
  for (int i = 0; i <= 600; ++i) {
    Sample a;
    a.axial_strain = i * 5e-6;
    a.axial_stress = 20e9 * a.axial_strain;
    a.lateral_strain = -0.25 * a.axial_strain;
    const double sig = a.axial_stress / 1e6;
    std::poisson_distribution<int> d(rate(sig) * 0.1 / burst + 1e-12);  // 0.1 MPa per sample
    n += burst * d(rng);
    a.cracks_tension = static_cast<std::int64_t>(n);
    s.push_back(a);
  }
  return s;
}

double convex_rate(double sig) { return sig > 20.0 ? 0.25 * std::exp(sig / 10.0) : 0.0; }
double one_knee_rate(double sig) { return sig > 45.0 ? 30.0 : sig > 20.0 ? 3.0 : 0.0; }
double two_knee_rate(double sig) { return sig > 55.0 ? 84.0 : sig > 40.0 ? 20.0 : sig > 20.0 ? 4.0 : 0.0; }

TEST(CrackDamageSpread, TheDispersionOfTheCountsIsMeasured) {
  // Poisson counting reads about 1; bursts of five, about 5 (each over 10 curves, the mean).
  double poisson = 0.0, five = 0.0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const std::vector<Sample> p = bursts(two_knee_rate, 1.0, seed), f = bursts(two_knee_rate, 5.0, seed);
    poisson += crack_damage_spread(p, analyze(p)).dispersion / 10.0;
    five += crack_damage_spread(f, analyze(f)).dispersion / 10.0;
  }
  std::printf("dispersion read: Poisson %.2f, bursts of five %.2f\n", poisson, five);
  EXPECT_GT(poisson, 0.99);
  EXPECT_LT(poisson, 1.5);
  EXPECT_GT(five, 3.5);
  EXPECT_LT(five, 7.0);
}

/// Of 20 curves (seeds 1..20), how many read a single onset, and how many of those within 2 MPa
/// of `knee` (0: not checked); every curve's range holds its crack_damage.
struct Verdicts {
  int single = 0, near_knee = 0;
};
Verdicts verdicts(double (*rate)(double), double burst, double knee) {
  Verdicts v;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const std::vector<Sample> s = bursts(rate, burst, seed);
    const Metrics m = analyze(s);
    const CrackDamageSpread c = crack_damage_spread(s, m);
    EXPECT_LE(c.low, m.crack_damage);
    EXPECT_GE(c.high, m.crack_damage);
    if (!c.single_onset) {
      EXPECT_TRUE(std::isnan(c.onset_stress));
      continue;
    }
    ++v.single;
    if (std::fabs(c.onset_stress / 1e6 - knee) <= 2.0) ++v.near_knee;
  }
  return v;
}

TEST(CrackDamageSpread, PoissonCountsTellAConvexCurveFromKnees) {
  // A count convex from crack initiation to the peak (no knee) reads "no single onset", not a
  // number; one knee (45 MPa) and two (40 and 55 MPa) read their first knee.
  EXPECT_LE(verdicts(convex_rate, 1.0, 0.0).single, 1);
  const Verdicts one = verdicts(one_knee_rate, 1.0, 45.0), two = verdicts(two_knee_rate, 1.0, 40.0);
  EXPECT_GE(one.near_knee, 19);
  EXPECT_GE(two.near_knee, 19);
}

TEST(CrackDamageSpread, OverdispersedCountsAsMeasured) {
  // Bursts of five cracks (dispersion 5, about 200 independent bursts before the peak): the data
  // tell less. Measured when the verdict was fixed: the convex curve read a single onset in 7 of
  // 20; one knee in 18, each within 2 MPa of the knee; two knees in 13, 11 of them within 2 MPa of
  // the first knee (the other two 2.2 and 3 MPa off). These bounds hold that behaviour; the
  // weakness is reported with the verdict (src/lab/README.md).
  EXPECT_LE(verdicts(convex_rate, 5.0, 0.0).single, 8);
  const Verdicts one = verdicts(one_knee_rate, 5.0, 45.0), two = verdicts(two_knee_rate, 5.0, 40.0);
  EXPECT_GE(one.near_knee, 17);
  EXPECT_EQ(one.near_knee, one.single);
  EXPECT_GE(two.near_knee, 10);
  EXPECT_LE(two.single - two.near_knee, 3);
}

TEST(CrackDamageSpread, TheRangeHoldsEveryEstimatorAndSampling) {
  const std::vector<Sample> s = with_counts(three_stage, 0);
  const Metrics m = analyze(s);
  const CrackDamageSpread c = crack_damage_spread(s, m);
  for (const auto& row : c.stress)
    for (double v : row) {
      ASSERT_TRUE(std::isfinite(v));
      EXPECT_LE(c.low, v);
      EXPECT_GE(c.high, v);
    }
  EXPECT_EQ(c.stress[0][0], m.crack_damage_two_segment);
  EXPECT_NEAR(c.stress[2][0] / 1e6, 40.0, 1.0);  // the four-segment fit's first bend, on a clean curve
  EXPECT_TRUE(c.single_onset);
}

TEST(Metrics, VolumetricReversal) {
  std::vector<Sample> s;
  for (int i = 0; i <= 100; ++i) {
    Sample a;
    a.axial_strain = i * 1e-5;
    a.axial_stress = i * 1e6;
    // lateral expansion accelerating: volumetric (2D) strain peaks at i = 70
    a.lateral_strain = -0.3 * a.axial_strain - (i > 50 ? 0.5e-5 * (i - 50) * (i - 50) / 20.0 : 0.0);
    s.push_back(a);
  }
  const Metrics m = analyze(s);
  // d/di [1e-5 i - 0.3e-5 i - 0.5e-5 (i-50)^2 / 20] = 0 -> 0.7 = (i - 50) / 20 -> i = 64
  EXPECT_NEAR(m.crack_damage_volumetric_2d / 1e6, 64.0, 1.0);
  EXPECT_LT(m.crack_damage_volumetric_eq5, m.crack_damage_volumetric_2d);
}

}  // namespace
}  // namespace bpm2d
