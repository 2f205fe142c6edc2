// Closed-form checks of the integrator in a World (label "verification"): the central-difference
// step is stable just below its limit 2 / omega and unstable just above it, the time-step rule
// stays below that limit, and PFC's local damping takes the energy ratio (1 - alpha) / (1 + alpha)
// each half cycle of a linear oscillator.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "core/world.h"
#include "test_support.h"

namespace bpm2d {
namespace {

/// One degree of freedom: the bonded pair across a gap (the bond alone acts, so the spring is
/// linear), A held, rotations fixed, B moving along the bond: k = kn_bar A, omega = sqrt(k / m).
struct Oscillator {
  World w;
  double omega = 0.0;
  explicit Oscillator(double damping) : w(test::bonded_pair(test::test_material(1e12, 1e12), 2e-6)) {
    StepSettings st = w.step_settings();
    st.damping = damping;
    st.fix_rotation = true;
    w.set_step_settings(st);
    w.p.fixed[0] = 7;
    const ParallelBond& b = w.bonds.law[0];
    omega = std::sqrt(b.kn * b.area / w.p.mass[1]);
  }
  /// The spring's stretch, from the bond's force. (Not B's position: the first step's increment
  /// v0 dt is counted before B has moved, so B oscillates about a rest point v0 dt off x0.)
  double stretch() const { return w.bonds.state[0].fn / (w.bonds.law[0].kn * w.bonds.law[0].area); }
};

TEST(Verification, CentralDifferenceIsStableJustBelowTwoOverOmegaAndNotAbove) {
  for (const double f : {0.95, 1.05}) {
    Oscillator o(0.0);
    o.w.set_dt(f * 2.0 / o.omega);
    const double v0 = 1e-3;
    o.w.p.v[1] = Vec2(v0, 0.0);
    const double a = v0 / o.omega;  // the amplitude; 4e-10 m, far inside the 2 um gap
    double worst = 0.0;
    for (int i = 0; i < 400 && worst < 1e3 * a; ++i) {
      o.w.step();
      worst = std::max(worst, std::fabs(o.stretch()));
    }
    // Stable, the discrete amplitude is a / sqrt(1 - (omega dt / 2)^2) = 3.2 a at 0.95; unstable,
    // it grows by 1.9 a step at 1.05.
    if (f < 1.0)
      EXPECT_LT(worst, 5.0 * a) << f;
    else
      EXPECT_GT(worst, 1e3 * a) << f;
  }
  // The rule: sqrt(m / k_sum) with k_sum >= k, times the safety factor, is below the limit.
  Oscillator o(0.0);
  EXPECT_LE(o.w.critical_dt(), 1.0 / o.omega);
  EXPECT_LT(o.w.dt(), 2.0 / o.omega);
}

TEST(Verification, LocalDampingTakesOneMinusAlphaOverOnePlusAlphaEachHalfCycle) {
  // Towards the rest position the damping lowers the driving force to (1 - alpha) |F|, away from
  // it raises the restoring force to (1 + alpha) |F|: from one turning point to the next the
  // stored energy 1/2 k A^2 falls by (1 - alpha) / (1 + alpha).
  for (const double alpha : {0.1, 0.3, 0.7}) {
    Oscillator o(alpha);
    o.w.set_dt(0.01 * 2.0 / o.omega);
    o.w.p.v[1] = Vec2(1e-3, 0.0);
    std::vector<double> amplitude;  // |stretch| at each turning point
    double v_prev = o.w.p.v[1].x();
    for (int i = 0; i < 100000 && amplitude.size() < 5; ++i) {
      o.w.step();
      const double v = o.w.p.v[1].x();
      if (v * v_prev < 0.0) amplitude.push_back(std::fabs(o.stretch()));
      v_prev = v;
    }
    ASSERT_EQ(amplitude.size(), 5u) << alpha;
    const double expect = (1.0 - alpha) / (1.0 + alpha);
    for (std::size_t k = 0; k + 1 < amplitude.size(); ++k) {
      const double ratio = amplitude[k + 1] * amplitude[k + 1] / (amplitude[k] * amplitude[k]);
      EXPECT_NEAR(ratio / expect, 1.0, 0.01) << "alpha " << alpha << ", half cycle " << k;
    }
  }
}


// The blow-up guard (World::set_blowup_guard, on by default): the step in which a state stops
// being a number, or a particle's displacement since the neighbour build passes half the skin by
// half the smallest radius (it moved at least half that radius in the step), throws AssemblyBlewUp.
// Detection delay, counted from the first step that is wrong, on the oscillator above (a 1 mm
// disk, amplitude 4e-10 m at the start): a NaN is caught in the step that makes it; a time step
// twice the stability limit, where the motion grows 14-fold a step, within 10 steps.
TEST(Guard, ANotANumberIsCaughtInTheStepThatMakesIt) {
  Oscillator o(0.0);
  o.w.p.v[1] = Vec2(1e-3, 0.0);
  for (int i = 0; i < 20; ++i) o.w.step();
  o.w.p.v[1] = Vec2(std::nan(""), 0.0);
  EXPECT_THROW(o.w.step(), AssemblyBlewUp);
}

TEST(Guard, AParticleThatJumpsHalfItsRadiusInOneStepIsCaught) {
  Oscillator o(0.0);
  o.w.bonds.intact[0] = 0;  // B free, moving away from A: its velocity is its step
  for (int i = 0; i < 20; ++i) o.w.step();
  // A quarter of the radius in one step passes; 0.7 of it is caught (the guard's bound is half the
  // radius beyond half the skin, 0.1 radius here: a jump of 0.5 to 0.6 radius, whatever came before).
  o.w.p.v[1] = Vec2(0.25 * test::kPairR / o.w.dt(), 0.0);
  EXPECT_NO_THROW(o.w.step());
  o.w.p.v[1] = Vec2(0.7 * test::kPairR / o.w.dt(), 0.0);
  EXPECT_THROW(o.w.step(), AssemblyBlewUp);
}

TEST(Guard, ATimeStepTwiceTheStabilityLimitIsCaughtWithinTenSteps) {
  for (const double f : {2.0, 1.5}) {
    Oscillator o(0.0);
    o.w.p.v[1] = Vec2(1e-3, 0.0);
    for (int i = 0; i < 20; ++i) o.w.step();
    o.w.set_dt(f * 2.0 / o.omega);
    int steps = 0;
    try {
      for (; steps < 1000; ++steps) o.w.step();
    } catch (const AssemblyBlewUp& e) {
      EXPECT_NE(std::string(e.what()).find("stability limit"), std::string::npos) << e.what();
    }
    ++steps;  // the step that threw
    EXPECT_LE(steps, f == 2.0 ? 10 : 15) << f << " x the limit";
    std::printf("[ measured ] time step %.1f x the stability limit: caught at the %d-th step\n", f, steps);
  }
}

TEST(Guard, OffItLetsTheStepGoOn) {
  Oscillator o(0.0);
  o.w.set_blowup_guard(false);
  o.w.p.v[1] = Vec2(0.6 * test::kPairR / o.w.dt(), 0.0);
  EXPECT_NO_THROW(o.w.step());
}

}  // namespace
}  // namespace bpm2d
