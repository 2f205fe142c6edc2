// `bpm2d compare --data FILE [--scenario S]`: the first half of the loop with measured data
// (issue #5): run a scenario, then report the residual between its curve and a measured one with
// the loop's error metric, the measured curve's Martin regions, and the candidate effects ranked by
// how well their signature fits the residual. It adds no effect (that is the loop's second half).
#pragma once

#include <filesystem>
#include <string>

#include "lab/loop_analysis.h"

namespace bpm2d {

struct CompareOptions {
  std::filesystem::path data;     ///< measured curve (generic CSV or a ../shared/data layout)
  std::string scenario;           ///< file or built-in name; empty = biotite_ucs (plain assembly)
  std::filesystem::path out_dir;  ///< empty = captures/compare_<data stem>
};

/// Writes DIR/residual-report.json and DIR/residual.png; returns the report.
LoopReport run_compare(const CompareOptions& opt);

}  // namespace bpm2d
