// bpm2d envelope: a scenario's biaxial test at several confinements over seeds (a study with the
// confining stress as its x), the peak sigma_1 of every run fitted by Mohr-Coulomb and Hoek-Brown
// (lab/envelope.h), written as envelope.csv, envelope.json and envelope.png beside the study's
// own CSVs and figures.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "scenario/scenario.h"

namespace bpm2d {

struct EnvelopeSpec {
  Scenario base;                     ///< any rectangle scenario; run as test.kind = "biaxial"
  std::vector<double> confinements;  ///< MPa, at least two distinct values
  int seeds = 3;
  std::uint64_t first_seed = 1;
  int jobs = 2;  ///< runs at a time, one thread each (at most the cores)
  bool resume = false;
};

/// The stop a confined run gets when its scenario sets none (test.stop_strain_over_peak = 0):
/// past 1.5 times its peak's strain and 5 % below the peak, its residual plateau; a confined
/// specimen may never soften to the uniaxial test's stop_fraction.
constexpr double kEnvelopeStopStrainOverPeak = 1.5;

/// Runs the envelope into `out` (default: captures/envelope_<scenario>) and returns the folder.
/// Throws ScenarioError for a disk, fewer than two confinements or a negative one.
std::filesystem::path run_envelope(const EnvelopeSpec& spec, const std::filesystem::path& out);

}  // namespace bpm2d
