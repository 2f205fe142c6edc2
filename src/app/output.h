// Result files. Every file is written to a temporary name beside its target and renamed, so a
// reader never sees a half-written output and a failed run leaves the previous result intact.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/world.h"
#include "lab/platen_test.h"

namespace bpm2d {

/// Writes `content` to `path` atomically (temporary file + rename). Throws std::runtime_error.
void write_file_atomic(const std::filesystem::path& path, const std::string& content);

/// Refuses, before anything runs, an output folder that results could not be written into: a path
/// that is a file, one under /proc, /sys or /dev, one whose folder (or, if it does not exist yet,
/// nearest existing parent) is not a writable directory. Creates nothing. Throws InputError
/// (lab/input_file.h: `bpm2d` exits 2) naming the folder and the reason.
void check_output_folder(const std::filesystem::path& dir);

std::string series_csv(const PlatenTestResult& r);
/// Reads a series.csv back into samples (stress in Pa; the volumetric columns, which follow from
/// the others, are skipped). Throws std::runtime_error naming the file and line of a bad row.
std::vector<Sample> read_series_csv(const std::filesystem::path& path);
/// One row per broken bond. Step and time count from the test's start, as in series.csv, and each
/// crack carries the axial strain and stress of the first sample that counts it.
std::string cracks_csv(const World& w, const PlatenTestResult& r);

}  // namespace bpm2d
