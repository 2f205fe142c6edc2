// How the step's parallel sweeps divide their items among the threads (World::step).
//
// Every result of a sweep is independent of which thread computed it (world.h), so the split is
// free to follow speed alone, like the thread count (thread_governor.h). Even halves leave one
// thread waiting at each barrier whenever the other is slower: on this project's 2-vCPU machine
// one vCPU runs the same sweep 8-14 % slower than the other, and in genesis the worker spun 19 %
// of its time (perf, README Speed). So each phase of the step (the interaction sweep up to its
// barrier, the body sweep up to the region's end) keeps one share per thread; every thread times
// its part of the phase, and after the step each share moves kGain of the way towards the share
// that would have made the times equal (a thread's items per second held fixed). Shares stay
// contiguous, in thread order, so each thread keeps nearly the same particles' data in its cache
// from step to step, and never fall below kLeast of an even share. A thread count other than the
// one the shares were learnt for starts again from even shares.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <utility>

namespace bpm2d {

/// Thread t's contiguous share [lo, hi) of n items split evenly among `threads`: adjacent threads
/// compute their common edge alike, so the shares cover [0, n) exactly.
inline std::pair<std::int64_t, std::int64_t> even_range(std::int64_t n, int t, int threads) {
  return {n * t / threads, n * (t + 1) / threads};
}

class WorkSplit {
 public:
  static constexpr int kMaxThreads = 64;  ///< more threads than this split evenly
  static constexpr int kPhases = 2;       ///< 0: interactions, 1: bodies
  static constexpr double kGain = 0.1;    ///< fraction of the way to the balanced share per step
  static constexpr double kLeast = 0.25;  ///< the least share, as a fraction of an even one

  /// Thread t's half-open range of n items in `phase` when `threads` threads run it.
  std::pair<std::int64_t, std::int64_t> range(int phase, int t, int threads, std::int64_t n) const {
    if (threads <= 1) return {0, n};
    if (threads != threads_ || threads > kMaxThreads) return even_range(n, t, threads);
    return {bound(edge(phase, t), n), t + 1 == threads ? n : bound(edge(phase, t + 1), n)};
  }

  /// Thread t took `seconds` for its part of `phase` in this step (called inside the region).
  void took(int phase, int t, double seconds) {
    if (t < kMaxThreads) times_[t].seconds[phase] = seconds;
  }

  /// After the step's region: move the shares towards balance. `threads` is the count that ran.
  void update(int threads) {
    if (threads <= 1 || threads > kMaxThreads) return;
    if (threads != threads_) {
      threads_ = threads;
      for (auto& s : share_) std::fill(s.begin(), s.begin() + threads, 1.0 / threads);
      return;
    }
    for (int ph = 0; ph < kPhases; ++ph) {
      std::array<double, kMaxThreads> rate{};
      double total = 0.0;
      bool timed = true;  // false for a phase with no items, or a thread that did not report
      for (int t = 0; t < threads; ++t) {
        const double sec = times_[t].seconds[ph];
        timed = timed && sec > 0.0;
        rate[t] = timed ? share_[ph][t] / sec : 0.0;
        total += rate[t];
      }
      if (!timed) continue;
      const double least = kLeast / threads;
      double sum = 0.0;
      for (int t = 0; t < threads; ++t) {
        const double balanced = rate[t] / total;
        double& s = share_[ph][t];
        s = std::max(s + kGain * (balanced - s), least);
        sum += s;
      }
      for (int t = 0; t < threads; ++t) share_[ph][t] /= sum;
    }
  }

  /// Thread t's share of `phase` (1 / threads until the shares are learnt).
  double share(int phase, int t) const { return threads_ > 1 ? share_[phase][t] : 1.0; }

 private:
  static std::int64_t bound(double edge, std::int64_t n) {
    return std::min(static_cast<std::int64_t>(edge * static_cast<double>(n)), n);
  }
  /// Where thread t's share starts: the shares before it, summed in thread order (so the two
  /// threads either side of an edge compute it alike).
  double edge(int phase, int t) const {
    double c = 0.0;
    for (int u = 0; u < t; ++u) c += share_[phase][u];
    return c;
  }

  struct alignas(64) Times {  ///< one cache line per thread: no false sharing while they write
    double seconds[kPhases] = {};
  };
  int threads_ = 0;
  std::array<std::array<double, kMaxThreads>, kPhases> share_{};
  std::array<Times, kMaxThreads> times_{};
};

}  // namespace bpm2d
