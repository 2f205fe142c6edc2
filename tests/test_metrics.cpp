// Measurement definitions on synthetic curves whose answers are known.
#include <gtest/gtest.h>

#include <cmath>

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
