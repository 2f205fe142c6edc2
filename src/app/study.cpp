#include "app/study.h"

#include <omp.h>
#include <toml++/toml.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include "app/interrupt.h"
#include "app/output.h"
#include "app/plot.h"
#include "app/progress.h"
#include "app/run.h"
#include "lab/format.h"
#include "lab/summary_metrics.h"
#include "scenario/key_table.h"
#include "scenario/scenario_schema.h"

namespace bpm2d {

Scenario study_variant(const StudySpec& spec, const std::vector<std::pair<std::string, double>>& set,
                       std::uint64_t seed) {
  Scenario s = with_overrides(spec.base, set, spec.source + " (variant)");
  s.seed = seed;
  s.solver.threads = 1;  // runs go side by side, one thread each (results do not depend on it)
  return s;
}

namespace {

struct RunRow : StudyRun {
  nlohmann::json summary;
  /// keep_runs: up to the peak, (stress / peak, cracks / cracks at peak); and the points of crack
  /// initiation and crack damage on that curve, and the two-segment reading of crack damage.
  std::vector<std::array<double, 2>> curve;
  std::array<double, 2> ci{}, cd{}, cd2{};
};

/// The name of a study point in file names: "x<value>", or "s<series>_x<value>" when the study
/// has series; values as %g ("x0.05", "x1e+10").
std::string point_tag(const StudySpec& spec, const std::vector<double>& series, std::size_t si,
                      std::size_t xi) {
  const std::string x = "x" + significant(spec.x_values[xi], 6);  // printf's %g
  return spec.series_values.empty() ? x : "s" + significant(series[si], 6) + "_" + x;
}

/// A kept run's folder name under <out>/runs/: the point's tag and the seed.
std::string run_tag(const StudySpec& spec, const std::vector<double>& series, const RunRow& row) {
  return point_tag(spec, series, row.series, row.x) + "_seed" + std::to_string(row.seed);
}

/// The x axis label: x_label, else the first x key.
const std::string& x_label_of(const StudySpec& spec) {
  return spec.x_label.empty() ? spec.x_keys.front() : spec.x_label;
}

/// The pre-peak crack curve of a run, normalised by the peak, with its CI and CD points.
void fill_curve(RunRow& row, const PlatenTestResult& r) {
  const Metrics& m = r.metrics;
  if (m.peak_stress <= 0.0 || m.cracks_at_peak <= 0) return;
  const double nc = static_cast<double>(m.cracks_at_peak);
  auto point = [&](const Sample& s) {
    return std::array<double, 2>{s.axial_stress / m.peak_stress, static_cast<double>(s.cracks()) / nc};
  };
  const std::size_t stride = std::max<std::size_t>(1, m.peak_index / 600);
  for (std::size_t i = 0; i <= m.peak_index; ++i)
    if (i % stride == 0 || i == m.peak_index) row.curve.push_back(point(r.series[i]));
  row.ci = point(r.series[m.initiation_index]);
  row.cd = point(r.series[m.damage_index]);
  row.cd2 = point(r.series[m.damage_two_segment_index]);
}

/// keep_runs: each point's crack curves, one line per seed, CI and CD marked. Returns the number
/// of figures that could not be drawn (each with a warning).
int plot_crack_curves(const StudySpec& spec, const std::vector<RunRow>& rows,
                      const std::vector<double>& series, const std::filesystem::path& dir) {
  std::map<std::pair<std::size_t, std::size_t>, std::vector<const RunRow*>> groups;
  for (const auto& r : rows)
    if (!r.curve.empty()) groups[{r.series, r.x}].push_back(&r);
  int failed = 0;
  for (const auto& [key, g] : groups) {
    const std::string tag = point_tag(spec, series, key.first, key.second);
    const std::filesystem::path dat = dir / ("crack_curves_" + tag + ".dat");
    std::ostringstream d;
    for (const RunRow* r : g) {  // block 2k: the curve; block 2k+1: its CI, CD and two-segment CD
      d << "# seed " << r->seed << '\n';
      for (const auto& p : r->curve) d << p[0] << ' ' << p[1] << '\n';
      d << "\n\n"
        << r->ci[0] << ' ' << r->ci[1] << '\n'
        << r->cd[0] << ' ' << r->cd[1] << '\n'
        << r->cd2[0] << ' ' << r->cd2[1] << "\n\n\n";
    }
    write_file_atomic(dat, d.str());
    const std::filesystem::path png = dir / ("crack_curves_" + tag + ".png");
    std::ostringstream p;
    p << "set terminal pngcairo size 900,650 font 'DejaVu Sans,12'\n"
      << "set output " << gp_quote(png.string() + ".tmp.png") << "\n"
      << "set title \"" << spec.name << ", " << x_label_of(spec) << " = " << spec.x_values[key.second]
      << "\\ncracks before the peak, one line per seed\" noenhanced\n"
      << "set xlabel 'axial stress / peak'\nset ylabel 'cracks / cracks at peak'\nset grid\n"
      << "set key top left\nset xrange [0:1]\nset yrange [0:1]\n"
      << "plot for [k=0:" << g.size() - 1 << "] " << gp_quote(dat) << " index 2*k w l lw 1.5 lc k+1 notitle";
    // The markers, in the order of block 2k+1's rows: one plot per marker, its legend entry after.
    static const struct {
      int point_type;
      const char* title;
    } kMarkers[] = {{6, "crack initiation (2 % of the cracks at peak)"},
                    {7, "crack damage (start of the crack acceleration)"},
                    {2, "two-segment hinge (the earlier reading)"}};
    for (std::size_t i = 0; i < std::size(kMarkers); ++i)
      p << ", \\\n     for [k=0:" << g.size() - 1 << "] " << gp_quote(dat) << " index 2*k+1 every ::" << i
        << "::" << i << " w p pt " << kMarkers[i].point_type << " ps 1.5 lc k+1 notitle";
    for (const auto& mk : kMarkers)
      p << ", \\\n     NaN w p pt " << mk.point_type << " ps 1.5 lc 'black' t '" << mk.title << "'";
    p << "\nset output\n";
    std::string why;
    if (!run_gnuplot(p.str(), png.string() + ".tmp.png", png, why)) {
      std::fprintf(stderr, "bpm2d: warning: no crack-curve figure for %s: %s\n", tag.c_str(), why.c_str());
      ++failed;
    }
  }
  return failed;
}

/// keep_runs: each point's pre-peak cracks by kind and tenth of the peak, summed over its seeds
/// (crack_kinds_<point>.csv and .png). Returns the number of figures that could not be drawn.
int plot_crack_kinds(const StudySpec& spec, const std::vector<RunRow>& rows,
                     const std::vector<double>& series, const std::filesystem::path& out) {
  std::map<std::pair<std::size_t, std::size_t>, std::vector<const RunRow*>> groups;
  for (const auto& r : rows) groups[{r.series, r.x}].push_back(&r);
  int failed = 0;
  for (const auto& [key, g] : groups) {
    std::vector<CrackLog> logs;
    for (const RunRow* r : g)
      logs.push_back({out / "runs" / run_tag(spec, series, *r) / "cracks.csv",
                      r->summary.value("peak_strength_MPa", 0.0),
                      r->summary.value("peak_axial_strain", 0.0)});
    const std::string tag = point_tag(spec, series, key.first, key.second);
    std::ostringstream title;
    title << spec.name << ", " << x_label_of(spec) << " = " << spec.x_values[key.second];
    std::string why;
    if (!plot_crack_kinds(logs, out / "runs" / ("crack_kinds_" + tag + ".csv"),
                          out / "runs" / ("crack_kinds_" + tag + ".png"), title.str(), why)) {
      std::fprintf(stderr, "bpm2d: warning: no crack-kind figure for %s: %s\n", tag.c_str(), why.c_str());
      ++failed;
    }
  }
  return failed;
}

double metric_of(const nlohmann::json& j, const std::string& m) {
  const SummaryMetric* metric = find_summary_metric(m);
  return metric != nullptr ? metric->of(j) : std::nan("");
}

}  // namespace

double number_in_scenario(const Scenario& s, const std::string& key) {
  const std::optional<double> v = scenario_number(s, key);
  if (!v) throw ScenarioError("the base scenario has no number at '" + key + "'");
  return *v;
}

void run_parallel(std::size_t n, int jobs, const std::function<void(std::size_t)>& fn,
                  const std::function<void(std::size_t)>& on_done) {
  std::atomic<std::size_t> next{0}, done{0};
  std::mutex mu;
  std::string error;
  int signal = 0;
  auto worker = [&]() {
    for (;;) {
      const std::size_t i = next++;
      if (i >= n) return;
      try {
        fn(i);
      } catch (const Interrupted& e) {
        std::lock_guard<std::mutex> lock(mu);
        signal = e.signal;
        next = n;
        return;
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(mu);
        if (error.empty()) error = e.what();
        next = n;
        return;
      }
      const std::size_t d = ++done;
      if (on_done) {
        std::lock_guard<std::mutex> lock(mu);
        on_done(d);
      }
    }
  };
  std::vector<std::thread> pool;
  const std::size_t threads = std::min<std::size_t>(n, static_cast<std::size_t>(std::max(1, jobs)));
  for (std::size_t j = 0; j < threads; ++j) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  if (!error.empty()) throw std::runtime_error(error);
  if (signal != 0)
    throw Interrupted(signal, "after " + std::to_string(done.load()) + " of " + std::to_string(n) + " runs");
}

namespace {

/// Every run of a study, in the order runs.csv lists them.
std::vector<RunRow> study_rows(const StudySpec& spec) {
  std::vector<RunRow> rows;
  for (const StudyRun& r : study_runs(spec)) rows.push_back({r, {}, {}, {}, {}, {}});
  return rows;
}

void write_study_outputs(const StudySpec& spec, const std::vector<RunRow>& rows,
                         const std::vector<double>& series, const std::filesystem::path& out);

std::filesystem::path study_out(const StudySpec& spec, const std::filesystem::path& out_arg) {
  return out_arg.empty() ? std::filesystem::path("captures") / spec.name : out_arg;
}

}  // namespace

namespace {

/// A kept run (runs/<tag>/) read back into its row: the metrics from its summary.json, the crack
/// curves from its series.csv. Throws ScenarioError naming the missing or malformed file.
void read_kept_run(const StudySpec& spec, const std::filesystem::path& dir, RunRow& row) {
  std::ifstream js(dir / "summary.json");
  if (!js)
    throw ScenarioError("study " + spec.name + ": no kept run at '" + (dir / "summary.json").string() + "'");
  try {
    row.summary = nlohmann::json::parse(js);
  } catch (const std::exception& e) {
    throw ScenarioError((dir / "summary.json").string() + ": " + e.what());
  }
  PlatenTestResult r;
  r.series = read_series_csv(dir / "series.csv");
  r.metrics = analyze(r.series);
  // The markers go where the run put crack initiation and crack damage (summary.json): the
  // series read back from 9 digits can move the hinge fit by a sample or more.
  auto at_stress = [&](const char* key, std::size_t& index) {
    if (!row.summary.contains(key)) return;
    const double target = row.summary[key].get<double>() * 1e6;
    double best = std::numeric_limits<double>::max();
    for (std::size_t i = 0; i <= r.metrics.peak_index; ++i)
      if (std::fabs(r.series[i].axial_stress - target) < best) {
        best = std::fabs(r.series[i].axial_stress - target);
        index = i;
      }
  };
  at_stress("crack_initiation_MPa", r.metrics.initiation_index);
  at_stress("crack_damage_MPa", r.metrics.damage_index);
  at_stress("crack_damage_two_segment_MPa", r.metrics.damage_two_segment_index);
  fill_curve(row, r);
}

/// Whether runs/<tag>/ holds a finished run of exactly this scenario by this build, so that
/// `--resume` may take it instead of running it again.
bool kept_run_is_current(const std::filesystem::path& dir, const Scenario& s) {
  const auto text = [](const std::filesystem::path& f) {
    std::ifstream in(f, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    return in ? ss.str() : std::string();
  };
  if (!std::filesystem::exists(dir / "summary.json")) return false;
  const std::string id = build_id();
  if (id.empty() || text(dir / "build_id") != id + "\n") return false;
  if (text(dir / "scenario.toml") != scenario_to_toml(s)) return false;
  try {
    const nlohmann::json j = nlohmann::json::parse(text(dir / "summary.json"));
    return j.value("complete", true);
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace

std::filesystem::path run_study(const StudySpec& spec, const std::filesystem::path& out_arg, bool progress,
                                bool resume) {
  const std::filesystem::path out = study_out(spec, out_arg);
  check_output_folder(out);  // refused before the first run, not after the last
  const std::vector<double> series = study_series(spec);
  std::vector<RunRow> rows = study_rows(spec);

  ProgressLine line(progress && stderr_is_terminal());
  std::string error;
  std::atomic<std::size_t> reused{0};
  try {
    // Runs go side by side with one thread each: no more of them than cores (jobs x threads <=
    // cores), or each would wait on the others' time slices.
    run_parallel(
        rows.size(), std::min(spec.jobs, std::max(1, omp_get_num_procs())),
        [&](std::size_t i) {
          RunRow& row = rows[i];
          const Scenario s = study_variant(spec, study_overrides(spec, row), row.seed);
          const std::filesystem::path kept = out / "runs" / run_tag(spec, series, row);
          if (resume && spec.keep_runs && kept_run_is_current(kept, s)) {
            read_kept_run(spec, kept, row);
            ++reused;
            return;
          }
          // A signal stops the run where it is: a study keeps only finished runs.
          World world;
          const ExperimentResult done = run_experiment(
              world, s, [](std::string_view, double) { throw_if_interrupted("in a study run"); },
              [](const World&, const Sample&) {
                throw_if_interrupted("in a study run");
                return true;
              });
          const PlatenTestResult& r = done.test;
          row.summary = experiment_summary(world, s, done.genesis, r);
          if (spec.keep_runs) {
            write_run_files(kept, world, s, row.summary, r);
            write_file_atomic(kept / "build_id", build_id() + "\n");  // written last: the run is whole
            fill_curve(row, r);
          }
        },
        [&](std::size_t d) {
          line.update(spec.name + ": " + std::to_string(d) + " of " + std::to_string(rows.size()) + " runs");
        });
  } catch (const Interrupted& e) {
    line.finish();
    throw Interrupted(e.signal,
                      std::string("(study ") + spec.name + ", " + e.where +
                          (spec.keep_runs ? "): the finished runs are kept in " + (out / "runs").string() +
                                                "; run the study again with --resume to run only the rest"
                                          : "): this study keeps no runs (study.keep_runs = false), so "
                                            "a rerun starts over"));
  } catch (const std::exception& e) {
    error = e.what();
  }
  line.finish();
  if (!error.empty()) throw std::runtime_error("study " + spec.name + ": a run failed: " + error);
  if (reused > 0)
    std::printf("study %s: %zu of %zu runs taken from %s (--resume)\n", spec.name.c_str(), reused.load(),
                rows.size(), (out / "runs").string().c_str());
  write_study_outputs(spec, rows, series, out);
  return out;
}

std::filesystem::path replot_study(const StudySpec& spec, const std::filesystem::path& out_arg) {
  const std::filesystem::path out = study_out(spec, out_arg);
  if (!spec.keep_runs)
    throw ScenarioError(
        spec.source + ": --replot needs the kept runs: set 'study.keep_runs = true' and run the study once");
  const std::vector<double> series = study_series(spec);
  std::vector<RunRow> rows = study_rows(spec);
  for (RunRow& row : rows) {
    const std::filesystem::path dir = out / "runs" / run_tag(spec, series, row);
    read_kept_run(spec, dir, row);
  }
  write_study_outputs(spec, rows, series, out);
  return out;
}

namespace {

void write_study_outputs(const StudySpec& spec, const std::vector<RunRow>& rows,
                         const std::vector<double>& series, const std::filesystem::path& out) {
  int failed = 0;  // figures not drawn
  // runs.csv: every run; summary.csv: mean and (sample) standard deviation over seeds.
  std::ostringstream runs, sum;
  runs << "series,x,seed";
  sum << "series,x,runs";
  for (const auto& m : spec.metrics) {
    runs << ',' << m;
    sum << ',' << m << "_mean," << m << "_std";
  }
  runs << '\n';
  sum << '\n';
  for (const auto& r : rows) {
    runs << series[r.series] << ',' << spec.x_values[r.x] << ',' << r.seed;
    for (const auto& m : spec.metrics) runs << ',' << metric_of(r.summary, m);
    runs << '\n';
  }
  const std::vector<StudyRun> runs_of(rows.begin(), rows.end());
  const std::vector<StudyPointStats> stats = study_statistics(
      spec, runs_of,
      [&](std::size_t i, std::size_t m) { return metric_of(rows[i].summary, spec.metrics[m]); });
  std::ostringstream dat;  // for the figures: one block per series
  for (const StudyPointStats& p : stats) {
    sum << series[p.series] << ',' << spec.x_values[p.x] << ',' << p.runs;
    dat << spec.x_values[p.x];
    for (std::size_t m = 0; m < spec.metrics.size(); ++m) {
      sum << ',' << p.mean[m] << ',' << p.sd[m];
      dat << ' ' << p.mean[m] << ' ' << p.sd[m];
    }
    sum << '\n';
    dat << '\n';
    if (p.x + 1 == spec.x_values.size()) dat << "\n\n";
  }
  if (spec.keep_runs) {
    failed += plot_crack_curves(spec, rows, series, out / "runs");
    failed += plot_crack_kinds(spec, rows, series, out);
  }
  write_file_atomic(out / "runs.csv", runs.str());
  write_file_atomic(out / "summary.csv", sum.str());
  const std::filesystem::path datfile = out / "summary.dat";
  write_file_atomic(datfile, dat.str());
  for (std::size_t mi = 0; mi < spec.metrics.size(); ++mi) {
    const std::filesystem::path png = out / (spec.metrics[mi] + ".png");
    std::ostringstream g;
    g << "set terminal pngcairo size 900,600 font 'DejaVu Sans,12' enhanced\n"
      << "set output " << gp_quote(png.string() + ".tmp.png") << "\n"
      << "set title \"" << spec.name << ": " << spec.metrics[mi] << " (mean +/- std over " << spec.seeds
      << " seeds)\" noenhanced\n"
      << "set xlabel \"" << x_label_of(spec) << "\" noenhanced\n"
      << "set ylabel \"" << spec.metrics[mi] << "\" noenhanced\nset grid\nset key outside right\n"
      << "plot ";
    for (std::size_t si = 0; si < series.size(); ++si) {
      if (si) g << ", ";
      g << "" << gp_quote(datfile) << " index " << si << " u 1:" << 2 + 2 * mi << ":" << 3 + 2 * mi
        << " w yerrorlines lw 2 pt 7 t \"";
      if (spec.series_values.empty())
        g << "bpm2d";
      else
        g << (spec.series_label.empty() ? spec.series_keys.front() : spec.series_label) << " = "
          << series[si];
      g << "\" noenhanced";
    }
    g << "\nset output\n";
    std::string why;
    if (!run_gnuplot(g.str(), png.string() + ".tmp.png", png, why)) {
      std::fprintf(stderr, "bpm2d: warning: no figure for %s: %s\n", spec.metrics[mi].c_str(), why.c_str());
      ++failed;
    }
  }
  if (failed > 0)
    throw FigureFailed("study " + spec.name + ": " + std::to_string(failed) +
                       " figure(s) not drawn (warnings above); its CSVs are written in " + out.string());
}

}  // namespace

}  // namespace bpm2d
