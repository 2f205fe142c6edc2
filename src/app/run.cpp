#include "app/run.h"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>

#include "app/capture.h"
#include "app/interrupt.h"
#include "app/live.h"
#include "app/model.h"
#include "app/output.h"
#include "app/plot.h"
#include "app/progress.h"
#include "app/scenario_schema.h"
#include "app/timeline_runner.h"

namespace bpm2d {

Scenario builtin_scenario(const std::string& name) {
  std::string names;
  for (const auto& [n, text] : embedded_scenarios()) {
    if (n == name) return load_scenario_string(std::string(text), "<builtin:" + name + ">");
    names += (names.empty() ? "" : ", ") + std::string(n);
  }
  throw ScenarioError("no built-in scenario '" + name + "' (built-in: " + names + ")");
}

Scenario resolve_scenario(const std::string& arg) {
  // With no scenario: the calibrated DanBa schist, sample 1 (the paper's own model).
  if (arg.empty()) return builtin_scenario("danba_calibrated_sample1_ucs");
  if (std::filesystem::exists(arg)) return load_scenario_file(arg);
  if (arg.find('/') == std::string::npos && arg.find(".toml") == std::string::npos)
    return builtin_scenario(arg);
  throw ScenarioError("cannot open scenario file '" + arg + "'");
}

GenesisReport build_specimen(World& world, const Scenario& s, const ProgressFn& progress) {
  GenesisReport rep = generate_specimen(world, s.genesis, pair_rules(s), s.step, s.wall, s.seed, progress);
  if (s.flaws.any()) {
    const FlawReport f = apply_flaws(world, s.flaws, s.seed);
    rep.open_flaws = f.open;
    rep.damaged_flaws = f.damaged;
    rep.mean_aperture = f.mean_aperture;
    // The bonds that went carried the small genesis stresses: let the specimen settle again.
    rep.steps_relaxation += cycle_to_equilibrium(world, s.genesis.equilibrium, 1e-3, 20000, 200, [&] {
      if (progress) progress("settling after the flaws", 1.0);
    });
    for (auto& v : world.p.v) v.setZero();
    for (auto& w : world.p.w) w = 0.0;
    rep.bonds = world.intact_bond_count();
    world.cracks.clear();
  }
  // Flat joints take over the settled bonds and contacts with their forces: no new equilibrium.
  rep.flat_joints = world.install_flat_joints(s.flat_joint);
  return rep;
}

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

void check_timeline_for_mode(const Scenario& s, bool live) {
  std::string problems;
  for (std::size_t i = 0; i < s.timeline.size(); ++i) {
    const TimelineEvent& ev = s.timeline[i];
    std::string why;
    if (!live && (ev.action == ActionKind::Pause || ev.action == ActionKind::Click))
      why = std::string("action \"") + action_name(ev.action) +
            "\" needs `bpm2d live` (a batch run has no one to resume it or to click for)";
    if (live && is_retrospective(ev.trigger))
      why = std::string("trigger '") + trigger_key(ev.trigger) +
            "' is only known once the test has ended; `bpm2d live` runs the test once, so use step, "
            "strain, cracks or post_peak (or `bpm2d run`, which runs it twice)";
    if (why.empty()) continue;
    std::string message = "timeline[";  // (built by appending: GCC 12 -Wrestrict false alarm)
    message += std::to_string(i + 1);
    message += "]: ";
    message += why;
    ScenarioIssue issue{{ev.line, ev.column}, message};
    if (!problems.empty()) problems += '\n';
    problems += format_scenario_issue(s.source.empty() ? s.name : s.source, issue);
  }
  if (!problems.empty()) throw ScenarioError(problems);
}

namespace {

bool timeline_writes_files(const Scenario& s) {
  for (const TimelineEvent& ev : s.timeline)
    if (ev.action == ActionKind::Capture || ev.action == ActionKind::VideoStart || ev.action == ActionKind::Vtk)
      return true;
  return false;
}

bool has_retrospective(const Scenario& s) {
  for (const TimelineEvent& ev : s.timeline)
    if (is_retrospective(ev.trigger)) return true;
  return false;
}

bool same_series(const std::vector<Sample>& a, const std::vector<Sample>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].step != b[i].step || a[i].axial_strain != b[i].axial_strain || a[i].axial_stress != b[i].axial_stress ||
        a[i].lateral_strain != b[i].lateral_strain || a[i].cracks() != b[i].cracks())
      return false;
  return true;
}

}  // namespace

namespace {
RunReport run_scenario_checked(const Scenario& s, const RunOptions& opt);
}  // namespace

