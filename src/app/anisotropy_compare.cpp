#include "app/anisotropy_compare.h"

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "app/output.h"
#include "app/plot.h"
#include "lab/format.h"
#include "lab/input_file.h"
#include "lab/measured_curve.h"

namespace bpm2d {

namespace {

/// The named columns of a CSV with a header (lab/measured_curve.h's reader: '#' lines and blank
/// lines skipped), as numbers. Throws InputError naming the file and line of a missing column or of
/// a cell that is not a finite number.
std::map<std::string, std::vector<double>> read_columns(const std::filesystem::path& file, const char* what,
                                                        const std::vector<std::string>& names) {
  const Table t = read_table(file, false, what);
  std::map<std::string, std::vector<double>> out;
  const std::string where = file.string() + ":";
  std::vector<std::size_t> column;
  for (const std::string& n : names) {
    const auto it = std::find(t.header.begin(), t.header.end(), n);
    if (it == t.header.end())
      throw InputError(where + std::to_string(t.header_line) + ": the header has no column '" + n + "'");
    column.push_back(static_cast<std::size_t>(it - t.header.begin()));
    out[n];  // a file without rows gives empty columns, refused by the comparison
  }
  for (std::size_t r = 0; r < t.rows.size(); ++r)
    for (std::size_t k = 0; k < names.size(); ++k) {
      const std::string cell = column[k] < t.rows[r].size() ? t.rows[r][column[k]] : std::string();
      double v = 0.0;
      if (!parse_number(cell, v) || !std::isfinite(v))
        throw InputError(where + std::to_string(t.lines[r]) + ": column '" + names[k] +
                         "' is not a number: " + in_quotes(cell));
      out[names[k]].push_back(v);
    }
  return out;
}

/// A study folder's peaks by angle (its summary.csv: x, peak_strength_MPa_mean and _std).
std::map<std::string, std::vector<double>> study_peaks(const std::filesystem::path& dir) {
  return read_columns(dir / "summary.csv", "study summary",
                      {"x", "peak_strength_MPa_mean", "peak_strength_MPa_std"});
}

void draw(const AnisotropyComparison& c, const std::map<std::string, std::vector<double>>& pred,
          const std::filesystem::path& out, const std::string& title) {
  std::ostringstream dat;
  for (const AnisotropyRow& r : c.rows) dat << r.angle << ' ' << r.measured << '\n';
  dat << "\n\n";
  for (std::size_t i = 0; i < pred.at("x").size(); ++i)
    dat << pred.at("x")[i] << ' ' << pred.at("peak_strength_MPa_mean")[i] << ' '
        << pred.at("peak_strength_MPa_std")[i] << '\n';
  const std::filesystem::path dat_path = out / "anisotropy.dat", png = out / "anisotropy.png";
  write_file_atomic(dat_path, dat.str());
  const JaegerParams& j = c.jaeger.params;
  std::ostringstream g;
  g << "set terminal pngcairo size 900,650 font 'DejaVu Sans,12' enhanced\n"
    << "set output " << gp_quote(png.string() + ".tmp.png") << "\n"
    << "set title " << gp_quote(title) << " noenhanced\n"
    << "set xlabel 'angle between the planes and the platens (deg)'\nset ylabel 'uniaxial strength (MPa)'\n"
    << "set grid\nset key below\nset xrange [-5:95]\nset samples 361\n"
    << "d2r = pi / 180\n"
    << "slide(b) = (b <= 0 || b >= 90) ? 1e9 : ((1 - " << j.friction
    << " / tan(b * d2r)) * sin(2 * b * d2r) > 0 ? 2 * " << j.cohesion << " / ((1 - " << j.friction
    << " / tan(b * d2r)) * sin(2 * b * d2r)) : 1e9)\n"
    << "jaeger(b) = slide(b) < " << j.intact << " ? slide(b) : " << j.intact << "\n"
    << "plot " << gp_quote(dat_path)
    << " index 1 w yerrorlines pt 7 ps 1.3 lc rgb '#1f3b73' t 'predicted: mean +/- sd over seeds', \\\n"
    << "     " << gp_quote(dat_path) << " index 0 w p pt 5 ps 1.6 lc rgb '#c0392b' t 'measured', \\\n"
    << "     jaeger(x) w l lw 2 dt 2 lc rgb '#27ae60' t sprintf('Jaeger fitted to all measured angles (rms "
       "%.2f MPa)', "
    << c.jaeger.rms << ")\nset output\n";
  std::string why;
  if (!run_gnuplot(g.str(), png.string() + ".tmp.png", png, why))
    throw FigureFailed("bpm2d anisotropy: no anisotropy.png: " + why);
}

}  // namespace

std::string anisotropy_markdown(const AnisotropyComparison& c) {
  std::ostringstream t;
  t << "| angle (deg) | measured (MPa) | predicted (MPa) | error | Jaeger's fit (MPa) "
       "|\n|---|---|---|---|---|\n";
  for (const AnisotropyRow& r : c.rows) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "| %g%s | %.2f | %.2f +/- %.2f | %+.1f %% | %.2f |\n", r.angle,
                  r.calibrated ? " (calibrated)" : "", r.measured, r.predicted, r.predicted_sd,
                  100.0 * (r.predicted / r.measured - 1.0), r.jaeger);
    t << buf;
  }
  char buf[600];
  std::snprintf(
      buf, sizeof buf,
      "\nmean |error| at the angles not calibrated at: predicted %.1f %%, Jaeger's fit %.1f %%\n"
      "lowest strength: measured at %g deg, predicted at %g deg; min / max: measured %.3f, predicted %.3f\n"
      "Jaeger's fit: intact %.2f MPa, S_w %.2f MPa, phi_w %.1f deg, rms %.2f MPa\n",
      c.mean_abs_error_intermediate, c.jaeger_mean_abs_error_intermediate, c.measured_min_angle,
      c.predicted_min_angle, c.measured_min_over_max, c.predicted_min_over_max, c.jaeger.params.intact,
      c.jaeger.params.cohesion, std::atan(c.jaeger.params.friction) * 180.0 / 3.14159265358979323846,
      c.jaeger.rms);
  t << buf;
  return t.str();
}

