// `bpm2d anisotropy --measured M --predicted DIR`: a prediction of strength against the planes'
// angle (a study over joint.dip_deg, its summary.csv) against measured strengths (a CSV of
// angle_deg and ucs_MPa, or another study's folder), with Jaeger's single plane of weakness fitted
// to the measured angles as the classical theory's best case (lab/anisotropy.h). Writes
// anisotropy.csv, anisotropy.json and anisotropy.png; returns the comparison.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "lab/anisotropy.h"

namespace CLI {
class App;
}

namespace bpm2d {

struct AnisotropyOptions {
  std::filesystem::path measured;   ///< CSV (angle_deg, ucs_MPa; '#' lines are comments) or a study folder
  std::filesystem::path predicted;  ///< a study folder over joint.dip_deg
  std::vector<double> calibrated = {0.0, 90.0};  ///< the angles the model was fitted at
  std::filesystem::path out_dir;                 ///< empty: captures/anisotropy_<predicted folder name>
};

AnisotropyComparison run_anisotropy(const AnisotropyOptions& opt);
CLI::App* add_anisotropy(CLI::App& app, AnisotropyOptions& opt);
int anisotropy_command(const AnisotropyOptions& opt);
/// The comparison as a Markdown table with its summary lines (what the command prints).
std::string anisotropy_markdown(const AnisotropyComparison& c);

}  // namespace bpm2d
