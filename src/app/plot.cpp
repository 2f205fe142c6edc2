#include "app/plot.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "app/output.h"
#include "app/subprocess.h"
#include "lab/format.h"
#include "lab/measured_curve.h"

namespace bpm2d {

namespace {

using KindCounts = std::array<std::array<long, 6>, 10>;  // [tenth][matrix t, s, interface t, s, joint t, s]

void add_crack_kinds(const CrackLog& log, KindCounts& counts) {
  const Table t = read_table(log.cracks_csv, false);  // a run may have no cracks
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    const auto& f = t.rows[r];
    int kind = -1;
    double strain = 0.0, stress = 0.0;
    if (f.size() == 13 && (f[9] == "tension" || f[9] == "shear") && parse_number(f[2], strain) &&
        parse_number(f[3], stress))
      kind = f[10] == "matrix" ? 0 : f[10] == "clump_interface" ? 1 : f[10] == "joint" ? 2 : -1;
    if (kind < 0)
      throw std::runtime_error(
          log.cracks_csv.string() + ":" + std::to_string(t.lines[r]) +
          ": expected a crack row (13 columns, type tension|shear, kind matrix|clump_interface|joint)");
    // A crack is before the peak when a sample up to the peak's counts it; the file's strains have
    // 9 digits.
    if (strain > log.peak_strain * (1.0 + 1e-8)) continue;
    const int tenth = std::clamp(static_cast<int>(std::floor(10.0 * stress / log.peak_MPa)), 0, 9);
    ++counts[static_cast<std::size_t>(tenth)][static_cast<std::size_t>(2 * kind + (f[9] == "shear"))];
  }
}

}  // namespace

bool plot_crack_kinds(const std::vector<CrackLog>& logs, const std::filesystem::path& csv,
                      const std::filesystem::path& png, const std::string& title, std::string& why_not) {
  KindCounts counts{};
  for (const CrackLog& log : logs) add_crack_kinds(log, counts);
  static const char* kColumns[6] = {"matrix_tension",  "matrix_shear",  "interface_tension",
                                    "interface_shear", "joint_tension", "joint_shear"};
  const std::string runs = logs.size() == 1 ? "1 run" : std::to_string(logs.size()) + " runs summed";
  std::ostringstream c;
  c << "# cracks before the peak by kind, per tenth of the peak stress, " << runs << "\n"
    << "stress_from_over_peak,stress_to_over_peak";
  for (const char* col : kColumns) c << ',' << col;
  c << ",total\n";
  for (std::size_t t = 0; t < 10; ++t) {
    long total = 0;
    c << 0.1 * static_cast<double>(t) << ',' << 0.1 * static_cast<double>(t + 1);
    for (long n : counts[t]) {
      c << ',' << n;
      total += n;
    }
    c << ',' << total << '\n';
  }
  write_file_atomic(csv, c.str());
  std::ostringstream p;
  p << "set terminal pngcairo size 900,600 font 'DejaVu Sans,12'\n"
    << "set output " << gp_quote(png.string() + ".tmp.png") << "\n"
    << "set title \"" << title << "\\ncracks before the peak by kind, " << runs << "\" noenhanced\n"
    << "set datafile separator ','\nset style data histograms\nset style histogram rowstacked\n"
    << "set style fill solid 0.85 border -1\nset boxwidth 0.8\nset key top left\nset grid ytics\n"
    << "set xlabel 'axial stress / peak (tenths)'\nset ylabel 'cracks'\n"
    << "plot " << gp_quote(csv)
    << " every ::1 u 3:xtic(sprintf('%.1f-%.1f', $1, $2)) t 'matrix tension' lc rgb '#4daf4a', "
    << "'' every ::1 u 4 t 'matrix shear' lc rgb '#a6d96a', "
    << "'' every ::1 u 5 t 'quartz-mica tension' lc rgb '#e41a1c', "
    << "'' every ::1 u 6 t 'quartz-mica shear' lc rgb '#fb9a99', "
    << "'' every ::1 u 7 t 'joint tension' lc rgb '#377eb8', "
    << "'' every ::1 u 8 t 'joint shear' lc rgb '#a6cee3'\n"
    << "set output\n";
  return run_gnuplot(p.str(), png.string() + ".tmp.png", png, why_not);
}

std::string gp_quote(const std::filesystem::path& path) {
  std::string text = path.string();
  // gnuplot reads a file name starting with '<' or '|' as a command to run: make it a path.
  if (!text.empty() && (text.front() == '<' || text.front() == '|')) text = "./" + text;
  std::string out = "'";
  for (char c : text) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
      throw std::invalid_argument("cannot draw a figure at a path with a control character: " + text);
    out += c;
    if (c == '\'') out += '\'';
  }
  return out + "'";
}

