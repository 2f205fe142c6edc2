// The thread governor (core/thread_governor.h) on synthetic step times: it keeps the full count
// while that is faster, drops to one thread when one is faster (a competing process), comes back
// when the competition ends, and is not fooled by one lucky probe. Its choice never changes
// results (tests/test_determinism.cpp).
#include <gtest/gtest.h>

#include <functional>

#include "core/thread_governor.h"

namespace bpm2d {
namespace {

/// Steps for `seconds` of simulated wall time; `time(threads)` is each step's.
void drive(ThreadGovernor& g, double seconds, const std::function<double(int)>& time) {
  for (double t = 0.0; t < seconds;) {
    const double dt = time(g.next(2));
    g.took(dt);
    t += dt;
  }
}

/// Steps taking t1 on one thread and tn on more.
void drive(ThreadGovernor& g, double seconds, double t1, double tn) {
  drive(g, seconds, [&](int threads) { return threads == 1 ? t1 : tn; });
}

TEST(ThreadGovernor, FollowsTheFasterCountAndProbesAgain) {
  ThreadGovernor g;
  EXPECT_EQ(g.next(2), 2);  // the full count until the first probe
  drive(g, 0.3, 2e-3, 1e-3);
  EXPECT_EQ(g.probes(), 1);
  EXPECT_EQ(g.chosen(), 2);
  // A competing process: two threads now take longer than one (the run's next window shows it).
  drive(g, 0.5, 2e-3, 5e-3);
  EXPECT_GE(g.probes(), 2);
  EXPECT_LE(g.probes(), 3);  // (one more where a window held steps from before the change)
  EXPECT_EQ(g.chosen(), 1);
  EXPECT_EQ(g.next(2), 1);
  // It ends: the next probe goes back to two.
  const int loaded = g.probes();
  drive(g, 1.5, 2e-3, 1e-3);
  EXPECT_EQ(g.probes(), loaded + 1);
  EXPECT_EQ(g.chosen(), 2);
}

TEST(ThreadGovernor, AMeanNotAMedianDecides) {
  // Beside a competing process most two-thread steps are fast and a few lose a time slice: the
  // median favours two threads, the mean (what the run takes) favours one.
  ThreadGovernor g;
  int k = 0;
  drive(g, 0.3, [&](int threads) { return threads == 1 ? 2e-3 : (++k % 4 == 0 ? 8e-3 : 1e-3); });
  EXPECT_EQ(g.probes(), 1);
  EXPECT_EQ(g.chosen(), 1);
}

TEST(ThreadGovernor, OneLuckyProbeCostsOneWindow) {
  // Beside a competing process two threads cost 5 ms a step, except during one probe that the
  // other process happens to spare (1 ms): the governor goes to two threads, its run's first
  // window measures 5 ms, and the probe that starts at once takes it back to one.
  ThreadGovernor g;
  drive(g, 0.3, 2e-3, 5e-3);
  ASSERT_EQ(g.chosen(), 1);
  const int lucky = g.probes() + 1;
  drive(g, 1.2, [&](int threads) { return threads == 1 ? 2e-3 : (g.probes() + 1 == lucky ? 1e-3 : 5e-3); });
  ASSERT_EQ(g.probes(), lucky);
  EXPECT_EQ(g.chosen(), 2);
  drive(g, 0.4, 2e-3, 5e-3);
  EXPECT_EQ(g.probes(), lucky + 1);
  EXPECT_EQ(g.chosen(), 1);
}

TEST(ThreadGovernor, ProbesCostLittleAndGrowRarer) {
  // Idle, two threads twice as fast: each probe's steps on one thread take 1 ms longer than on
  // two. Each probe that keeps two threads doubles the period, up to kLongestPeriodSeconds, and
  // ends after its first timed steps (hopeless), not after kProbeSeconds.
  ThreadGovernor g;
  int one = 0;
  auto idle = [&](int threads) { return threads == 1 ? (++one, 2e-3) : 1e-3; };
  drive(g, 10.0, idle);
  EXPECT_EQ(g.chosen(), 2);
  EXPECT_EQ(g.probes(), 4);  // at 0.1, 1.1, 3.2 and 7.3 s
  const int per_probe = ThreadGovernor::kSettle + ThreadGovernor::kProbeMinSteps;
  EXPECT_EQ(one, 4 * per_probe);
  drive(g, 50.0, idle);
  EXPECT_EQ(g.probes(), 10);  // then every 8 s
  EXPECT_EQ(one, 10 * per_probe);
  EXPECT_LT((2e-3 - 1e-3) * one, 0.005 * 60.0);  // 0.012 when each probe ran 0.1 s
}

TEST(ThreadGovernor, AProbeThatIsCloseRunsItsWholeTime) {
  // One thread 30 % slower than two (below kHopeless): the probe is timed for kProbeSeconds.
  ThreadGovernor g;
  int one = 0;
  drive(g, 0.3, [&](int threads) { return threads == 1 ? (++one, 1.3e-3) : 1e-3; });
  ASSERT_EQ(g.probes(), 1);
  EXPECT_EQ(g.chosen(), 2);
  EXPECT_GE(one * 1.3e-3, ThreadGovernor::kProbeSeconds);
}

TEST(ThreadGovernor, ALoadThatArrivesIsSeenBeforeThePeriodEnds) {
  // Idle for a minute (the period has grown to 8 s), then a competing process: the run's next
  // window is slower than the choice's mean, so it probes at once and drops to one thread.
  ThreadGovernor g;
  drive(g, 60.0, 2e-3, 1e-3);
  ASSERT_EQ(g.chosen(), 2);
  const int before = g.probes();
  drive(g, 0.5, 2e-3, 5e-3);          // within 0.5 s, not the 8 s period
  EXPECT_LE(g.probes(), before + 2);  // (one more where the idle run ended inside a probe)
  EXPECT_EQ(g.chosen(), 1);
}

TEST(ThreadGovernor, WorkThatGrowsIsNotALoadThatArrives) {
  // Genesis: the packing's contacts form and each step costs more (here three times as much
  // after 3 s), on one thread as on two. Timed per unit of work that is no change of load: the
  // probes come at their period only. Timed per step, each slower window would probe at once.
  auto run = [](bool per_work) {
    ThreadGovernor g;
    for (double t = 0.0; t < 3.0;) {
      const double work = 1.0 + 2.0 * t / 3.0;
      const double dt = (g.next(2) == 1 ? 2e-3 : 1e-3) * work;
      if (per_work)
        g.took(dt, work);
      else
        g.took(dt);
      t += dt;
    }
    EXPECT_EQ(g.chosen(), 2);
    return g.probes();
  };
  EXPECT_EQ(run(true), 2);  // at 0.1 and 1.2 s (the next at 3.3 s)
  EXPECT_GT(run(false), 2);
}

TEST(ThreadGovernor, NeverAboveTheAllowedCount) {
  ThreadGovernor g;
  drive(g, 0.3, 2e-3, 1e-3);
  EXPECT_EQ(g.next(4), 4);
  EXPECT_EQ(g.next(1), 1);
}

}  // namespace
}  // namespace bpm2d
