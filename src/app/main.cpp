// bpm2d: a 2D bonded-particle model of rock. Subcommands: run, live, bench, render-bench, study,
// calibrate, compare, loop, analyze, keys, scenarios, resume.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "app/anisotropy_compare.h"
#include "app/bench.h"
#include "app/calibrate.h"
#include "app/compare.h"
#include "app/envelope.h"
#include "app/esys_export.h"
#include "app/interrupt.h"
#include "app/loop.h"
#include "app/output.h"
#include "app/plot.h"
#include "app/render_bench.h"
#include "app/run.h"
#include "app/study.h"
#include "core/bytes.h"
#include "lab/input_file.h"
#include "lab/summary_metrics.h"
#include "scenario/scenario_schema.h"
#include "scenario/timeline_schema.h"

namespace {

using namespace bpm2d;

void print_report(const RunReport& r) {
  const Metrics& m = r.test.metrics;
  std::printf("particles %zu, bonds %zu, floaters %zu (genesis %.1f s)\n", r.genesis.particles,
              r.genesis.bonds, r.genesis.floaters, r.genesis_seconds);
  std::printf("test: %lld steps of %.3g s, stopped at %s (%.1f s)\n", static_cast<long long>(r.test.steps),
              r.test.dt, r.test.stop_reason.c_str(), r.test_seconds);
  if (r.test.kind == TestKind::Brazilian) {
    std::printf("tensile strength %.2f MPa\n", r.test.tensile_strength / 1e6);
    const BrazilianSplit& sp = r.test.split;
    std::printf(
        "failure: %s (%lld cracks after the peak, %.0f %% within D/6 of the loaded diameter; by third %lld / "
        "%lld / %lld)\n",
        sp.through_centre ? "split through the centre" : "no split through the centre",
        static_cast<long long>(sp.cracks), 100.0 * sp.band_fraction, static_cast<long long>(sp.band_bottom),
        static_cast<long long>(sp.band_centre), static_cast<long long>(sp.band_top));
  } else {
    std::printf("E %.2f GPa, Poisson's ratio %.3f, peak %.2f MPa at axial strain %.4f %%\n",
                m.youngs_modulus / 1e9, m.poisson_ratio, m.peak_stress / 1e6, 100 * m.peak_strain);
  }
  std::printf(
      "crack initiation %.2f MPa (%.1f %% of peak), crack damage %.2f MPa (%.1f %%; two-segment "
      "hinge %.1f %%), volumetric reversal %.2f MPa\n",
      m.crack_initiation / 1e6, 100 * m.over_peak(m.crack_initiation), m.crack_damage / 1e6,
      100 * m.over_peak(m.crack_damage), 100 * m.over_peak(m.crack_damage_two_segment),
      m.crack_damage_volumetric_2d / 1e6);
  std::printf("cracks: %lld tension, %lld shear\n", static_cast<long long>(m.cracks_tension),
              static_cast<long long>(m.cracks_shear));
  if (!r.captures.empty()) {
    std::size_t png = 0, vtp = 0;
    for (const std::string& f : r.captures) {
      png += f.ends_with(".png") ? 1 : 0;
      vtp += f.ends_with(".vtp") ? 1 : 0;
    }
    std::printf("captures: %zu PNG, %zu VTK", png, vtp);
    for (const auto& [file, frames] : r.video_frames) std::printf(", %s (%d frames)", file.c_str(), frames);
    std::printf(" (render thread busy %.1f s%s)\n", r.render_seconds,
                r.passes == 2 ? ", two passes for the retrospective triggers" : "");
  }
  std::printf("outputs in %s\n", r.out_dir.string().c_str());
}

/// A number that must not be negative, or must be positive: CLI11's own checks name the range up
/// to the largest double (1.8e308 written out) where a user needs one line.
double parsed_number(const std::string& v, bool& ok) {
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  ok = end != v.c_str() && *end == '\0';
  return x;
}
const CLI::Validator kNotNegative(
    [](std::string& v) {
      bool ok = false;
      const double x = parsed_number(v, ok);
      return ok && x < 0.0 ? "must not be negative, got " + v : std::string();
    },
    "NUMBER >= 0", "not negative");
const CLI::Validator kPositive(
    [](std::string& v) {
      bool ok = false;
      const double x = parsed_number(v, ok);
      return ok && !(x > 0.0) ? "must be positive, got " + v : std::string();
    },
    "NUMBER > 0", "positive");

/// The options of `bpm2d run`, `live` and `resume` (they share most).
struct RunArgs {
  std::string scenario, out_dir, resume_dir;
  int threads = -1;
  long long seed = -1;
  bool quiet = false, no_figures = false, no_captures = false, no_checkpoints = false;
  double checkpoint_every = RunOptions{}.checkpoint_every_s;
  std::vector<std::string> assignments;
};

enum class RunMode { Run, Live, Resume };

/// The options `run` and `live` share: the scenario, the output folder, threads and seed.
void add_scenario_options(CLI::App* cmd, RunArgs& a) {
  cmd->add_option("scenario", a.scenario,
                  "Scenario file, or a built-in name (default: danba_calibrated_sample1_ucs)");
  cmd->add_option("--out", a.out_dir, "Output folder (default: captures/<scenario name>)");
  cmd->add_option("--threads", a.threads, "OpenMP threads (default: the scenario's, 0 = all cores)")
      ->check(kNotNegative);
  cmd->add_option("--seed", a.seed, "Override the scenario's seed")->check(kNotNegative);
}

CLI::App* add_run(CLI::App& app, RunArgs& a) {
  auto* run =
      app.add_subcommand("run", "Run a scenario: genesis, the laboratory test, its measurements and outputs");
  add_scenario_options(run, a);
  run->add_option("--set", a.assignments,
                  "Set a scenario key, KEY=VALUE (repeatable; `bpm2d keys` lists them)");
  run->add_flag("--quiet", a.quiet, "No progress line");
  run->add_flag("--no-figures", a.no_figures, "Skip the PNG figure");
  run->add_flag("--no-captures", a.no_captures,
                "Skip the timeline's captures, videos and VTK files (its loading control still applies)");
  run->add_option("--checkpoint-every", a.checkpoint_every,
                  "Seconds of wall time between checkpoints (OUT/checkpoint.bpm2d; 0: at every sample; "
                  "one is also written when the test begins, past the peak and on Ctrl-C)")
      ->check(kNotNegative);
  run->add_flag("--no-checkpoints", a.no_checkpoints, "Write no checkpoint (`bpm2d resume` cannot go on)");
  return run;
}

CLI::App* add_resume(CLI::App& app, RunArgs& a) {
  auto* resume = app.add_subcommand(
      "resume", "Go on with an interrupted or killed run from the checkpoint in its output folder");
  resume->add_option("dir", a.resume_dir, "The run's output folder (holding checkpoint.bpm2d)")->required();
  resume
      ->add_option("--threads", a.threads,
                   "OpenMP threads (default: the scenario's; results do not depend on it)")
      ->check(kNotNegative);
  resume->add_option("--checkpoint-every", a.checkpoint_every, "Seconds of wall time between checkpoints")
      ->check(kNotNegative);
  resume->add_flag("--quiet", a.quiet, "No progress line");
  resume->add_flag("--no-figures", a.no_figures, "Skip the PNG figure");
  resume->add_flag("--no-captures", a.no_captures, "Skip the timeline's captures and videos from here on");
  resume->footer(
      "series.csv, cracks.csv and summary.json come out bit for bit as from a run never stopped; "
      "a video open at the checkpoint goes on in FILE.from-step-N.mp4.");
  return resume;
}

CLI::App* add_live(CLI::App& app, RunArgs& a) {
  auto* live = app.add_subcommand(
      "live", "Run a scenario while commands on stdin steer it; DIR/live.png shows the latest frame");
  add_scenario_options(live, a);
  live->footer(
      "Commands, one per line, applied at the next sample: pause, resume, step N, layer NAME on|off,\n"
      "capture FILE.png, vtk FILE.vtp, video_start FILE.mp4, video_stop [FILE], set_velocity V,\n"
      "print TEXT, click BUTTON, quit. End of input: the run goes on to its end.");
  return live;
}

int run_command(const RunArgs& a, RunMode mode) {
  RunOptions opt;
  opt.out_dir = a.out_dir;
  opt.progress = !a.quiet;
  opt.figures = !a.no_figures;
  opt.captures = !a.no_captures;
  opt.live = mode == RunMode::Live;
  opt.checkpoints = !a.no_checkpoints;
  opt.checkpoint_every_s = a.checkpoint_every;
  RunReport r;
  if (mode == RunMode::Resume) {
    install_interrupt_handlers();
    std::printf("bpm2d resume %s\n", a.resume_dir.c_str());
    std::fflush(stdout);
    r = resume_run(a.resume_dir, opt, a.threads);
    std::printf("resumed at test step %lld\n", static_cast<long long>(r.resumed_from_step));
  } else {
    Scenario s = with_assignments(resolve_scenario(a.scenario), a.assignments);
    if (a.threads >= 0) s.solver.threads = a.threads;
    if (a.seed >= 0) s.seed = static_cast<std::uint64_t>(a.seed);
    check_timeline_for_mode(s, opt.live);  // refused before anything runs or is written
    install_interrupt_handlers();          // Ctrl-C keeps the test so far (interrupt.h)
    std::printf("bpm2d %s %s (%s)\n", opt.live ? "live" : "run", s.name.c_str(), s.source.c_str());
    std::fflush(stdout);
    r = run_scenario(s, opt);
  }
  print_report(r);
  if (!r.failure.empty()) {
    std::fprintf(stderr,
                 "bpm2d: error: %s\nthe test up to its last good sample is in %s (summary.json "
                 "\"complete\": false)\n",
                 r.failure.c_str(), r.out_dir.string().c_str());
    return kTestFailed;
  }
  if (r.interrupt_signal != 0) {
    std::fprintf(stderr,
                 "bpm2d: interrupted by %s: the test so far is in %s (summary.json \"complete\": "
                 "false, PARTIAL says where it stopped).\n%s",
                 signal_name(r.interrupt_signal).c_str(), r.out_dir.string().c_str(), r.resume_hint.c_str());
    return interrupted_exit_status(r.interrupt_signal);
  }
  if (!r.figure_note.empty()) {
    // The results are complete; a figure the user asked for is not, and a script must see it.
    std::fprintf(stderr,
                 "bpm2d: error: figure not drawn: %s (the results are written; --no-figures "
                 "skips the figures)\n",
                 r.figure_note.c_str());
    return kFigureFailed;
  }
  return 0;
}

struct BenchArgs {
  BenchOptions opt;
  bool no_load = false, no_limits = false, no_scaling = false;
  CLI::App* cmd = nullptr;
};

CLI::App* add_bench(CLI::App& app, BenchArgs& a) {
  auto* bench =
      app.add_subcommand("bench", "Benchmark: ns per particle-step on the DanBa and biotite UCS specimens");
  bench->add_option("--steps", a.opt.steps, "Timed steps per case")->check(kPositive);
  bench->add_option("--rmin-mm", a.opt.rmin_mm, "Biotite specimen Rmin values (mm)");
  bench->add_option("--threads", a.opt.threads, "Thread counts to time (default: 1 2)");
  bench->add_flag("--no-scaling", a.no_scaling, "Skip the scaling table (1,000 to 1,000,000 particles)");
  bench->add_flag("--no-load", a.no_load, "Skip the rows timed beside a competing busy process");
  bench->add_flag("--no-limits", a.no_limits, "Skip the memory-bandwidth and flop-rate comparison");
  bench->add_option("--scenario", a.opt.scenarios,
                    "Scenarios timed at their own size (default: danba_calibrated_sample1_ucs)");

  a.cmd = bench;
  return bench;
}

int bench_command(BenchArgs& a) {
  // Scenarios named alone: time only those.
  if (a.cmd->count("--scenario") > 0 && a.cmd->count("--rmin-mm") == 0) a.opt.rmin_mm.clear();
  a.opt.under_load = !a.no_load;
  a.opt.limits = !a.no_limits;
  a.opt.scaling = !a.no_scaling;
  return run_bench(a.opt);
}

CLI::App* add_render_bench(CLI::App& app, RenderBenchOptions& ropt) {
  auto* rbench = app.add_subcommand(
      "render-bench", "Benchmark: snapshot, render, PNG and video frame times on a real specimen");
  rbench->add_option("--rmin-mm", ropt.rmin_mm, "Specimen Rmin (mm); 0.25 gives about 12,000 particles")
      ->check(kPositive);
  rbench->add_option("--frames", ropt.frames, "Timed frames")->check(kPositive);
  rbench->add_option("--width", ropt.width, "Frame width (px)")->check(CLI::Range(16, 3840));
  rbench->add_option("--height", ropt.height, "Frame height (px)")->check(CLI::Range(16, 2160));
  return rbench;
}

struct StudyArgs {
  std::string file, out;
  int seeds = 0;
  bool resume = false, replot = false;
};

CLI::App* add_study(CLI::App& app, StudyArgs& a) {
  auto* study = app.add_subcommand(
      "study", "A parametric study over seeds (assets/studies/*.toml): CSV and PNG per metric");
  study->add_option("file", a.file, "Study file")->required();
  study->add_option("--out", a.out, "Output folder (default: captures/<study name>)");
  study->add_option("--seeds", a.seeds, "Override the number of seeds")->check(kPositive);
  study->add_flag("--resume", a.resume,
                  "Take each finished kept run (study.keep_runs) of the same scenario and build instead of "
                  "running it again: a stopped study goes on where it stopped");
  study->add_flag("--replot", a.replot,
                  "Run nothing: write the CSVs and figures again from the kept runs (keep_runs = true)");
  return study;
}

int study_command(const StudyArgs& a) {
  StudySpec spec = load_study(a.file);
  if (a.seeds > 0) spec.seeds = a.seeds;
  install_interrupt_handlers();  // Ctrl-C keeps the finished runs (study.h: resume)
  const auto dir = a.replot ? replot_study(spec, a.out) : run_study(spec, a.out, true, a.resume);
  std::printf("study %s: %zu runs%s, results in %s\n", spec.name.c_str(),
              spec.x_values.size() * std::max<std::size_t>(1, spec.series_values.size()) *
                  static_cast<std::size_t>(spec.seeds),
              a.replot ? " replotted" : "", dir.string().c_str());
  return 0;
}

struct EnvelopeArgs {
  std::string scenario, out;
  std::vector<double> confinement;
  int seeds = 3;
  long long first_seed = 1;
  int jobs = 2;
  bool resume = false;
  std::vector<std::string> assignments;
};

CLI::App* add_envelope(CLI::App& app, EnvelopeArgs& a) {
  auto* env =
      app.add_subcommand("envelope",
                         "Biaxial tests at several confinements over seeds: Mohr-Coulomb and Hoek-Brown "
                         "envelopes (CSV, JSON, PNG)");
  env->add_option("scenario", a.scenario, "Scenario file, or a built-in name (a rectangle)")->required();
  env->add_option("--confinement", a.confinement,
                  "Confining stresses in MPa, comma-separated (e.g. 0,2,5,10)")
      ->delimiter(',')
      ->required()
      ->check(kNotNegative);
  env->add_option("--seeds", a.seeds, "Seeds per confinement (default 3)")->check(kPositive);
  env->add_option("--first-seed", a.first_seed, "The first seed (default 1)")->check(kNotNegative);
  env->add_option("--jobs", a.jobs, "Runs side by side, one thread each (default 2, at most the cores)")
      ->check(kPositive);
  env->add_option("--out", a.out, "Output folder (default: captures/envelope_<scenario name>)");
  env->add_option("--set", a.assignments,
                  "Set a scenario key, KEY=VALUE (repeatable; `bpm2d keys` lists them)");
  env->add_flag("--resume", a.resume,
                "Take each finished kept run of the same scenario and build instead of running it again");
  return env;
}

int envelope_command(const EnvelopeArgs& a) {
  EnvelopeSpec e;
  e.base = with_assignments(resolve_scenario(a.scenario), a.assignments);
  e.confinements = a.confinement;
  e.seeds = a.seeds;
  e.first_seed = static_cast<std::uint64_t>(a.first_seed);
  e.jobs = a.jobs;
  e.resume = a.resume;
  install_interrupt_handlers();  // Ctrl-C keeps the finished runs (--resume goes on)
  const auto dir = run_envelope(e, a.out);
  std::printf("envelope %s: results in %s\n", e.base.name.c_str(), dir.string().c_str());
  return 0;
}

CLI::App* add_compare(CLI::App& app, CompareOptions& copt) {
  auto* compare = app.add_subcommand("compare",
                                     "Residual of a scenario against a measured curve: the loop's error "
                                     "metric, Martin regions, candidate effects");
  compare
      ->add_option(
          "--data", copt.data,
          "Measured curve (CSV: axial_strain, lateral_strain, axial_stress_MPa; or a ../shared/data file)")
      ->required();
  compare->add_option("--scenario", copt.scenario, "Scenario file or built-in name (default: biotite_ucs)");
  compare->add_option("--out", copt.out_dir, "Output folder (default: captures/compare_<data file stem>)");
  return compare;
}

int compare_command(const CompareOptions& copt) {
  const LoopReport r = run_compare(copt);
  for (const auto& c : r.columns) std::printf("read: %s\n", c.c_str());
  for (const auto& n : r.notes) std::printf("note: %s\n", n.c_str());
  std::printf("error %.2f %% (axial %.2f, lateral %.2f), peak error %+.2f %%\n", r.error_before_pct,
              r.error.axial_rms_pct, r.error.lateral_rms_pct, r.peak_error_pct);
  std::printf("measured regions: closure to %.2f MPa, crack initiation %.2f, crack damage %.2f, peak %.2f\n",
              r.regions.closure_stress / 1e6, r.regions.crack_initiation_stress / 1e6,
              r.regions.crack_damage_stress / 1e6, r.regions.peak_stress / 1e6);
  std::printf("residual: %s, %s: %s\n", r.residual_region.c_str(), r.residual_component.c_str(),
              r.residual_signature.c_str());
  for (const auto& c : r.ranking)
    std::printf("  %-28s %.2f  %s\n", c.effect.c_str(), c.score, c.reason.c_str());
  return 0;
}

struct LoopArgs {
  LoopOptions opt;
  std::string replot;
  bool no_calibrate = false;
};

CLI::App* add_loop(CLI::App& app, LoopArgs& a) {
  auto* loop = app.add_subcommand("loop",
                                  "Close the loop with measured data: calibrate, residual, the missing "
                                  "effect added and fitted, error before and after");
  auto* ldata = loop->add_option("--data", a.opt.data,
                                 "Measured curve (CSV: axial_strain, lateral_strain, axial_stress_MPa, unit "
                                 "suffixes allowed; or a ../shared/data file)");
  auto* ltargets = loop->add_option("--targets", a.opt.targets,
                                    "Key-value targets (TOML: peak_strength_MPa, crack_initiation_MPa, "
                                    "crack_damage_MPa, closure_strain_pct, ...)");
  ldata->excludes(ltargets);
  loop->add_option("--replot", a.replot,
                   "Draw DIR/loop.png again from a finished loop's report and curves, running nothing")
      ->excludes(ldata)
      ->excludes(ltargets);
  loop->add_option("--scenario", a.opt.scenario,
                   "Scenario file or built-in name (default: the targets file's, else biotite_ucs)");
  loop->add_option("--out", a.opt.out_dir, "Output folder (default: captures/loop_<input stem>)");
  loop->add_option("--seeds", a.opt.seeds, "Seeds per evaluation")->check(CLI::Range(1, 20));
  loop->add_option("--max-runs", a.opt.max_runs, "Run budget of the whole loop")->check(CLI::Range(4, 2000));
  loop->add_option("--fit-iterations", a.opt.fit_iterations, "Evaluations per candidate effect")
      ->check(CLI::Range(1, 50));
  loop->add_option("--width-mm", a.opt.width_mm, "Loop specimen width, mm (0: the scenario's)")
      ->check(kNotNegative);
  loop->add_option("--height-mm", a.opt.height_mm, "Loop specimen height, mm (0: the scenario's)")
      ->check(kNotNegative);
  loop->add_flag("--no-calibrate", a.no_calibrate, "Skip step 1 (start from the scenario as it is)");
  loop->add_flag(
      "--resume", a.opt.resume,
      "Take the runs a stopped loop kept in OUT/kept_runs instead of running them again: it goes on "
      "where it stopped and ends with the same report");
  return loop;
}

int loop_command(LoopArgs& a) {
  if (!a.replot.empty()) {
    replot_loop(a.replot);
    std::printf("loop: %s redrawn\n", (std::filesystem::path(a.replot) / "loop.png").string().c_str());
    return 0;
  }
  a.opt.calibrate = !a.no_calibrate;
  run_loop(a.opt);
  return 0;
}

CLI::App* add_analyze(CLI::App& app, std::vector<std::string>& analyze_paths) {
  auto* analyze_cmd = app.add_subcommand(
      "analyze",
      "Measure kept runs again with the current definitions: one CSV row per run folder or series.csv");
  analyze_cmd->add_option("runs", analyze_paths, "Run folders (with series.csv) or series.csv files")
      ->required();
  return analyze_cmd;
}

/// `bpm2d analyze`: the runs measured again, one CSV row each.
int analyze_command(const std::vector<std::string>& analyze_paths) {
  // Read every file before printing, so a malformed one leaves no half table.
  struct Row {
    Metrics m;
    double first_bend = 0.0, second_bend = 0.0, rise_z = 0.0;  // of the three-segment fit, if found
    CrackDamageSpread spread;
  };
  std::vector<Row> rows;
  for (const std::string& a : analyze_paths) {
    const std::filesystem::path p =
        std::filesystem::is_directory(a) ? std::filesystem::path(a) / "series.csv" : std::filesystem::path(a);
    const std::vector<Sample> s = read_series_csv(p);
    Row r;
    r.m = analyze(s);
    r.spread = crack_damage_spread(s, r.m);
    const ThreeSegmentFit& f = r.m.crack_fit;
    if (f.found) {
      r.first_bend = r.m.over_peak(s[f.first_hinge].axial_stress);
      r.second_bend = r.m.over_peak(s[f.second_hinge].axial_stress);
      r.rise_z = f.first_rise_z;
    }
    rows.push_back(r);
  }
  std::printf(
      "run,peak_strength_MPa,youngs_modulus_GPa,poisson_ratio,crack_initiation_over_peak,"
      "crack_damage_over_peak,crack_damage_two_segment_over_peak,crack_damage_volumetric_over_peak,"
      "first_bend_over_peak,second_bend_over_peak,first_bend_rise_z,"
      "crack_damage_estimator_low_over_peak,crack_damage_estimator_high_over_peak,"
      "four_segment_first_bend_over_peak,crack_count_dispersion,crack_damage_single_onset,"
      "crack_damage_onset_over_peak\n");
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Metrics& m = rows[i].m;
    const CrackDamageSpread& c = rows[i].spread;
    std::printf("%s,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.3g,%.6g,%.6g,%.6g,%.3g,%d,%.6g\n",
                analyze_paths[i].c_str(), m.peak_stress / 1e6, m.youngs_modulus / 1e9, m.poisson_ratio,
                m.over_peak(m.crack_initiation), m.over_peak(m.crack_damage),
                m.over_peak(m.crack_damage_two_segment), m.over_peak(m.crack_damage_volumetric_2d),
                rows[i].first_bend, rows[i].second_bend, rows[i].rise_z, m.over_peak(c.low),
                m.over_peak(c.high), m.over_peak(c.stress[2][0]), c.dispersion, c.single_onset ? 1 : 0,
                c.single_onset ? m.over_peak(c.onset_stress) : std::nan(""));
  }
  return 0;
}

