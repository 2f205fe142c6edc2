// Measured laboratory stress-strain curves: the readers and the loading branch (issue #5).
//
// Sign convention everywhere (the same as Sample): compression positive, lateral expansion
// negative, strains as fractions, stress in Pa.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "lab/metrics.h"

namespace bpm2d {

/// The text of a delimited file (comma, or tab when the header has no comma): the header (the first
/// line that is neither blank nor a '#' comment) and the data rows with their line numbers. Cells
/// are trimmed; a double-quoted cell may hold the delimiter. The readers of measured curves and of
/// bpm2d's own series.csv and cracks.csv share it.
struct Table {
  std::string source;
  std::vector<std::string> header;  ///< as written (trimmed)
  int header_line = 0;
  std::vector<std::vector<std::string>> rows;
  std::vector<int> lines;
};

/// Throws InputError (lab/input_file.h; a std::runtime_error) "FILE:LINE: ..." for an unreadable file, no
/// header, or (when rows_required) no data rows; `what` names the kind of file in read_input_file's
/// refusals.
Table read_table(const std::filesystem::path& path, bool rows_required = true,
                 std::string_view what = "measured curve");

/// A whole cell as a number (a leading '+' allowed); false when any of it is not.
bool parse_number(const std::string& cell, double& v);

/// A measured (or simulated, see from_samples) axial test, row by row in the order of the file.
struct MeasuredCurve {
  std::vector<double> axial_strain;    ///< fraction, compression positive
  std::vector<double> lateral_strain;  ///< fraction, expansion negative (zeros when !has_lateral)
  std::vector<double> stress_Pa;       ///< axial stress, Pa
  std::vector<int> line;               ///< source line of each row (1-based); 0 when synthetic
  bool has_lateral = false;
  std::string source;                ///< file name, or a label
  std::vector<std::string> columns;  ///< what was read, e.g. "axial_strain_pct (percent, x 0.01)"
  std::vector<std::string> notes;    ///< everything said about the reading and conditioning

  std::size_t size() const { return stress_Pa.size(); }
  /// Index of the maximum stress (the first one if several).
  std::size_t peak_index() const;
  /// Cylinder-form volumetric strain of lab data: axial + 2 lateral (SOURCES.md, paper eq. 5).
  double volumetric(std::size_t i) const { return axial_strain[i] + 2.0 * lateral_strain[i]; }
};

/// The loop's input format (issue #5). A header row names the columns; lines starting with '#'
/// (after blanks) and blank lines are skipped. Comma-separated (tab if the header has no comma);
/// double quotes may enclose a cell. Column names are case-insensitive:
///   axial_strain[_pct|_percent|_microstrain]    required (no suffix: a fraction)
///   lateral_strain[_pct|_percent|_microstrain]  optional (without it, has_lateral = false)
///   axial_stress_{MPa|Pa|kPa|GPa}               required (a unit suffix is required)
/// Other columns are ignored (and named in notes). Throws InputError("FILE:LINE: ...") for
/// an unreadable or empty file, a missing or duplicated column, an unknown unit suffix, a short
/// row, a non-numeric or non-finite cell, fewer than 5 data rows, and a row where the axial strain
/// goes backwards while the stress rises (see check_monotonic).
MeasuredCurve read_measured_csv(const std::filesystem::path& path);

/// The three layouts in shared/data (SOURCES.md), recognised by their header, else the generic
/// reader above:
///  - mancos-shale/*_derived_SI.csv: axial_stress_MPa, axial_strain, radial_strain (lateral).
///  - ggg-granite/uniGGG57d.csv (English headers): axial_stress_MPa(sigV),
///  axial_strain_gauge(Defax),
///    radial_strain_gauge(Defrad); the gauges, not the displacement sensor. uniGGG57d.txt (French,
///    tab-separated: sigV(MPa), Defax, Defrad) likewise.
///  - ucl-uniaxial/*_reduced_stress_strain.csv: axial_stress_MPa, axial_strain(LVDT ...),
///    circumferential_strain(...) (lateral). The axial strain is an external LVDT that travels
///    before the platen touches, so zero_at_contact(0.01) is applied (and said in notes).
MeasuredCurve read_shared_dataset(const std::filesystem::path& path);

/// The axial strain must not go backwards while the stress rises. Anchors are placed each time the
/// stress has moved by 2 % of the largest |stress| from the previous anchor; over a run of rising
/// anchors the axial strain may not fall more than 2 % of the file's axial-strain range below the
/// largest value of that run. Unloading (stress falling) starts a new run, so unload-reload loops
/// and post-peak rows pass; noise below those sizes passes. Throws "SOURCE:LINE: ..." naming the
/// row.
void check_monotonic(const MeasuredCurve& c);
/// Throws InputError for what is no loading curve (no positive peak, fewer than 5 rows up to it,
/// no axial strain growth to it) and adds "warning: ..." notes for likely unit mistakes. Both
/// readers call it.
void check_loading_curve(MeasuredCurve& c);

/// The first-loading branch to the peak: the rows that set a new stress maximum (a strict record
/// of stress), from the first row up to the row of maximum stress. This is the envelope: an
/// unload-reload loop is dropped until the reloading passes the stress where the unloading began.
/// By construction the result's stress is strictly increasing, so strain can be interpolated at a
/// stress level. An unload-reload loop is counted when the stress drops by at least 5 % of the peak
/// below the running maximum and then exceeds it again; *note (when given) says how many loops, at
/// which stresses, how many rows were dropped, and what follows the maximum (post-peak failure or
/// unloading without failure). Idempotent.
MeasuredCurve loading_branch(const MeasuredCurve& c, std::string* note = nullptr);

/// The post-peak branch: the peak row, then the rows after it that set a new axial-strain maximum
/// (strictly increasing axial strain). Only the peak row when the curve ends at its maximum or
/// never falls 5 % below it at larger axial strain (no failure: it unloads, like GGG).
MeasuredCurve post_peak_branch(const MeasuredCurve& c);

/// True when the record goes on after its maximum stress without failing: it has no post-peak
/// branch, and the stress after the maximum falls 5 % below it (unloading, like GGG's cycle). The
/// maximum of such a record is a lower bound on the strength, not the strength.
bool unloaded_without_failure(const MeasuredCurve& c);

/// Removes platen travel before contact: the contact row is the last row before the peak whose
/// stress is at most fraction x peak; rows before it are dropped and its strains are subtracted
/// from all rows. A note gives the row and the strain removed. No change when no such row exists.
MeasuredCurve zero_at_contact(const MeasuredCurve& c, double fraction = 0.01);

/// A simulated series as a curve (has_lateral true, source "simulation").
MeasuredCurve from_samples(const std::vector<Sample>& s, const std::string& source = "simulation");

/// Linear interpolation of y at x on a strictly increasing x; clamps outside [x.front(), x.back()].
double interpolate(const std::vector<double>& x, const std::vector<double>& y, double at);

}  // namespace bpm2d
