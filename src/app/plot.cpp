#include "app/plot.h"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include "app/output.h"

namespace bpm2d {

bool run_gnuplot(const std::string& script, const std::filesystem::path& tmp_png,
                 const std::filesystem::path& png, std::string& why_not) {
  const std::filesystem::path script_path = tmp_png.string() + ".gp";
  write_file_atomic(script_path, script);
  const std::string cmd = "gnuplot '" + script_path.string() + "' 2>&1";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (!pipe) {
    why_not = "cannot start gnuplot";
    return false;
  }
  std::string log;
  char buf[256];
  while (std::fgets(buf, sizeof buf, pipe)) log += buf;
  const int rc = ::pclose(pipe);
  std::filesystem::remove(script_path);
  if (rc != 0 || !std::filesystem::exists(tmp_png)) {
    std::filesystem::remove(tmp_png);
    why_not = "gnuplot failed (is gnuplot-nox installed?): " + log.substr(0, 300);
    return false;
  }
  std::filesystem::rename(tmp_png, png);
  return true;
}

bool plot_test_curves(const std::filesystem::path& png, const PlatenTestResult& r,
                      const std::string& title, std::string& why_not) {
  const std::filesystem::path tmp = png.string() + ".tmp.png";
  const std::filesystem::path data = png.string() + ".dat";
  {
    std::ostringstream d;
    for (const Sample& s : r.series)
      d << s.axial_strain * 100 << ' ' << s.lateral_strain * 100 << ' ' << s.volumetric_2d() * 100
        << ' ' << s.volumetric_eq5() * 100 << ' ' << s.axial_stress / 1e6 << ' ' << s.cracks() << ' '
        << s.cracks_tension << ' ' << s.cracks_shear << '\n';
    write_file_atomic(data, d.str());
  }
  const Metrics& m = r.metrics;
  std::ostringstream g;
  const bool ucs = r.kind == TestKind::Uniaxial;
  g << "set terminal pngcairo size 1600,640 font 'DejaVu Sans,12' enhanced\n"
    << "set output '" << tmp.string() << "'\n"
    << "set datafile separator ' '\n"
    << "set multiplot layout 1,2 title \"" << title << "\" noenhanced\n"
    << "set grid lc rgb '#dddddd'\n"
    << "set key top left\n";
  if (ucs) {
    g << "set xlabel 'strain (%)'\nset ylabel 'axial stress (MPa)'\n"
      << "set title sprintf('E = %.1f GPa, {/Symbol n} = %.3f, peak %.1f MPa', " << m.youngs_modulus / 1e9
      << ", " << m.poisson_ratio << ", " << m.peak_stress / 1e6 << ")\n"
      << "plot '" << data.string() << "' u 1:5 w l lw 2 lc rgb '#000000' t 'axial', "
      << "'' u 2:5 w l lw 2 lc rgb '#1f77b4' t 'lateral', "
      << "'' u 3:5 w l lw 2 lc rgb '#2ca02c' t 'volumetric (2D: axial + lateral)', "
      << "'' u 4:5 w l lw 1 dt 2 lc rgb '#2ca02c' t 'volumetric (eq. 5: axial + 2 lateral)'\n";
  } else {
    g << "set xlabel 'platen displacement / diameter (%)'\nset ylabel '2F/({/Symbol p}Dt) (MPa)'\n"
      << "set title sprintf('tensile strength %.2f MPa', " << r.tensile_strength / 1e6 << ")\n"
      << "plot '" << data.string() << "' u 1:5 w l lw 2 lc rgb '#000000' t 'indirect tensile stress'\n";
  }
  g << "set title sprintf('crack initiation %.1f MPa (%.0f %% of peak), crack damage %.1f MPa', "
    << m.crack_initiation / 1e6 << ", " << (m.peak_stress > 0 ? 100 * m.crack_initiation / m.peak_stress : 0)
    << ", " << m.crack_damage / 1e6 << ")\n"
    << "set xlabel 'axial strain (%)'\nset ylabel 'axial stress (MPa)'\nset y2label 'cracks'\n"
    << "set y2tics\nset ytics nomirror\nset key top left\n"
    << "plot '" << data.string() << "' u 1:5 w l lw 2 lc rgb '#000000' t 'axial stress', "
    << "'' u 1:6 axes x1y2 w l lw 2 lc rgb '#d62728' t 'cracks (all)', "
    << "'' u 1:7 axes x1y2 w l lw 1 lc rgb '#ff7f0e' t 'tension', "
    << "'' u 1:8 axes x1y2 w l lw 1 lc rgb '#9467bd' t 'shear'\n"
    << "unset multiplot\nset output\n";
  const bool ok = run_gnuplot(g.str(), tmp, png, why_not);
  std::filesystem::remove(data);
  return ok;
}

}  // namespace bpm2d
