// Which thread count the step uses, chosen by timing it (SolverSettings::adapt_threads).
//
// Results never depend on the thread count (world.h: every sum runs in a fixed order), so the
// choice is free to follow speed alone. On an idle machine every core helps. Beside a competing
// process, a thread that waits for its core holds the others at each of the step's barriers, and
// two threads can be slower than one (README, Speed). So, every `period` steps, the governor
// times a probe: `probe` steps on one thread, then `probe` steps on the full count, and keeps the
// one with the lower total time until the next probe. Only the parallel sweeps are timed (not the
// serial neighbour rebuild). The total, not the median: beside a competing process most
// two-thread steps are fast and a few lose a whole time slice, and those few decide. A probe of
// the slower choice costs at most probe / period of the run (2 %).
#pragma once

#include <cstdint>

namespace bpm2d {

class ThreadGovernor {
 public:
  static constexpr int kPeriod = 2000;  ///< steps between probes
  static constexpr int kFirst = 200;    ///< steps before the first probe
  static constexpr int kProbe = 40;     ///< timed steps per choice in a probe
  static constexpr int kSettle = 2;     ///< untimed steps after a switch (threads waking up)

  /// Thread count for the next step, given the most the settings allow.
  int next(int max_threads) {
    max_ = max_threads;
    switch (phase_) {
      case Phase::Run: return single_ ? 1 : max_;
      case Phase::ProbeOne: return 1;
      case Phase::ProbeMany: return max_;
    }
    return max_;
  }

  /// The wall time (s) of the step just taken with next()'s count.
  void took(double seconds) {
    ++count_;
    switch (phase_) {
      case Phase::Run:
        if (count_ >= (probes_ == 0 ? kFirst : kPeriod)) start(Phase::ProbeOne);
        return;
      case Phase::ProbeOne:
        if (count_ > kSettle) {
          one_ += seconds;
          ++n_;
        }
        if (n_ >= kProbe) start(Phase::ProbeMany);
        return;
      case Phase::ProbeMany:
        if (count_ > kSettle) {
          many_ += seconds;
          ++n_;
        }
        if (n_ >= kProbe) {
          single_ = !(many_ < one_);
          ++probes_;
          one_ = many_ = 0.0;
          start(Phase::Run);
        }
        return;
    }
  }

  /// The count the last probe chose (the full count before the first probe).
  int chosen() const { return single_ ? 1 : max_; }
  int probes() const { return probes_; }

 private:
  enum class Phase : std::uint8_t { Run, ProbeOne, ProbeMany };
  void start(Phase p) {
    phase_ = p;
    count_ = 0;
    n_ = 0;
  }

  Phase phase_ = Phase::Run;
  int count_ = 0;
  bool single_ = false;  ///< the last probe found one thread faster
  int max_ = 1;
  int probes_ = 0;
  double one_ = 0.0, many_ = 0.0;  ///< s, summed over a probe's timed steps
  int n_ = 0;                      ///< timed steps of the current probe
};

}  // namespace bpm2d