bool run_gnuplot(const std::string& script, const std::filesystem::path& tmp_png,
                 const std::filesystem::path& png, std::string& why_not) {
  // Our scripts never use gnuplot's command substitution (backquotes) or its `system` function:
  // text that does came from a name or label in a scenario, and is refused rather than run.
  bool calls_system = false;
  for (std::size_t at = script.find("system"); at != std::string::npos; at = script.find("system", at + 1)) {
    std::size_t k = at + 6;
    while (k < script.size() && (script[k] == ' ' || script[k] == '\t')) ++k;
    calls_system = calls_system || (k < script.size() && script[k] == '(');
  }
  if (script.find('`') != std::string::npos || calls_system) {
    why_not = "refused to draw: a name or label holds a backquote or 'system', which gnuplot would run";
    return false;
  }
  const std::filesystem::path script_path = tmp_png.string() + ".gp";
  write_file_atomic(script_path, script);
  // gnuplot runs without a shell: its argument vector is {"gnuplot", script}, so no character of a
  // path can become a command. Its output and errors come back for the message.
  const ProcessResult run = run_program({"gnuplot", script_path.string()});
  std::filesystem::remove(script_path);
  if (!run.started || run.exit_status != 0 || !std::filesystem::exists(tmp_png)) {
    std::filesystem::remove(tmp_png);
    why_not = !run.started ? "cannot start gnuplot (is gnuplot-nox installed?)"
                           : "gnuplot failed: " + run.output.substr(0, 300);
    return false;
  }
  std::filesystem::rename(tmp_png, png);
  return true;
}

bool plot_test_curves(const std::filesystem::path& png, const PlatenTestResult& r, const std::string& title,
                      std::string& why_not) {
  const std::filesystem::path tmp = png.string() + ".tmp.png";
  const std::filesystem::path data = png.string() + ".dat";
  {
    std::ostringstream d;
    for (const Sample& s : r.series)
      d << s.axial_strain * 100 << ' ' << s.lateral_strain * 100 << ' ' << s.volumetric_2d() * 100 << ' '
        << s.volumetric_eq5() * 100 << ' ' << s.axial_stress / 1e6 << ' ' << s.cracks() << ' '
        << s.cracks_tension << ' ' << s.cracks_shear << '\n';
    write_file_atomic(data, d.str());
  }
  const Metrics& m = r.metrics;
  std::ostringstream g;
  const bool compression = r.kind != TestKind::Brazilian;  // biaxial: its deviatoric stress
  const std::string stress_label =
      r.kind == TestKind::Biaxial ? "{/Symbol s}_1 - {/Symbol s}_3 (MPa)" : "axial stress (MPa)";
  g << "set terminal pngcairo size 1600,640 font 'DejaVu Sans,12' enhanced\n"
    << "set output " << gp_quote(tmp) << "\n"
    << "set datafile separator ' '\n"
    << "set multiplot layout 1,2 title \"" << title << "\" noenhanced\n"
    << "set grid lc rgb '#dddddd'\n"
    << "set key top left\n";
  if (compression) {
    g << "set xlabel 'strain (%)'\nset ylabel '" << stress_label << "'\n"
      << "set title sprintf('"
      << (r.kind == TestKind::Biaxial ? "{/Symbol s}_3 = " + significant(r.confining_stress / 1e6) + " MPa, "
                                      : "")
      << "E = %.1f GPa, {/Symbol n} = %.3f, peak %.1f MPa', " << m.youngs_modulus / 1e9 << ", "
      << m.poisson_ratio << ", " << m.peak_stress / 1e6 << ")\n"
      << "plot " << gp_quote(data) << " u 1:5 w l lw 2 lc rgb '#000000' t 'axial', "
      << "'' u 2:5 w l lw 2 lc rgb '#1f77b4' t 'lateral', "
      << "'' u 3:5 w l lw 2 lc rgb '#2ca02c' t 'volumetric (2D: axial + lateral)', "
      << "'' u 4:5 w l lw 1 dt 2 lc rgb '#2ca02c' t 'volumetric (eq. 5: axial + 2 lateral)'\n";
  } else {
    g << "set xlabel 'platen displacement / diameter (%)'\nset ylabel '2F/({/Symbol p}Dt) (MPa)'\n"
      << "set title sprintf('tensile strength %.2f MPa', " << r.tensile_strength / 1e6 << ")\n"
      << "plot " << gp_quote(data) << " u 1:5 w l lw 2 lc rgb '#000000' t 'indirect tensile stress'\n";
  }
  g << "set title sprintf('crack initiation %.1f MPa (%.0f %% of peak), crack damage %.1f MPa (%.0f %%;"
    << " two-segment hinge %.0f %%)', " << m.crack_initiation / 1e6 << ", "
    << 100 * m.over_peak(m.crack_initiation) << ", " << m.crack_damage / 1e6 << ", "
    << 100 * m.over_peak(m.crack_damage) << ", " << 100 * m.over_peak(m.crack_damage_two_segment) << ")\n"
    << "set xlabel 'axial strain (%)'\nset ylabel '" << stress_label << "'\nset y2label 'cracks'\n"
    << "set y2tics\nset ytics nomirror\nset key top left\n"
    << "plot " << gp_quote(data) << " u 1:5 w l lw 2 lc rgb '#000000' t 'axial stress', "
    << "'' u 1:6 axes x1y2 w l lw 2 lc rgb '#d62728' t 'cracks (all)', "
    << "'' u 1:7 axes x1y2 w l lw 1 lc rgb '#ff7f0e' t 'tension', "
    << "'' u 1:8 axes x1y2 w l lw 1 lc rgb '#9467bd' t 'shear'\n"
    << "unset multiplot\nset output\n";
  const bool ok = run_gnuplot(g.str(), tmp, png, why_not);
  std::filesystem::remove(data);
  return ok;
}

}  // namespace bpm2d
