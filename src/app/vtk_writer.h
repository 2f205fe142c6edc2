// VTK XML PolyData (.vtp) of one sample, for ParaView: particles as vertices (radius, velocity,
// clump, layer, fragment), bonds and pressing contacts as lines (force, state, kind) and cracks as
// lines across their broken bonds (mode, kind, step). ASCII, written directly (no VTK library):
// the format is a few tags and the files are read once by a viewer.
#pragma once

#include <filesystem>
#include <string>

#include "app/snapshot_builder.h"

namespace bpm2d {

/// The whole file as text. Points: the N particle centres, then two end points per crack. Cells,
/// in VTK's PolyData order: N vertices (one per particle), then the links, then the cracks, with
/// cell_type 0 / 1 / 2 telling them apart in the cell data.
std::string vtp_text(const VtkFrame& frame);

/// Writes vtp_text(frame) to `path` atomically (temporary name, then rename).
void write_vtp(const std::filesystem::path& path, const VtkFrame& frame);

}  // namespace bpm2d