AnisotropyComparison run_anisotropy(const AnisotropyOptions& opt) {
  std::vector<double> angle, measured;
  if (std::filesystem::is_directory(opt.measured)) {
    const auto m = study_peaks(opt.measured);
    angle = m.at("x");
    measured = m.at("peak_strength_MPa_mean");
  } else {
    const auto m = read_columns(opt.measured, "measured strengths", {"angle_deg", "ucs_MPa"});
    angle = m.at("angle_deg");
    measured = m.at("ucs_MPa");
  }
  const auto pred = study_peaks(opt.predicted);
  AnisotropyComparison c;
  try {
    c = compare_anisotropy(angle, measured, pred.at("x"), pred.at("peak_strength_MPa_mean"),
                           pred.at("peak_strength_MPa_std"), opt.calibrated);
  } catch (const std::invalid_argument& e) {
    throw InputError(opt.measured.string() + " against " + opt.predicted.string() + ": " + e.what());
  }
  const std::filesystem::path out =
      opt.out_dir.empty()
          ? std::filesystem::path("captures") / ("anisotropy_" + opt.predicted.filename().string())
          : opt.out_dir;
  std::filesystem::create_directories(out);
  std::ostringstream csv;
  csv << "angle_deg,measured_MPa,predicted_MPa,predicted_sd_MPa,jaeger_MPa,calibrated\n";
  nlohmann::json rows = nlohmann::json::array();
  for (const AnisotropyRow& r : c.rows) {
    csv << significant(r.angle, 6) << ',' << significant(r.measured, 6) << ',' << significant(r.predicted, 6)
        << ',' << significant(r.predicted_sd, 6) << ',' << significant(r.jaeger, 6) << ','
        << (r.calibrated ? 1 : 0) << '\n';
    rows.push_back({{"angle_deg", r.angle},
                    {"measured_MPa", r.measured},
                    {"predicted_MPa", r.predicted},
                    {"predicted_sd_MPa", r.predicted_sd},
                    {"jaeger_MPa", r.jaeger},
                    {"calibrated", r.calibrated}});
  }
  write_file_atomic(out / "anisotropy.csv", csv.str());
  const nlohmann::json j = {
      {"measured", opt.measured.string()},
      {"predicted", opt.predicted.string()},
      {"calibrated_angles_deg", opt.calibrated},
      {"rows", rows},
      {"mean_abs_error_intermediate_percent", c.mean_abs_error_intermediate},
      {"jaeger_mean_abs_error_intermediate_percent", c.jaeger_mean_abs_error_intermediate},
      {"measured_min_angle_deg", c.measured_min_angle},
      {"predicted_min_angle_deg", c.predicted_min_angle},
      {"measured_min_over_max", c.measured_min_over_max},
      {"predicted_min_over_max", c.predicted_min_over_max},
      {"jaeger",
       {{"intact_MPa", c.jaeger.params.intact},
        {"cohesion_MPa", c.jaeger.params.cohesion},
        {"friction", c.jaeger.params.friction},
        {"rms_MPa", c.jaeger.rms},
        {"definition",
         "Jaeger's single plane of weakness, uniaxial: min(intact, 2 S_w / ((1 - mu_w cot b) sin 2b)), least "
         "squares over every measured angle (lab/anisotropy.h)"}}}};
  write_file_atomic(out / "anisotropy.json", j.dump(2) + "\n");
  draw(c, pred, out, "strength against the planes' angle: " + opt.predicted.filename().string());
  return c;
}

CLI::App* add_anisotropy(CLI::App& app, AnisotropyOptions& opt) {
  auto* cmd = app.add_subcommand(
      "anisotropy",
      "Predicted strength against the planes' angle (a study's folder) beside measured strengths, with "
      "Jaeger's single plane of weakness fitted to the measured angles");
  cmd->add_option("--measured", opt.measured, "CSV with angle_deg and ucs_MPa columns, or a study's folder")
      ->required();
  cmd->add_option("--predicted", opt.predicted, "The prediction: a study's folder over joint.dip_deg")
      ->required();
  cmd->add_option("--calibrated", opt.calibrated, "The angles the model was calibrated at (default 0,90)")
      ->delimiter(',');
  cmd->add_option("--out", opt.out_dir, "Output folder (default: captures/anisotropy_<predicted folder>)");
  return cmd;
}

int anisotropy_command(const AnisotropyOptions& opt) {
  const AnisotropyComparison c = run_anisotropy(opt);
  std::fputs(anisotropy_markdown(c).c_str(), stdout);
  return 0;
}

}  // namespace bpm2d