int keys_command() {
  std::cout << scenario_keys_markdown() << timeline_keys_markdown() << study_keys_markdown()
            << calibration_keys_markdown() << targets_keys_markdown();
  return 0;
}

int metrics_command() {
  std::printf("| metric | unit | definition |\n|---|---|---|\n");
  for (const SummaryMetric& m : summary_metrics())
    std::printf("| `%.*s` | %.*s | %.*s |\n", static_cast<int>(m.name.size()), m.name.data(),
                static_cast<int>(m.unit.size()), m.unit.data(), static_cast<int>(m.what.size()),
                m.what.data());
  return 0;
}

int scenarios_command() {
  for (const auto& [name, text] : embedded_scenarios())
    std::printf("%.*s\n", static_cast<int>(name.size()), name.data());
  return 0;
}

/// Runs a command, mapping what it throws to the exit status and a message on stderr: 2 for bad
/// input, 5 (kTestFailed) for a specimen that blew up, 128 + the signal for an interrupt.
int guarded(const std::function<int()>& command) {
  try {
    return command();
  } catch (const Interrupted& e) {
    std::fprintf(stderr, "bpm2d: %s\n", e.what());
    return interrupted_exit_status(e.signal);
  } catch (const FigureFailed& e) {
    std::fprintf(stderr, "bpm2d: error: %s\n", e.what());
    return kFigureFailed;
  } catch (const ScenarioError& e) {
    std::fprintf(stderr, "bpm2d: error: %s\n", e.what());
    return 2;
  } catch (const CheckpointError& e) {
    std::fprintf(stderr, "bpm2d: error: %s\n", e.what());
    return 2;
  } catch (const InputError& e) {
    std::fprintf(stderr, "bpm2d: error: %s\n", e.what());
    return 2;
  } catch (const AssemblyBlewUp& e) {
    std::fprintf(stderr, "bpm2d: error: %s\n", e.what());  // in genesis (a test keeps its samples)
    return kTestFailed;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bpm2d: error: %s\n", e.what());
    return 1;
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "bpm2d: a 2D bonded-particle simulator of rock (Potyondy & Cundall 2004 in the line of PFC2D)"};
  app.require_subcommand(1);
  RunArgs run_args;
  BenchArgs bench_args;
  RenderBenchOptions render_bench_opt;
  StudyArgs study_args;
  CalibrateArgs calibrate_args;
  AnisotropyOptions anisotropy_opt;
  EnvelopeArgs envelope_args;
  CompareOptions compare_opt;
  LoopArgs loop_args;
  EsysArgs esys_args;
  std::vector<std::string> analyze_paths;
  // In the order `bpm2d --help` lists them.
  const std::vector<std::pair<CLI::App*, std::function<int()>>> commands = {
      {add_run(app, run_args), [&] { return run_command(run_args, RunMode::Run); }},
      {add_resume(app, run_args), [&] { return run_command(run_args, RunMode::Resume); }},
      {add_live(app, run_args), [&] { return run_command(run_args, RunMode::Live); }},
      {add_bench(app, bench_args), [&] { return bench_command(bench_args); }},
      {add_render_bench(app, render_bench_opt), [&] { return run_render_bench(render_bench_opt); }},
      {add_study(app, study_args), [&] { return study_command(study_args); }},
      {add_calibrate(app, calibrate_args), [&] { return calibrate_command(calibrate_args); }},
      {add_anisotropy(app, anisotropy_opt), [&] { return anisotropy_command(anisotropy_opt); }},
      {add_envelope(app, envelope_args), [&] { return envelope_command(envelope_args); }},
      {add_compare(app, compare_opt), [&] { return compare_command(compare_opt); }},
      {add_loop(app, loop_args), [&] { return loop_command(loop_args); }},
      {add_analyze(app, analyze_paths), [&] { return analyze_command(analyze_paths); }},
      {add_export(app, esys_args), [&] { return export_command(esys_args); }},
      {add_import_results(app, esys_args), [&] { return import_results_command(esys_args); }},
      {app.add_subcommand("keys", "Every key of scenario, study, calibration and targets files (Markdown)"),
       keys_command},
      {app.add_subcommand("scenarios", "List the built-in scenarios"), scenarios_command},
      {app.add_subcommand("metrics", "Print every metric a study can average (Markdown)"), metrics_command},
  };
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; every refused argument is bad input, exit status 2 as a bad
    // scenario's (CLI11's own codes run from 100 up).
    return app.exit(e) == 0 ? 0 : 2;
  }
  for (const auto& [cmd, command] : commands)
    if (*cmd) return guarded(command);
  return 0;
}
