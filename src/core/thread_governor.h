// Which thread count the step uses, chosen by timing it (SolverSettings::adapt_threads).
//
// Results never depend on the thread count (world.h: every sum runs in a fixed order), so the
// choice is free to follow speed alone. On an idle machine every core helps. Beside a competing
// process, a thread that waits for its core holds the others at each of the step's barriers, and
// two threads can be slower than one (README, Speed).
//
// So the governor runs on its choice and times every step of it; once a run has lasted its
// period it probes the other count (one thread, or the full count) for kProbeSeconds and at
// least kProbeMinSteps steps, and switches when the probe's mean step is faster than the run's by
// kMargin. A probe that keeps the choice doubles the period (from kPeriodSeconds up to
// kLongestPeriodSeconds); a switch sets it back, so a settled run seldom probes and a change of
// load is found within the longest period. The run's mean covers its whole period, so it holds
// every time slice a competing process took; the probe is judged against that long mean, never
// against another short probe (two probes of 40 steps each picked two threads beside a busy
// process often enough to cost more than either fixed count: README, Speed). Means, not medians:
// beside a competing process most two-thread steps are fast and a few lose a whole time slice,
// and those few decide. Only the parallel sweeps are timed (not the serial neighbour rebuild).
// The first run lasts as long as a probe, so a run started beside a busy process leaves two
// threads within a fifth of a second. A load that arrives later is seen sooner than the period:
// the run also times itself in windows as long as a probe, and a window whose mean step is
// kChange slower than the mean the choice was made on ends the run and probes at once. A probe
// that is kHopeless slower than the run's mean after its first kProbeMinSteps steps ends there,
// keeping the choice: on an idle machine a one-thread probe is about half as fast, and timing it
// for the whole kProbeSeconds cost genesis 4-9 % (README, Speed). Means are
// of time per unit of work (took's `work`: the step's particles and interactions), so a step
// that costs more because it does more, as in genesis while the packing's contacts form, is not
// taken for a load that arrives.
#pragma once

#include <cstdint>

namespace bpm2d {

class ThreadGovernor {
 public:
  static constexpr double kProbeSeconds = 0.1;            ///< timed on the other count per probe
  static constexpr double kFirstSeconds = kProbeSeconds;  ///< run before the first probe
  static constexpr double kPeriodSeconds = 1.0;           ///< run between probes after a switch
  static constexpr double kLongestPeriodSeconds = 8.0;    ///< ... doubled by each probe that keeps it
  static constexpr int kProbeMinSteps = 20;               ///< and at least this many steps
  static constexpr int kSettle = 2;         ///< untimed steps after a switch (threads waking up)
  static constexpr double kMargin = 0.05;   ///< a probe must beat the run's mean by this fraction
  static constexpr double kChange = 0.3;    ///< a run's window this much slower probes at once
  static constexpr double kHopeless = 0.4;  ///< a probe this much slower than the run ends early

  /// Thread count for the next step, given the most the settings allow.
  int next(int max_threads) {
    max_ = max_threads;
    const bool one = probing_ ? !single_ : single_;
    return one ? 1 : max_;
  }

  /// The wall time (s) of the step just taken with next()'s count, and its work (any measure
  /// proportional to the step's cost at a fixed load; positive).
  void took(double seconds, double work = 1.0) {
    if (++count_ <= kSettle) return;
    const double rate = seconds / work;
    sum_ += seconds;
    rate_sum_ += rate;
    ++n_;
    if (!probing_) {
      window_sum_ += seconds;
      window_rate_sum_ += rate;
      ++window_n_;
      if (window_sum_ >= kProbeSeconds && window_n_ >= kProbeMinSteps) {
        const double window_mean = window_rate_sum_ / window_n_;
        window_sum_ = 0.0;
        window_rate_sum_ = 0.0;
        window_n_ = 0;
        if (reference_ > 0.0 && window_mean > (1.0 + kChange) * reference_) {
          run_mean_ = window_mean;  // the run as it is now, not as it was
          changed_ = true;
          start(true);
          return;
        }
      }
      if (sum_ >= (probes_ == 0 ? kFirstSeconds : period_)) {
        run_mean_ = rate_sum_ / n_;
        start(true);
      }
      return;
    }
    if (n_ < kProbeMinSteps) return;
    const double probe_mean = rate_sum_ / n_;
    if (sum_ >= kProbeSeconds || probe_mean > (1.0 + kHopeless) * run_mean_) {
      if (probe_mean < (1.0 - kMargin) * run_mean_) {
        single_ = !single_;
        reference_ = probe_mean;
        period_ = kPeriodSeconds;
      } else {
        reference_ = run_mean_;
        const double longer = changed_ || probes_ == 0 ? kPeriodSeconds : 2.0 * period_;
        period_ = longer < kLongestPeriodSeconds ? longer : kLongestPeriodSeconds;
      }
      changed_ = false;
      ++probes_;
      start(false);
    }
  }

  /// The count the last probe chose (the full count before the first probe).
  int chosen() const { return single_ ? 1 : max_; }
  int probes() const { return probes_; }

 private:
  void start(bool probe) {
    probing_ = probe;
    count_ = 0;
    n_ = 0;
    sum_ = 0.0;
    rate_sum_ = 0.0;
    window_n_ = 0;
    window_sum_ = 0.0;
    window_rate_sum_ = 0.0;
  }

  bool probing_ = false;  ///< timing the other count
  bool single_ = false;   ///< the run's count is one thread
  int max_ = 1;
  int probes_ = 0;
  int count_ = 0;                   ///< steps since the phase began
  int n_ = 0;                       ///< timed steps of the phase
  double sum_ = 0.0;                ///< s, their total
  double rate_sum_ = 0.0;           ///< s per unit of work, summed over them
  double run_mean_ = 0.0;           ///< s per unit of work of the last run
  double period_ = kPeriodSeconds;  ///< s, the run's length before the next probe
  double reference_ = 0.0;          ///< s per unit of work the current choice was made on (0: none yet)
  bool changed_ = false;            ///< this probe was started by a slower window
  int window_n_ = 0;                ///< timed steps of the run's current window
  double window_sum_ = 0.0;         ///< s, their total
  double window_rate_sum_ = 0.0;    ///< s per unit of work, summed over them
};

}  // namespace bpm2d
