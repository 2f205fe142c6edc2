// The calibration sequence (lab/calibration.h) on a closed-form model whose answer is known: a
// jointed specimen at two orientations, its E and peak made from the key groups' values.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "lab/calibration.h"

namespace bpm2d {
namespace {

double value_of(const Overrides& set, const std::string& key, double otherwise) {
  for (const auto& [k, v] : set)
    if (k == key) return v;
  return otherwise;
}

/// Joint planes across the load (dip 0) put their stiffness in series with the matrix's; along it
/// (dip 90) side by side. The matrix's strengths carry the peak across the planes, the planes'
/// strength the peak along them; a wider spread of the matrix's strengths starts cracking earlier.
std::map<std::string, double> jointed_model(const Overrides& set) {
  const double m = value_of(set, "matrix.E", 1.0), j = value_of(set, "joint.kn", 1.0);
  const double sm = value_of(set, "matrix.s", 10.0), sj = value_of(set, "joint.s", 3.0);
  const double f = value_of(set, "matrix.std", 1.0) / sm;
  const bool along = value_of(set, "joint.dip_deg", 0.0) == 90.0;
  const double e = along ? 22.0 * m + 3.0 * j : 1.0 / (1.0 / (30.0 * m) + 1.0 / (40.0 * j));
  const double matrix_peak = 2.2 * sm * (1.0 - 0.6 * f);
  const double peak = along ? 5.0 * sj + 0.4 * matrix_peak : matrix_peak + 0.5 * sj;
  return {{"youngs_modulus_GPa", e},
          {"poisson_ratio", 0.25},
          {"peak_strength_MPa", peak},
          {"crack_initiation_over_peak", 0.55 - 0.8 * f}};
}

CalibrationPlan two_orientation_plan() {
  CalibrationPlan plan;
  plan.seeds = 1;
  plan.max_runs = 80;
  plan.iterations = 3;
  plan.modulus_keys = {"joint.kn"};  // E across the planes: their stiffness, in series
  plan.strength_keys = {"matrix.s"};
  plan.std_keys = {"matrix.std"};
  // The targets are the model's at matrix.E 1.1, joint.kn 0.8, matrix.s 12, matrix.std 3 and
  // joint.s 2.5: reachable, and not the start (1, 1, 10, 1, 3).
  plan.targets = {
      {"youngs_modulus_GPa", 16.246}, {"peak_strength_MPa", 23.69}, {"crack_initiation_over_peak", 0.35}};
  plan.tolerance = {
      {"youngs_modulus_GPa", 0.02}, {"peak_strength_MPa", 0.02}, {"crack_initiation_over_peak", 0.02}};
  plan.second.at = {{"joint.dip_deg", 90.0}};
  plan.second.modulus_keys = {"matrix.E"};  // E along the planes: the matrix's
  plan.second.strength_keys = {"joint.s"};
  plan.second.targets = {{"youngs_modulus_GPa", 26.6}, {"peak_strength_MPa", 21.476}};
  plan.second.tolerance = {{"youngs_modulus_GPa", 0.02}, {"peak_strength_MPa", 0.02}};
  return plan;
}

const std::map<std::string, double> kStart = {
    {"matrix.E", 1.0}, {"joint.kn", 1.0}, {"matrix.s", 10.0}, {"matrix.std", 1.0}, {"joint.s", 3.0}};

TEST(Calibration, TwoOrientationsReachEveryTargetOfAJointedModel) {
  const CalibrationPlan plan = two_orientation_plan();
  const CalibrationOutcome out = calibrate(plan, kStart, jointed_model);
  ASSERT_TRUE(out.reached) << (out.unreached.empty() ? "" : out.unreached.front());
  EXPECT_LE(out.runs, plan.max_runs);
  // The parameters found give every target at its own orientation.
  Overrides second = out.parameters;
  second.insert(second.end(), plan.second.at.begin(), plan.second.at.end());
  const auto across = jointed_model(out.parameters), along = jointed_model(second);
  EXPECT_NEAR(across.at("youngs_modulus_GPa") / 16.246, 1.0, 0.02);
  EXPECT_NEAR(across.at("peak_strength_MPa") / 23.69, 1.0, 0.02);
  EXPECT_NEAR(across.at("crack_initiation_over_peak"), 0.35, 0.02);
  EXPECT_NEAR(along.at("youngs_modulus_GPa") / 26.6, 1.0, 0.02);
  EXPECT_NEAR(along.at("peak_strength_MPa") / 21.476, 1.0, 0.02);
  EXPECT_NEAR(out.achieved.at("second.peak_strength_MPa"), along.at("peak_strength_MPa"), 1e-12);
  // Both orientations' steps ran, each evaluation at its own angle.
  const auto has = [&](const char* step) {
    return std::any_of(out.log.begin(), out.log.end(),
                       [&](const CalibrationStep& s) { return s.step == step; });
  };
  EXPECT_TRUE(has("elastic, second"));
  EXPECT_TRUE(has("peak, second"));
  EXPECT_TRUE(has("final, second"));
}

TEST(Calibration, ASecondTargetOutOfReachIsNamed) {
  // The planes' strength cannot lower the peak along them below the matrix's share (0.4 of its
  // peak): the calibration stops at its budget and names that target, with the others reached.
  CalibrationPlan plan = two_orientation_plan();
  plan.second.targets["peak_strength_MPa"] = 5.0;
  plan.max_runs = 40;
  const CalibrationOutcome out = calibrate(plan, kStart, jointed_model);
  EXPECT_FALSE(out.reached);
  ASSERT_EQ(out.unreached.size(), 1u);
  EXPECT_EQ(out.unreached[0], "second.peak_strength_MPa");
  EXPECT_LE(out.runs, plan.max_runs);
}

}  // namespace
}  // namespace bpm2d