nlohmann::json run_summary(const World& world, const Scenario& s, const GenesisReport& genesis,
                           const PlatenTestResult& test, bool complete) {
  nlohmann::json summary = summary_json(world, test);
  // false: the run was interrupted and the test ends where it stopped (interrupt.h).
  summary["complete"] = complete;
  summary["scenario"] = s.name;
  summary["seed"] = s.seed;
  summary["genesis"] = {{"particles", genesis.particles},
                        {"bonds", genesis.bonds},
                        {"bonds_broken_in_relaxation", genesis.relaxation_breaks},
                        {"floaters", genesis.floaters},
                        {"loose_removed", genesis.loose_removed},
                        {"isotropic_stress_MPa", genesis.isotropic_stress / 1e6},
                        {"porosity", genesis.porosity},
                        {"steps", genesis.steps()},
                        {"steps_by_stage",
                         {{"expansion", genesis.steps_expansion},
                          {"isotropic", genesis.steps_isotropic},
                          {"relaxation", genesis.steps_relaxation}}}};
  if (s.flaws.any())
    summary["genesis"]["flaws"] = {{"open_cracks", genesis.open_flaws},
                                   {"damaged_bonds", genesis.damaged_flaws},
                                   {"mean_aperture_um", genesis.mean_aperture * 1e6},
                                   {"bridged_normal_ratio", s.flaws.bridged_normal_ratio},
                                   {"conjugate", s.flaws.conjugate}};
  if (s.flat_joint.scope != FlatJointScope::None)
    summary["genesis"]["flat_joints"] = {{"interfaces", genesis.flat_joints},
                                         {"elements", s.flat_joint.elements}};
  return summary;
}

void write_run_files(const std::filesystem::path& dir, const World& world, const Scenario& s,
                     const nlohmann::json& summary, const PlatenTestResult& test) {
  std::filesystem::create_directories(dir);
  write_file_atomic(dir / "series.csv", series_csv(test));
  write_file_atomic(dir / "cracks.csv", cracks_csv(world, test));
  write_file_atomic(dir / "scenario.toml", scenario_to_toml(s));
  // summary.json holds only what the scenario and seed determine (it is compared bit for bit);
  // wall-clock times go to timing.json.
  write_file_atomic(dir / "summary.json", summary.dump(2) + "\n");
}

namespace {
// The result files of a run under fixed names (the timeline's captures are listed in outputs.txt).
constexpr const char* kRunFiles[] = {"series.csv",    "cracks.csv",      "scenario.toml",   "summary.json",
                                     "timing.json",   "curves.png",      "crack_kinds.csv", "crack_kinds.png",
                                     "live.png",      "outputs.txt"};

/// A name a run's writers leave behind when they are killed mid-write: "x.tmp" or "x.tmp.<pid>".
bool is_temporary_name(const std::string& name) {
  const auto at = name.rfind(".tmp");
  if (at == std::string::npos || at == 0) return false;
  const std::string rest = name.substr(at + 4);
  if (rest.empty()) return true;
  return rest[0] == '.' && rest.size() > 1 && rest.find_first_not_of("0123456789", 1) == std::string::npos;
}
}  // namespace

void prepare_run_folder(const std::filesystem::path& dir, const std::string& started) {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  std::vector<fs::path> old;
  for (const char* f : kRunFiles) old.push_back(dir / f);
  // The previous run's captures, as it listed them; only plain relative paths inside the folder.
  if (std::ifstream list(dir / "outputs.txt"); list) {
    for (std::string line; std::getline(list, line);) {
      const fs::path rel(line);
      if (line.empty() || rel.is_absolute() || line.find("..") != std::string::npos) continue;
      old.push_back(dir / rel);
    }
  }
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.is_regular_file() && is_temporary_name(entry.path().filename().string())) old.push_back(entry.path());
  std::error_code ec;
  for (const auto& f : old) {
    fs::remove(f, ec);
    if (ec) throw std::runtime_error("cannot remove the previous run's '" + f.string() + "': " + ec.message());
  }
  write_file_atomic(dir / "PARTIAL", started);
}

void finish_run_folder(const std::filesystem::path& dir, const std::vector<std::string>& written,
                       const std::string& partial_note) {
  std::string list;
  for (const auto& f : written) list += f + "\n";
  write_file_atomic(dir / "outputs.txt", list);
  if (partial_note.empty())
    std::filesystem::remove(dir / "PARTIAL");
  else
    write_file_atomic(dir / "PARTIAL", partial_note);
}

std::filesystem::path run_folder(const Scenario& s, const RunOptions& opt) {
  return !opt.out_dir.empty()    ? opt.out_dir
         : !s.output.dir.empty() ? std::filesystem::path(s.output.dir)
                                 : std::filesystem::path("captures") / s.name;
}

