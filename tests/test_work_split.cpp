// The step's split of each sweep among threads (core/work_split.h) on synthetic times: the ranges
// cover every item once, in thread order, whatever the shares; a thread that is slower per item
// gets fewer items until the times agree; no share falls below its floor; a new thread count
// starts from even shares. The split never changes results (tests/test_determinism.cpp runs the
// parallel path on 1 and 2 threads and with the count switching).
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "core/work_split.h"

namespace bpm2d {
namespace {

/// One step of `threads` threads, thread t taking cost[t] seconds per item of its range in both
/// phases; returns thread 0's items in phase 0.
std::int64_t step(WorkSplit& s, int threads, std::int64_t n, const std::vector<double>& cost) {
  std::int64_t first = 0;
  for (int ph = 0; ph < WorkSplit::kPhases; ++ph)
    for (int t = 0; t < threads; ++t) {
      const auto [lo, hi] = s.range(ph, t, threads, n);
      if (ph == 0 && t == 0) first = hi - lo;
      s.took(ph, t, static_cast<double>(hi - lo) * cost[t]);
    }
  s.update(threads);
  return first;
}

void expect_cover(const WorkSplit& s, int threads, std::int64_t n) {
  for (int ph = 0; ph < WorkSplit::kPhases; ++ph) {
    std::int64_t next = 0;
    for (int t = 0; t < threads; ++t) {
      const auto [lo, hi] = s.range(ph, t, threads, n);
      EXPECT_EQ(lo, next) << "phase " << ph << " thread " << t;
      EXPECT_LE(lo, hi);
      next = hi;
    }
    EXPECT_EQ(next, n) << "phase " << ph;
  }
}

TEST(WorkSplit, EvenUntilLearntAndOneThreadTakesAll) {
  WorkSplit s;
  EXPECT_EQ(s.range(0, 0, 1, 17), (std::pair<std::int64_t, std::int64_t>{0, 17}));
  EXPECT_EQ(s.range(0, 0, 2, 10), (std::pair<std::int64_t, std::int64_t>{0, 5}));
  EXPECT_EQ(s.range(1, 1, 2, 10), (std::pair<std::int64_t, std::int64_t>{5, 10}));
  expect_cover(s, 3, 100);
}

TEST(WorkSplit, TheSlowerThreadGetsFewerItemsUntilTheTimesAgree) {
  WorkSplit s;
  const std::int64_t n = 10000;
  const std::vector<double> cost = {1.0, 1.25};  // thread 1 is 25 % slower per item
  std::int64_t first = 0;
  for (int i = 0; i < 200; ++i) {
    first = step(s, 2, n, cost);
    expect_cover(s, 2, n);
  }
  // Balanced: n0 * 1.0 = (n - n0) * 1.25, n0 = n * 1.25 / 2.25.
  EXPECT_NEAR(static_cast<double>(first), n * 1.25 / 2.25, 2.0);
  EXPECT_NEAR(s.share(1, 0), 1.25 / 2.25, 1e-3);
}

TEST(WorkSplit, SharesKeepTheirFloorAndCoverWithManyThreads) {
  WorkSplit s;
  const std::vector<double> cost = {1.0, 1000.0, 1.0, 1.0};  // one thread nearly stalled
  for (int i = 0; i < 300; ++i) step(s, 4, 1003, cost);
  EXPECT_NEAR(s.share(0, 1), WorkSplit::kLeast / 4, 0.01);
  EXPECT_GE(s.share(0, 1), WorkSplit::kLeast / 4 * 0.99);
  expect_cover(s, 4, 1003);
  expect_cover(s, 4, 3);  // fewer items than threads
  expect_cover(s, 4, 0);
}

TEST(WorkSplit, ANewThreadCountStartsEven) {
  WorkSplit s;
  for (int i = 0; i < 100; ++i) step(s, 2, 1000, {1.0, 2.0});
  EXPECT_GT(s.share(0, 0), 0.6);
  step(s, 3, 1000, {1.0, 1.0, 1.0});  // first step of three threads: even
  EXPECT_DOUBLE_EQ(s.share(0, 0), 1.0 / 3);
  EXPECT_EQ(s.range(0, 1, 3, 999), (std::pair<std::int64_t, std::int64_t>{333, 666}));
}

TEST(WorkSplit, APhaseWithoutTimesKeepsItsShares) {
  WorkSplit s;
  step(s, 2, 1000, {1.0, 1.0});  // learns the count
  for (int i = 0; i < 5; ++i) step(s, 2, 1000, {1.0, 3.0});
  const double phase0 = s.share(0, 0), phase1 = s.share(1, 0);
  ASSERT_GT(phase1, 0.55);
  s.took(0, 0, 1.0);
  s.took(0, 1, 0.0);  // no items: nothing to learn from
  s.took(1, 0, 1.0);  // thread 1 still slower in phase 1
  s.took(1, 1, 2.0);
  s.update(2);
  EXPECT_DOUBLE_EQ(s.share(0, 0), phase0);
  EXPECT_GT(s.share(1, 0), phase1);
}

}  // namespace
}  // namespace bpm2d
