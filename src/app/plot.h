// Figures of a test's curves, drawn by gnuplot (Debian's gnuplot-nox) until the renderer draws its
// own plots: stress against axial, lateral and volumetric strain (the paper's Figs. 18-20) and
// stress with crack count against axial strain (Figs. 24-25).
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "lab/platen_test.h"

namespace bpm2d {

/// Writes a PNG atomically. Returns false (with a reason) when gnuplot is missing or fails; the run
/// itself does not fail for a figure.
bool plot_test_curves(const std::filesystem::path& png, const PlatenTestResult& r, const std::string& title,
                      std::string& why_not);

/// A run's crack log (its cracks.csv) with the peak it is measured against.
struct CrackLog {
  std::filesystem::path cracks_csv;
  double peak_MPa = 0.0;
  double peak_strain = 0.0;
};

/// The cracks before the peak (axial strain at most the peak's) by kind (matrix, quartz-mica,
/// joint) and mode, in tenths of the peak stress, summed over the logs: a CSV and a stacked-bar
/// PNG. Throws std::runtime_error naming the file and line of a malformed crack row; returns false
/// (with a reason) when only the figure failed.
bool plot_crack_kinds(const std::vector<CrackLog>& logs, const std::filesystem::path& csv,
                      const std::filesystem::path& png, const std::string& title, std::string& why_not);

/// A path as a gnuplot single-quoted string, quotes included ('' for each '): scripts name files
/// only through this, so a path is data in the script as it is in gnuplot's argument vector.
/// Throws std::invalid_argument for a path with a line break or other control character.
std::string gp_quote(const std::filesystem::path& path);

/// Figures a command asked for that could not be drawn, thrown once every result is written: the
/// command line exits with kFigureFailed, not 0, so a script sees the missing figures.
class FigureFailed : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
constexpr int kFigureFailed = 4;  ///< exit status

/// Runs gnuplot on a script (no shell); the script writes to `tmp_png`, renamed to `png` on success.
bool run_gnuplot(const std::string& script, const std::filesystem::path& tmp_png,
                 const std::filesystem::path& png, std::string& why_not);

}  // namespace bpm2d
