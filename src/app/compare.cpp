#include "app/compare.h"

#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/output.h"
#include "app/plot.h"
#include "app/run.h"
#include "app/study.h"

namespace bpm2d {

namespace {
std::string error_title(const LoopReport& r) {
  char buf[128];
  std::snprintf(buf, sizeof buf, ": error %.1f %%, peak error %+.1f %%", r.error_before_pct,
                r.peak_error_pct);
  return buf;
}
}  // namespace

LoopReport run_compare(const CompareOptions& opt) {
  const MeasuredCurve measured = read_shared_dataset(opt.data);  // throws "file:line: ..."
  const std::filesystem::path cwd_ref = std::filesystem::current_path() / "x";
  const Scenario s = load_base_scenario(cwd_ref, opt.scenario.empty() ? "biotite_ucs" : opt.scenario);
  const std::filesystem::path out =
      opt.out_dir.empty() ? std::filesystem::path("captures") / ("compare_" + opt.data.stem().string())
                          : opt.out_dir;
  check_output_folder(out);  // before the run, not after it
  World world;
  const PlatenTestResult sim = run_experiment(world, s).test;
  const LoopReport rep = loop_report(measured, sim.series);

  nlohmann::json j;
  j["data"] = opt.data.string();
  j["scenario"] = s.name;
  j["columns_read"] = rep.columns;
  j["notes"] = rep.notes;
  j["error_before"] = rep.error_before_pct;
  j["peak_error_before"] = rep.peak_error_pct;
  j["axial_rms_pct"] = rep.error.axial_rms_pct;
  j["lateral_rms_pct"] = rep.error.lateral_rms_pct;
  j["levels_skipped"] = rep.error.levels_skipped;
  j["residual_region"] = rep.residual_region;
  j["residual_component"] = rep.residual_component;
  j["residual_signature"] = rep.residual_signature;
  j["measured_regions_MPa"] = {{"closure_end", rep.regions.closure_stress / 1e6},
                               {"crack_initiation", rep.regions.crack_initiation_stress / 1e6},
                               {"crack_damage", rep.regions.crack_damage_stress / 1e6},
                               {"peak", rep.regions.peak_stress / 1e6}};
  nlohmann::json ranking = nlohmann::json::array();
  for (const auto& c : rep.ranking)
    ranking.push_back({{"effect", c.effect}, {"score", c.score}, {"reason", c.reason}});
  j["candidates"] = ranking;
  j["effect_added"] = "none (compare adds no effect; see issue #5)";
  write_file_atomic(out / "residual-report.json", j.dump(2) + "\n");

  // Figure: measured and simulated axial and lateral strain against stress, and the residuals.
  std::ostringstream md, sd, rd;
  for (std::size_t i = 0; i < measured.axial_strain.size(); ++i)
    md << measured.axial_strain[i] * 100 << ' '
       << (measured.has_lateral ? measured.lateral_strain[i] * 100 : 0.0) << ' '
       << measured.stress_Pa[i] / 1e6 << '\n';
  for (const Sample& x : sim.series)
    sd << x.axial_strain * 100 << ' ' << x.lateral_strain * 100 << ' ' << x.axial_stress / 1e6 << '\n';
  for (std::size_t i = 0; i < rep.error.levels.size(); ++i)
    rd << rep.error.levels[i] / 1e6 << ' ' << rep.error.axial_residual[i] * 100 << ' '
       << rep.error.lateral_residual[i] * 100 << '\n';
  const auto mfile = out / "measured.dat", sfile = out / "simulated.dat", rfile = out / "residual.dat";
  write_file_atomic(mfile, md.str());
  write_file_atomic(sfile, sd.str());
  write_file_atomic(rfile, rd.str());
  const std::filesystem::path png = out / "residual.png";
  std::ostringstream g;
  g << "set terminal pngcairo size 1400,600 font 'DejaVu Sans,12'\nset output "
    << gp_quote(png.string() + ".tmp.png") << "\n"
    << "set multiplot layout 1,2 title \"" << opt.data.filename().string() << " against " << s.name
    << error_title(rep) << "\" noenhanced\nset grid\nset key left top\n"
    << "set xlabel 'strain (%)'\nset ylabel 'axial stress (MPa)'\n"
    << "plot " << gp_quote(mfile) << " u 1:3 w l lw 2 lc rgb '#000000' t 'measured axial', "
    << (measured.has_lateral ? gp_quote(mfile) + " u 2:3 w l lw 2 lc rgb '#1f77b4' t 'measured lateral', "
                             : "")
    << "" << gp_quote(sfile) << " u 1:3 w l lw 2 dt 2 lc rgb '#d62728' t 'simulated axial', "
    << "" << gp_quote(sfile) << " u 2:3 w l lw 2 dt 2 lc rgb '#ff7f0e' t 'simulated lateral'\n"
    << "set xlabel 'axial stress (MPa)'\nset ylabel 'simulated - measured strain (%)'\n"
    << "plot " << gp_quote(rfile) << " u 1:2 w lp lw 2 pt 7 lc rgb '#d62728' t 'axial residual'"
    << (measured.has_lateral
            ? ", " + gp_quote(rfile) + " u 1:3 w lp lw 2 pt 7 lc rgb '#ff7f0e' t 'lateral residual'"
            : "")
    << "\nunset multiplot\nset output\n";
  std::string why;
  if (!run_gnuplot(g.str(), png.string() + ".tmp.png", png, why))
    std::fprintf(stderr, "bpm2d: warning: no figure: %s\n", why.c_str());
  for (const auto& f : {mfile, sfile, rfile}) std::filesystem::remove(f);
  return rep;
}

}  // namespace bpm2d