RunReport run_scenario(const Scenario& s, const RunOptions& opt) {
  try {
    return run_scenario_checked(s, opt);
  } catch (const UnstableTimeStep& e) {
    // Found only once the specimen exists; named like any refused key (before any output).
    const auto it = s.key_lines.find("solver.dt_s");
    const std::string where =
        s.source + (it != s.key_lines.end() ? ":" + std::to_string(it->second) : std::string()) + ": ";
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "key 'solver.dt_s' = %.3g s is above the critical time step %.3g s of this specimen: "
                  "the run would be unstable (use 0 for automatic, or at most %.3g s)",
                  e.dt, e.critical, 0.8 * e.critical);
    throw ScenarioError(where + buf);
  }
}

namespace {
RunReport run_scenario_checked(const Scenario& s, const RunOptions& opt) {
  check_timeline_for_mode(s, opt.live);
  RunReport rep;
  rep.out_dir = run_folder(s, opt);
  check_output_folder(rep.out_dir);  // refused now, not after genesis and the whole test
  ProgressLine line(opt.progress && !opt.live && stderr_is_terminal());
  char buf[256];
  const auto say = [&line](const std::string& text) {
    line.finish();  // the progress line is redrawn below the printed one
    std::printf("%s\n", text.c_str());
    std::fflush(stdout);
  };

  World world;
  auto t0 = std::chrono::steady_clock::now();
  rep.genesis = build_specimen(world, s, [&](std::string_view stage, double f) {
    throw_if_interrupted("during genesis: nothing was written, the output folder is as it was");
    std::snprintf(buf, sizeof buf, "%s: genesis %3.0f%% (%.*s)", s.name.c_str(), 100 * f,
                  static_cast<int>(stage.size()), stage.data());
    line.update(buf);
  });
  rep.genesis_seconds = seconds_since(t0);
  // The previous run's results go before the first new file (at the test's first sample, once its
  // time step is accepted: a refused one leaves the folder as it was), so an interrupted run
  // cannot pass for a finished one and old and new never mix.
  bool prepared = false;
  const auto prepare = [&] {
    if (prepared) return;
    prepare_run_folder(rep.out_dir, "bpm2d run " + s.name +
                                        ": started and not finished (still running, or stopped without "
                                        "writing its results)\n");
    prepared = true;
  };

  double peak = 0.0;
  const auto progress = [&](const char* pass, const Sample& smp) {
    peak = std::max(peak, smp.axial_stress);
    std::snprintf(buf, sizeof buf,
                  "%s: %sstep %lld  strain %.4f%%  stress %.2f MPa (peak %.2f)  cracks %lld  %.0f s",
                  s.name.c_str(), pass, static_cast<long long>(smp.step), 100 * smp.axial_strain,
                  smp.axial_stress / 1e6, peak / 1e6, static_cast<long long>(smp.cracks()), seconds_since(t0));
    line.update(buf);
  };

  // Pass 1 (only for retrospective triggers): the same test on a copy of the specimen, with the
  // timeline's loading control but no captures, to find the samples those triggers name.
  std::vector<std::int64_t> resolved;
  std::vector<Sample> first_series;
  if (has_retrospective(s)) {
    t0 = std::chrono::steady_clock::now();
    World first = world;
    TimelineDriver d1(s, {}, TimelineHooks{});
    const PlatenTestResult r1 = run_platen_test(first, s.test, s.loading,
                                                [&](const World& w, const Sample& smp, PlatenControl& c) {
                                                  prepare();
                                                  if (const int sig = interrupt_signal()) {
                                                    write_file_atomic(
                                                        rep.out_dir / "PARTIAL",
                                                        "bpm2d run " + s.name + ": interrupted by " +
                                                            signal_name(sig) +
                                                            " in the timeline's first pass, before any "
                                                            "result\nRun the same command again to "
                                                            "start over.\n");
                                                    throw Interrupted(sig, "in the timeline's first pass: "
                                                                           "no result was written");
                                                  }
                                                  d1.on_sample(w, smp, c);
                                                  progress("pass 1/2  ", smp);
                                                });
    first_series = r1.series;
    resolved = resolve_retrospective(s.timeline, r1.series);
    rep.passes = 2;
    rep.first_pass_seconds = seconds_since(t0);
  }

  std::unique_ptr<CaptureThread> capture;
  if ((opt.captures && timeline_writes_files(s)) || opt.live) {
    CaptureOptions co;
    co.out_dir = rep.out_dir;
    co.render = s.render;
    co.live_layers = layer_mask(s.render.layers);
    co.live_width = s.render.width;
    co.live_height = s.render.height;
    capture = std::make_unique<CaptureThread>(co);
  }
  TimelineHooks hooks;
  hooks.capture = opt.captures || opt.live ? capture.get() : nullptr;
  hooks.print = say;
  hooks.live = opt.live;
  TimelineDriver driver(s, resolved, hooks);
  std::unique_ptr<LiveSession> live;
  if (opt.live) live = std::make_unique<LiveSession>(s, driver, *capture, say);

  t0 = std::chrono::steady_clock::now();
  try {
  rep.test = run_platen_test(world, s.test, s.loading, [&](const World& w, const Sample& smp, PlatenControl& c) {
    prepare();
    driver.on_sample(w, smp, c);
    if (live) live->on_sample(w, smp, c);
    progress(rep.passes == 2 ? "pass 2/2  " : "", smp);
    // A signal ends the test at this sample; what it has so far is written below.
    if (const int sig = interrupt_signal(); sig != 0 && !c.stop) {
      c.stop = true;
      c.stop_reason = signal_name(sig);
      rep.interrupt_signal = sig;
    }
  });
  } catch (const TestFailed& e) {
    // The test so far is kept, like an interrupted one; the exit status says it failed (main.cpp).
    rep.test = e.partial;
    rep.failure = e.what();
  }
  driver.finish(world);
  if (live) live->finish(world);
  if (capture) {
    capture->finish();  // waits for the last frames; throws CaptureError from the render thread
    rep.captures = capture->files();
    rep.video_frames = capture->video_frames();
    rep.render_seconds = capture->busy_seconds();
  }
  rep.test_seconds = seconds_since(t0);
  line.finish();
  if (rep.passes == 2 && rep.interrupt_signal == 0 && rep.failure.empty() &&
      !same_series(first_series, rep.test.series))
    throw std::runtime_error("the two passes of the timeline gave different tests (they must be identical: "
                             "the simulation is deterministic); the retrospective captures would be wrong");

  prepare();
  nlohmann::json summary =
      run_summary(world, s, rep.genesis, rep.test, rep.interrupt_signal == 0 && rep.failure.empty());
  if (!rep.failure.empty()) summary["failure"] = rep.failure;
  if (summary.contains("implausible"))
    for (const auto& why : summary["implausible"])
      std::fprintf(stderr, "bpm2d: warning: implausible result: %s\n", why.get<std::string>().c_str());
  write_run_files(rep.out_dir, world, s, summary, rep.test);
  nlohmann::json timing = {{"build_id", build_id()},
                           {"genesis_seconds", rep.genesis_seconds},
                           {"test_seconds", rep.test_seconds},
                           {"first_pass_seconds", rep.first_pass_seconds},
                           {"render_thread_busy_seconds", rep.render_seconds},
                           {"particles", world.p.size()},
                           {"test_steps", rep.test.steps},
                           {"ns_per_particle_step",
                            rep.test.steps > 0 ? 1e9 * rep.test_seconds /
                                                     (static_cast<double>(rep.test.steps) *
                                                      static_cast<double>(world.p.size()))
                                               : 0.0}};
  write_file_atomic(rep.out_dir / "timing.json", timing.dump(2) + "\n");
  if (opt.figures) {
    std::string why;
    if (!plot_test_curves(rep.out_dir / "curves.png", rep.test, s.name, why)) rep.figure_note = why;
    const Metrics& m = rep.test.metrics;
    if (m.cracks_at_peak > 0 &&
        !plot_crack_kinds({{rep.out_dir / "cracks.csv", m.peak_stress / 1e6, m.peak_strain}},
                          rep.out_dir / "crack_kinds.csv", rep.out_dir / "crack_kinds.png", s.name, why))
      rep.figure_note = why;
  }
  std::vector<std::string> written;
  for (const char* f : kRunFiles)
    if (std::filesystem::exists(rep.out_dir / f) || std::string(f) == "outputs.txt") written.emplace_back(f);
  written.insert(written.end(), rep.captures.begin(), rep.captures.end());
  std::string note;
  if (!rep.failure.empty()) {
    const Sample last = rep.test.series.empty() ? Sample{} : rep.test.series.back();
    std::snprintf(buf, sizeof buf, "failed after step %lld (axial strain %.4f %%)",
                  static_cast<long long>(last.step), 100 * last.axial_strain);
    note = "bpm2d run " + s.name + ": " + buf + ": " + rep.failure +
           ".\nseries.csv, cracks.csv and summary.json hold the test up to its last good sample "
           "(summary.json: \"complete\": false, \"failure\").\n";
  } else if (rep.interrupt_signal != 0) {
    const Sample last = rep.test.series.empty() ? Sample{} : rep.test.series.back();
    std::snprintf(buf, sizeof buf, "interrupted by %s at step %lld (axial strain %.4f %%)",
                  signal_name(rep.interrupt_signal).c_str(), static_cast<long long>(last.step),
                  100 * last.axial_strain);
    note = "bpm2d run " + s.name + ": " + buf +
           ".\nseries.csv, cracks.csv and summary.json hold the test up to that step (summary.json: "
           "\"complete\": false); the figures and captures show it so far.\nRun the same command "
           "again to start over.\n";
  }
  finish_run_folder(rep.out_dir, written, note);
  return rep;
}
}  // namespace

}  // namespace bpm2d
