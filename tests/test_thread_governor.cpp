// The thread governor (core/thread_governor.h) on synthetic step times: it keeps the full count
// while that is faster, drops to one thread when one is faster (a competing process), and comes
// back when the competition ends. Its choice never changes results (tests/test_determinism.cpp).
#include <gtest/gtest.h>

#include "core/thread_governor.h"

namespace bpm2d {
namespace {

/// Runs `steps` steps whose wall time is t1 on one thread and tn on more.
void drive(ThreadGovernor& g, int steps, double t1, double tn) {
  for (int i = 0; i < steps; ++i) g.took(g.next(2) == 1 ? t1 : tn);
}

TEST(ThreadGovernor, FollowsTheFasterCountAndProbesAgain) {
  ThreadGovernor g;
  EXPECT_EQ(g.next(2), 2);  // the full count until the first probe
  drive(g, ThreadGovernor::kFirst + 200, 2e-3, 1e-3);
  EXPECT_EQ(g.probes(), 1);
  EXPECT_EQ(g.chosen(), 2);
  // A competing process: two threads now take longer than one.
  drive(g, ThreadGovernor::kPeriod + 200, 2e-3, 5e-3);
  EXPECT_EQ(g.probes(), 2);
  EXPECT_EQ(g.chosen(), 1);
  EXPECT_EQ(g.next(2), 1);
  // It ends: the next probe goes back to two.
  drive(g, ThreadGovernor::kPeriod + 200, 2e-3, 1e-3);
  EXPECT_EQ(g.probes(), 3);
  EXPECT_EQ(g.chosen(), 2);
}

TEST(ThreadGovernor, ATotalNotAMedianDecides) {
  // Beside a competing process most two-thread steps are fast and a few lose a time slice: the
  // median favours two threads, the total (what the run takes) favours one.
  ThreadGovernor g;
  int k = 0;
  for (int i = 0; i < ThreadGovernor::kFirst + 200; ++i) {
    const int t = g.next(2);
    g.took(t == 1 ? 2e-3 : (++k % 4 == 0 ? 8e-3 : 1e-3));
  }
  EXPECT_EQ(g.probes(), 1);
  EXPECT_EQ(g.chosen(), 1);
}

TEST(ThreadGovernor, NeverAboveTheAllowedCount) {
  ThreadGovernor g;
  drive(g, ThreadGovernor::kFirst + 200, 2e-3, 1e-3);
  EXPECT_EQ(g.next(4), 4);
  EXPECT_EQ(g.next(1), 1);
}

}  // namespace
}  // namespace bpm2d
