// The loop's figure (loop.png): measured, before and after as stress against axial and lateral
// strain and against volumetric strain, and the residuals (curve mode: at the metric's stress
// levels; targets mode: each target's relative error), drawn with gnuplot.
#pragma once

#include <filesystem>
#include <string>

#include "lab/loop_fit.h"

namespace bpm2d {

/// Writes out/loop.png (a warning on stderr when gnuplot cannot draw it). `added` false labels
/// `after` as a rejected fit.
void write_loop_figure(const LoopData& data, const LoopEval& before, const LoopEval& after, bool added,
                       const std::filesystem::path& out, const std::string& title);

}  // namespace bpm2d
