// `bpm2d bench`: ns per particle-step and per contact-step of the UCS specimens on 1 and 2 threads.
// A benchmark prints; it never asserts a time.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace bpm2d {

struct BenchOptions {
  /// Built-in scenarios (or files) timed at their own particle size: by default the calibrated
  /// DanBa specimen (clumps, joint planes, 12,000 particles) and the plain biotite specimen.
  std::vector<std::string> scenarios = {"danba_calibrated_sample1_ucs"};
  std::vector<double> rmin_mm = {0.45, 0.25};  ///< the biotite specimen at these Rmin (3,700, 12,000)
  std::int64_t steps = 4000;                   ///< timed loading steps per thread count
  std::vector<int> threads = {1, 2};
  bool under_load = true;  ///< also time each thread count beside one competing busy process
  bool scaling = true;     ///< print the scaling table, ~1,000 to ~1,000,000 particles
  bool limits = true;      ///< print the counted traffic and work against measured machine rates
};

/// Runs the benchmark and prints a table to stdout. Returns 0.
int run_bench(const BenchOptions& opt);

}  // namespace bpm2d
