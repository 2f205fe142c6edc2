#include "app/loop_figure.h"

#include <cstdio>
#include <sstream>

#include "app/output.h"
#include "app/plot.h"
#include "lab/format.h"

namespace bpm2d {

namespace {

/// The four data files gnuplot reads (measured, before, after, residuals), in `out`.
struct FigureFiles {
  std::filesystem::path measured, before, after, residual;
};

FigureFiles write_figure_data(const LoopData& data, const LoopEval& before, const LoopEval& after,
                              const std::filesystem::path& out) {
  std::ostringstream md, bd, ad, rd;
  const auto curve_rows = [](std::ostringstream& o, const std::vector<Sample>& s) {
    for (const Sample& x : s)
      o << x.axial_strain * 100 << ' ' << x.lateral_strain * 100 << ' ' << x.volumetric_eq5() * 100 << ' '
        << x.axial_stress / 1e6 << '\n';
  };
  if (data.curve_mode)
    for (std::size_t i = 0; i < data.measured.size(); ++i)
      md << data.measured.axial_strain[i] * 100 << ' ' << data.measured.lateral_strain[i] * 100 << ' '
         << data.measured.volumetric(i) * 100 << ' ' << data.measured.stress_Pa[i] / 1e6 << '\n';
  curve_rows(bd, before.series.front());
  curve_rows(ad, after.series.front());
  const FigureFiles f{out / "loop_measured.dat", out / "loop_before.dat", out / "loop_after.dat",
                      out / "loop_residual.dat"};
  if (data.curve_mode) {
    const CurveError& eb = before.curve.front();
    const CurveError& ea = after.curve.front();
    for (std::size_t i = 0; i < eb.levels.size(); ++i) {
      // After: the same stress level if present (levels above a simulated peak are skipped).
      double aa = NAN, al = NAN;
      for (std::size_t j = 0; j < ea.levels.size(); ++j)
        if (std::fabs(ea.levels[j] - eb.levels[i]) < 1e-6 * eb.levels[i]) {
          aa = ea.axial_residual[j];
          al = ea.lateral_residual[j];
        }
      rd << eb.levels[i] / 1e6 << ' ' << eb.axial_residual[i] * 100 << ' ' << eb.lateral_residual[i] * 100
         << ' ' << (std::isfinite(aa) ? format_number("%.6g", aa * 100) : "NaN") << ' '
         << (std::isfinite(al) ? format_number("%.6g", al * 100) : "NaN") << '\n';
    }
  } else {
    int k = 0;
    for (std::size_t i = 0; i < before.target.front().terms.size(); ++i) {
      const auto& tb = before.target.front().terms[i];
      const auto& ta = after.target.front().terms[i];
      rd << k++ << " \"" << tb.key << "\" " << tb.relative_error_pct << ' ' << ta.relative_error_pct << '\n';
    }
  }
  write_file_atomic(f.measured, md.str().empty() ? "NaN NaN NaN NaN\n" : md.str());
  write_file_atomic(f.before, bd.str());
  write_file_atomic(f.after, ad.str());
  write_file_atomic(f.residual, rd.str());
  return f;
}

/// What the strain panels add for a measured curve: their ranges, and the measured curve's lines.
struct MeasuredLines {
  std::string axial, lateral, volumetric;
  std::string vol_range = "set xrange [*:*]\n";
};

// The strain axes span the measured loading branch (plus a quarter): the pre-peak fit is what the
// loop is about, and a simulated (or measured) post-peak that widens without bound would squash
// it. Curves beyond are clipped at the frame; without measured lateral strain the simulated
// loading branches set the lateral end.
MeasuredLines measured_lines(const LoopData& data, const LoopEval& before, const LoopEval& after,
                             const std::filesystem::path& mfile, std::ostringstream& g) {
  MeasuredLines m;
  std::string& vol_range = m.vol_range;
  std::string &meas_ax = m.axial, &meas_lat = m.lateral, &meas_vol = m.volumetric;
  double slo = 0, shi = 0, vlo = 0, vhi = 0;
  const auto span = [&](double a, double l, double v) {
    slo = std::min({slo, a, l});
    shi = std::max({shi, a, l});
    vlo = std::min(vlo, v);
    vhi = std::max(vhi, v);
  };
  const auto span_all = [&](const MeasuredCurve& c) {
    for (std::size_t i = 0; i < c.size(); ++i) span(c.axial_strain[i], c.lateral_strain[i], c.volumetric(i));
  };
  span_all(loading_branch(data.measured));
  if (!data.measured.has_lateral)
    for (const auto* e : {&before, &after}) span_all(loading_branch(from_samples(e->series.front())));
  const double ds = 0.25 * (shi - slo), dv = 0.25 * (vhi - vlo);
  if (ds > 0) g << "set xrange [" << (slo - ds) * 100 << ":" << (shi + ds) * 100 << "]\n";
  if (dv > 0)
    vol_range = "set xrange [" + format_number("%.6g", (vlo - dv) * 100) + ":" +
                format_number("%.6g", (vhi + dv) * 100) + "]\n";
  meas_ax = gp_quote(mfile) + " u 1:4 w l lw 3 lc rgb '#000000' t 'measured', ";
  meas_lat = data.measured.has_lateral ? gp_quote(mfile) + " u 2:4 w l lw 3 lc rgb '#000000' notitle, " : "";
  meas_vol =
      data.measured.has_lateral ? gp_quote(mfile) + " u 3:4 w l lw 3 lc rgb '#000000' t 'measured', " : "";
  return m;
}

/// Key values: the target stresses as horizontal lines, the closure strain as a vertical one.
void target_lines(const LoopData& data, const LoopEval& before, const LoopEval& after,
                  std::ostringstream& g) {
  const KeyTargets& t = data.targets;
  int idx = 1;
  for (const auto& [v, name] :
       std::vector<std::pair<double, std::string>>{{t.peak_stress, "peak"},
                                                   {t.crack_initiation_stress, "crack initiation"},
                                                   {t.crack_damage_stress, "crack damage"}})
    if (std::isfinite(v)) {
      g << "set arrow " << idx << " from graph 0, first " << v / 1e6 << " to graph 1, first " << v / 1e6
        << " nohead dt 3 lw 2 lc rgb '#555555'\nset label " << idx + 1 << " 'target " << name
        << "' at graph 0.02, first " << v / 1e6 << " offset 0,0.6\n";
      idx += 2;
    }
  double xmax = 0.0;
  for (const auto* e : {&before, &after})
    for (const Sample& x : e->series.front()) xmax = std::max(xmax, x.axial_strain);
  if (std::isfinite(t.closure_strain)) xmax = std::max(xmax, 1.15 * t.closure_strain);
  g << "set xrange [:" << xmax * 100 << "]\n";
  if (std::isfinite(t.closure_strain))
    g << "set arrow " << idx << " from first " << t.closure_strain * 100 << ", graph 0 to first "
      << t.closure_strain * 100 << ", graph 1 nohead dt 3 lw 2 lc rgb '#2ca02c'\nset label " << idx + 1
      << " 'target end of closure' at first " << t.closure_strain * 100 << ", graph 0.05 offset 0.5,0\n";
}

/// The lower panel: the residuals at the metric's stress levels, or each target's relative error.
void residual_panel(const LoopData& data, const std::filesystem::path& rfile, const std::string& after_name,
                    std::ostringstream& g) {
  if (data.curve_mode) {
    g << "set xrange [*:*]\nset title 'residual (simulated - measured) at the metric''s stress levels'\n"
      << "set xlabel 'axial stress (MPa)'\nset ylabel 'strain residual (%)'\n"
      << "plot " << gp_quote(rfile) << " u 1:2 w lp lw 2 pt 7 dt 2 lc rgb '#d62728' t 'axial before', "
      << gp_quote(rfile) << " u 1:4 w lp lw 2 pt 7 lc rgb '#1f77b4' t 'axial " << after_name << "'"
      << (data.measured.has_lateral
              ? ", " + gp_quote(rfile) + " u 1:3 w lp lw 2 pt 6 dt 2 lc rgb '#ff7f0e' t 'lateral before', " +
                    gp_quote(rfile) + " u 1:5 w lp lw 2 pt 6 lc rgb '#9467bd' t 'lateral " + after_name + "'"
              : "")
      << "\n";
  } else {
    g << "set title 'relative error of each target'\nset xlabel ''\nset ylabel 'simulated - target (%)'\n"
      << "set style data histograms\nset style histogram clustered gap 1\nset style fill solid 0.8 border "
         "-1\n"
      << "set xtics rotate by -20\nplot " << gp_quote(rfile)
      << " u 3:xtic(2) lc rgb '#d62728' t 'before', '' u 4 lc rgb '#1f77b4' t '" << after_name << "'\n";
  }
}

}  // namespace

void write_loop_figure(const LoopData& data, const LoopEval& before, const LoopEval& after, bool added,
                       const std::filesystem::path& out, const std::string& title) {
  const FigureFiles files = write_figure_data(data, before, after, out);
  const auto &mfile = files.measured, &bfile = files.before, &afile = files.after, &rfile = files.residual;
  const std::string after_name = added ? "after" : "after (rejected)";
  const std::filesystem::path png = out / "loop.png";
  std::ostringstream g;
  g << "set terminal pngcairo size 1500,1000 font 'DejaVu Sans,12'\nset output "
    << gp_quote(png.string() + ".tmp.png") << "\n"
    << "set termoption noenhanced\nset multiplot layout 2,2 title \"" << title
    << "\"\nset grid\nset key right bottom\n"
    << "set xlabel 'strain (%)'\nset ylabel 'axial stress (MPa)'\n"
    << "set title 'axial (right) and lateral (left) strain"
    << (data.curve_mode ? ", over the range of the measured loading branch" : "") << "'\n";
  MeasuredLines lines;
  if (data.curve_mode)
    lines = measured_lines(data, before, after, mfile, g);
  else
    target_lines(data, before, after, g);
  const std::string &meas_ax = lines.axial, &meas_lat = lines.lateral, &meas_vol = lines.volumetric;
  const std::string& vol_range = lines.vol_range;
  g << "plot " << meas_ax << meas_lat << "" << gp_quote(bfile)
    << " u 1:4 w l lw 2 dt 2 lc rgb '#d62728' t 'before', " << gp_quote(bfile)
    << " u 2:4 w l lw 2 dt 2 lc rgb '#d62728' notitle, " << gp_quote(afile)
    << " u 1:4 w l lw 2 lc rgb '#1f77b4' t '" << after_name << "', " << gp_quote(afile)
    << " u 2:4 w l lw 2 lc rgb '#1f77b4' notitle\nunset arrow\nunset label\n"
    << vol_range << "set title 'volumetric strain (axial + 2 lateral)'\nset xlabel 'volumetric strain (%)'\n"
    << "plot " << meas_vol << "" << gp_quote(bfile) << " u 3:4 w l lw 2 dt 2 lc rgb '#d62728' t 'before', "
    << gp_quote(afile) << " u 3:4 w l lw 2 lc rgb '#1f77b4' t '" << after_name << "'\n";
  residual_panel(data, rfile, after_name, g);
  g << "unset multiplot\nset output\n";
  std::string why;
  if (!run_gnuplot(g.str(), png.string() + ".tmp.png", png, why))
    std::fprintf(stderr, "bpm2d: warning: no figure: %s\n", why.c_str());
  for (const auto& f : {mfile, bfile, afile, rfile}) std::filesystem::remove(f);
}

}  // namespace bpm2d
