// `bpm2d bench`: ns per particle-step and per contact-step of the UCS specimens on 1 and 2 threads.
// A benchmark prints; it never asserts a time.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace bpm2d {

struct BenchOptions {
  std::vector<double> rmin_mm = {0.45, 0.25};  ///< the 3,700- and 12,000-particle specimens
  std::int64_t steps = 4000;                   ///< timed loading steps per thread count
  std::vector<int> threads = {1, 2};
};

/// Runs the benchmark and prints a table to stdout. Returns 0.
int run_bench(const BenchOptions& opt);

}  // namespace bpm2d
