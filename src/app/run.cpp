#include "app/run.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <memory>

#include "app/capture.h"
#include "app/checkpoint_file.h"
#include "app/interrupt.h"
#include "app/live.h"
#include "app/output.h"
#include "app/plot.h"
#include "app/progress.h"
#include "app/timeline_runner.h"
#include "core/checkpoint.h"
#include "scenario/scenario_schema.h"

namespace bpm2d {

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
    if (ev.action == ActionKind::Capture || ev.action == ActionKind::VideoStart ||
        ev.action == ActionKind::Vtk)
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
    if (a[i].step != b[i].step || a[i].axial_strain != b[i].axial_strain ||
        a[i].axial_stress != b[i].axial_stress || a[i].lateral_strain != b[i].lateral_strain ||
        a[i].cracks() != b[i].cracks())
      return false;
  return true;
}

}  // namespace

namespace {
RunReport run_scenario_checked(const Scenario& s, const RunOptions& opt);
}  // namespace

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

/// What a run carries beyond the World and its test, in a checkpoint's `run` record (JSON).
struct RunRecord {
  GenesisReport genesis;
  double genesis_seconds = 0.0;
  bool resolved_known = false;         ///< the retrospective triggers' first pass has run
  std::vector<std::int64_t> resolved;  ///< its steps per timeline event
  double first_pass_seconds = 0.0;
  bool figures = true, captures = true;  ///< the first command's choice; resume keeps it
  /// A checkpoint inside genesis: where it stands (`genesis` then holds its steps so far).
  bool in_genesis = false;
  GenesisCursor cursor;
};

nlohmann::json record_json(const RunRecord& r) {
  const GenesisReport& g = r.genesis;
  return {{"genesis",
           {{"particles", g.particles},
            {"bonds", g.bonds},
            {"floaters", g.floaters},
            {"loose_removed", g.loose_removed},
            {"isotropic_stress", g.isotropic_stress},
            {"porosity", g.porosity},
            {"steps_expansion", g.steps_expansion},
            {"steps_isotropic", g.steps_isotropic},
            {"steps_relaxation", g.steps_relaxation},
            {"relaxation_breaks", g.relaxation_breaks},
            {"clumped_fraction", g.clumped_fraction},
            {"clumps", g.clumps},
            {"joint_planes", g.joint_planes},
            {"open_flaws", g.open_flaws},
            {"damaged_flaws", g.damaged_flaws},
            {"mean_aperture", g.mean_aperture},
            {"flat_joints", g.flat_joints}}},
          {"genesis_seconds", r.genesis_seconds},
          {"resolved_known", r.resolved_known},
          {"resolved", r.resolved},
          {"first_pass_seconds", r.first_pass_seconds},
          {"figures", r.figures},
          {"captures", r.captures},
          {"in_genesis", r.in_genesis},
          {"cursor", {r.cursor.stage, r.cursor.index, r.cursor.modulus, r.cursor.sigma}}};
}

RunRecord parse_record(const std::string& text, const std::string& where) {
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    RunRecord r;
    const nlohmann::json& g = j.at("genesis");
    GenesisReport& o = r.genesis;
    g.at("particles").get_to(o.particles), g.at("bonds").get_to(o.bonds), g.at("floaters").get_to(o.floaters);
    g.at("loose_removed").get_to(o.loose_removed), g.at("isotropic_stress").get_to(o.isotropic_stress);
    g.at("porosity").get_to(o.porosity), g.at("steps_expansion").get_to(o.steps_expansion);
    g.at("steps_isotropic").get_to(o.steps_isotropic), g.at("steps_relaxation").get_to(o.steps_relaxation);
    g.at("relaxation_breaks").get_to(o.relaxation_breaks),
        g.at("clumped_fraction").get_to(o.clumped_fraction);
    g.at("clumps").get_to(o.clumps), g.at("joint_planes").get_to(o.joint_planes);
    g.at("open_flaws").get_to(o.open_flaws), g.at("damaged_flaws").get_to(o.damaged_flaws);
    g.at("mean_aperture").get_to(o.mean_aperture), g.at("flat_joints").get_to(o.flat_joints);
    j.at("genesis_seconds").get_to(r.genesis_seconds);
    j.at("resolved_known").get_to(r.resolved_known);
    j.at("resolved").get_to(r.resolved);
    j.at("first_pass_seconds").get_to(r.first_pass_seconds);
    j.at("figures").get_to(r.figures);
    j.at("captures").get_to(r.captures);
    j.at("in_genesis").get_to(r.in_genesis);
    const nlohmann::json& c = j.at("cursor");
    c.at(0).get_to(r.cursor.stage), c.at(1).get_to(r.cursor.index), c.at(2).get_to(r.cursor.modulus);
    c.at(3).get_to(r.cursor.sigma);
    r.cursor.rep = r.genesis;
    return r;
  } catch (const nlohmann::json::exception& e) {
    throw CheckpointError(where + ": its run record is not one this build reads (" + e.what() + ")");
  }
}

/// Where a run keeps its checkpoint (one file, replaced each time).
std::filesystem::path checkpoint_path(const std::filesystem::path& dir) { return dir / "checkpoint.bpm2d"; }

/// The rest of a run once its test has begun: the first pass of retrospective triggers (unless
/// done), the loading with captures, checkpoints, and every output. `resumed_files`: the
/// timeline's files from before the checkpoint (resume), or empty for a fresh run.
RunReport continue_run(const Scenario& s, const RunOptions& opt, World& world, PlatenTestState st,
                       RunRecord record, bool resumed, RunReport rep);

/// Genesis from the start, or from a checkpoint inside it (`from`), writing checkpoints at its
/// stage ends when the settings ask for them. A checkpoint in genesis goes beside whatever the
/// folder holds: the previous run's results stay until the test begins.
GenesisReport run_genesis(const Scenario& s, const RunOptions& opt, World& world, RunReport& rep,
                          const GenesisCursor* from, double seconds_before) {
  ProgressLine line(opt.progress && !opt.live && stderr_is_terminal());
  char buf[256];
  const auto t0 = std::chrono::steady_clock::now();
  auto last_save = t0;
  bool saved = false;
  const std::string hint = "bpm2d resume " + rep.out_dir.string();
  const GenesisCheckpoint save = [&](const World& w, const GenesisCursor& c) {
    if (!opt.checkpoints || opt.live || seconds_since(last_save) < opt.checkpoint_every_s) return;
    RunRecord record;
    record.genesis = c.rep;
    record.genesis_seconds = seconds_before + seconds_since(t0);
    record.figures = opt.figures;
    record.captures = opt.captures;
    record.in_genesis = true;
    record.cursor = c;
    std::filesystem::create_directories(rep.out_dir);
    write_checkpoint_file(checkpoint_path(rep.out_dir), {build_id(), scenario_to_toml(s), serialize_world(w),
                                                         std::string(), record_json(record).dump()});
    last_save = std::chrono::steady_clock::now();
    saved = true;
  };
  GenesisReport g = build_specimen(
      world, s,
      [&](std::string_view stage, double f) {
        throw_if_interrupted(
            saved ? "during genesis: the results in the folder are the previous run's; `" + hint +
                        "` goes on from the genesis checkpoint"
                  : std::string("during genesis: nothing was written, the output folder is as it was"));
        std::snprintf(buf, sizeof buf, "%s: genesis %3.0f%% (%.*s)", s.name.c_str(), 100 * f,
                      static_cast<int>(stage.size()), stage.data());
        line.update(buf);
      },
      save, from);
  rep.genesis_seconds = seconds_before + seconds_since(t0);
  return g;
}

/// From the specimen made to the end of the run.
RunReport test_after_genesis(const Scenario& s, const RunOptions& opt, World& world, RunReport rep);

RunReport run_scenario_checked(const Scenario& s, const RunOptions& opt) {
  check_timeline_for_mode(s, opt.live);
  RunReport rep;
  rep.out_dir = run_folder(s, opt);
  check_output_folder(rep.out_dir);  // refused now, not after genesis and the whole test
  World world;
  rep.genesis = run_genesis(s, opt, world, rep, nullptr, 0.0);
  return test_after_genesis(s, opt, world, std::move(rep));
}

RunReport test_after_genesis(const Scenario& s, const RunOptions& opt, World& world, RunReport rep) {
  // Throws UnstableTimeStep before any file is touched: a refused step leaves the folder as it was.
  PlatenTestState st = begin_platen_test(world, s.test);
  RunRecord record;
  record.genesis = rep.genesis;
  record.genesis_seconds = rep.genesis_seconds;
  record.figures = opt.figures;
  record.captures = opt.captures;
  // The previous run's results go before the first new file, so an interrupted run cannot pass for
  // a finished one and old and new never mix.
  prepare_run_folder(rep.out_dir, "bpm2d run " + s.name +
                                      ": started and not finished (still running, or stopped without "
                                      "writing its results)\n");
  return continue_run(s, opt, world, std::move(st), std::move(record), false, std::move(rep));
}

/// The timeline's first pass (only for retrospective triggers): the same test on a copy of the
/// specimen, with the timeline's loading control but no captures, to find the samples those
/// triggers name; its series. A signal ends it with the PARTIAL marker and Interrupted.
std::vector<Sample> first_pass(const Scenario& s, const World& world, const PlatenTestState& st,
                               const std::filesystem::path& out_dir,
                               const std::function<void(const char*, const Sample&)>& progress,
                               const std::string& saved_note, const std::string& resume_hint) {
  World first = world;
  PlatenTestState st1 = st;
  TimelineDriver d1(s, {}, TimelineHooks{});
  const auto wall0 = std::chrono::steady_clock::now();
  const ControlObserver observe1 = [&](const World& w, const Sample& smp, PlatenControl& c) {
    d1.on_sample(w, smp, c);
    progress("pass 1/2  ", smp);
  };
  while (advance_platen_test(first, st1, s.test, observe1)) {
    check_platen_test_wall_time(first, st1, s.test, seconds_since(wall0));
    if (const int sig = interrupt_signal()) {
      write_file_atomic(out_dir / "PARTIAL",
                        "bpm2d run " + s.name + ": interrupted by " + signal_name(sig) +
                            " in the timeline's first pass, before any result\n" +
                            (saved_note.empty() ? "Run the same command again to start over.\n"
                                                : "`" + resume_hint + "` goes on from the test's start.\n"));
      throw Interrupted(sig, "in the timeline's first pass: no result was written" +
                                 (saved_note.empty() ? std::string() : "; `" + resume_hint + "` goes on"));
    }
  }
  return finish_platen_test(first, st1).series;
}

/// The run's warnings on stderr: a loading that was not quasi-static, results no elastic solid has.
void warn_about(const nlohmann::json& summary) {
  if (!summary.value("quasi_static", true))
    std::fprintf(stderr,
                 "bpm2d: warning: not quasi-static: before the peak the kinetic energy reached %.3g of the "
                 "strain energy (bound %.2g); the inertia of the particles is part of the result: lower "
                 "test.platen_velocity_m_s\n",
                 summary["kinetic_over_strain_energy_max"].get<double>(), kQuasiStaticRatio);
  if (summary.contains("implausible"))
    for (const auto& why : summary["implausible"])
      std::fprintf(stderr, "bpm2d: warning: implausible result: %s\n", why.get<std::string>().c_str());
}

/// timing.json: the wall times of this process (a resumed run's since its resume) and the step cost.
nlohmann::json timing_json(const RunReport& rep, std::size_t particles, bool resumed) {
  nlohmann::json timing = {
      {"build_id", build_id()},
      {"genesis_seconds", rep.genesis_seconds},
      {"test_seconds", rep.test_seconds},
      {"first_pass_seconds", rep.first_pass_seconds},
      {"render_thread_busy_seconds", rep.render_seconds},
      {"particles", particles},
      {"test_steps", rep.test.steps},
      {"ns_per_particle_step",
       rep.test.steps > 0
           ? 1e9 * rep.test_seconds / (static_cast<double>(rep.test.steps) * static_cast<double>(particles))
           : 0.0}};
  if (resumed) {
    // The times are this process's only: the run before the checkpoint is not counted.
    timing["resumed_from_step"] = rep.resumed_from_step;
    timing["test_seconds_note"] = "since the resume";
  }
  return timing;
}

/// curves.png and, with cracks before the peak, crack_kinds.csv/.png; a figure that cannot be
/// drawn leaves its reason in rep.figure_note.
void draw_run_figures(const Scenario& s, RunReport& rep) {
  std::string why;
  if (!plot_test_curves(rep.out_dir / "curves.png", rep.test, s.name, why)) rep.figure_note = why;
  const Metrics& m = rep.test.metrics;
  if (m.cracks_at_peak > 0 &&
      !plot_crack_kinds({{rep.out_dir / "cracks.csv", m.peak_stress / 1e6, m.peak_strain}},
                        rep.out_dir / "crack_kinds.csv", rep.out_dir / "crack_kinds.png", s.name, why))
    rep.figure_note = why;
}

/// The PARTIAL marker's text for a failed or interrupted test ("" for a complete one).
std::string partial_note(const Scenario& s, const RunReport& rep, const std::string& resume_line) {
  char buf[256];
  const Sample last = rep.test.series.empty() ? Sample{} : rep.test.series.back();
  if (!rep.failure.empty()) {
    std::snprintf(buf, sizeof buf, "failed after step %lld (axial strain %.4f %%)",
                  static_cast<long long>(last.step), 100 * last.axial_strain);
    return "bpm2d run " + s.name + ": " + buf + ": " + rep.failure +
           ".\nseries.csv, cracks.csv and summary.json hold the test up to its last good sample "
           "(summary.json: \"complete\": false, \"failure\"); checkpoint.bpm2d is the last good state "
           "before it.\n";
  }
  if (rep.interrupt_signal != 0) {
    std::snprintf(buf, sizeof buf, "interrupted by %s at step %lld (axial strain %.4f %%)",
                  signal_name(rep.interrupt_signal).c_str(), static_cast<long long>(last.step),
                  100 * last.axial_strain);
    return "bpm2d run " + s.name + ": " + buf +
           ".\nseries.csv, cracks.csv and summary.json hold the test up to that step (summary.json: "
           "\"complete\": false); the figures and captures show it so far.\n" +
           resume_line;
  }
  return {};
}

/// The run's checkpoints (run.h RunOptions::checkpoints): the whole state at a sample, and a note
/// of the last one for the PARTIAL marker.
struct Checkpoints {
  bool enabled = false;
  std::filesystem::path dir;
  const Scenario& s;
  const World& world;
  const RunRecord& record;
  std::string saved_note;  ///< empty until a checkpoint exists

  void save(const PlatenTestState& state) {
    if (!enabled) return;
    write_checkpoint_file(checkpoint_path(dir), {build_id(), scenario_to_toml(s), serialize_world(world),
                                                 serialize_platen_test(state), record_json(record).dump()});
    saved_note = state.res.series.empty() ? std::string("its start")
                                          : "step " + std::to_string(state.res.series.back().step);
  }
};

/// The render thread a run's timeline (or `bpm2d live`) needs; none when it writes no files.
std::unique_ptr<CaptureThread> start_capture(const Scenario& s, const RunOptions& opt, bool captures,
                                             const std::filesystem::path& out_dir) {
  if (!((captures && timeline_writes_files(s)) || opt.live)) return nullptr;
  CaptureOptions co;
  co.out_dir = out_dir;
  co.render = s.render;
  co.live_layers = layer_mask(s.render.layers);
  co.live_width = s.render.width;
  co.live_height = s.render.height;
  return std::make_unique<CaptureThread>(co);
}

/// The test from where `st` stands to its stop, a signal or a failure: a checkpoint past the peak,
/// every checkpoint_every_s and at a signal. Fills rep.test and, as they happen, rep's
/// interrupt_signal and failure.
void load_to_stop(World& world, PlatenTestState& st, const Scenario& s, const RunOptions& opt,
                  const ControlObserver& observe, Checkpoints& checkpoints, RunReport& rep,
                  std::chrono::steady_clock::time_point t0) {
  try {
    auto last_save = std::chrono::steady_clock::now();
    bool post_peak_saved = false;
    while (advance_platen_test(world, st, s.test, observe)) {
      check_platen_test_wall_time(world, st, s.test, seconds_since(t0));
      // A signal ends the test at this sample: a checkpoint first, then the test so far below.
      if (const int sig = interrupt_signal()) {
        checkpoints.save(st);
        st.res.stop_reason = signal_name(sig);
        rep.interrupt_signal = sig;
        break;
      }
      const Sample& smp = st.res.series.back();
      const bool past_peak = !post_peak_saved && smp.axial_stress < 0.9 * st.peak;  // the peak is passed
      if (past_peak || seconds_since(last_save) >= opt.checkpoint_every_s) {
        checkpoints.save(st);
        last_save = std::chrono::steady_clock::now();
        post_peak_saved = post_peak_saved || past_peak;
      }
    }
    rep.test = finish_platen_test(world, st);
  } catch (const TestFailed& e) {
    // The test so far is kept, like an interrupted one; the exit status says it failed (main.cpp).
    // The last checkpoint stays: it is the last good state.
    rep.test = e.partial;
    rep.failure = e.what();
  }
}

/// Writes the run's results, timing and figures, removes a checkpoint nothing is left to resume
/// from, lists the files in outputs.txt and leaves PARTIAL when the test did not end at its stop.
void write_run_outcome(const Scenario& s, const RunOptions& opt, const World& world, const RunRecord& record,
                       bool resumed, const Checkpoints& checkpoints,
                       const std::vector<std::string>& earlier_files, RunReport& rep) {
  const bool complete = rep.interrupt_signal == 0 && rep.failure.empty();
  nlohmann::json summary = experiment_summary(world, s, rep.genesis, rep.test, complete);
  if (!rep.failure.empty()) summary["failure"] = rep.failure;
  warn_about(summary);
  write_run_files(rep.out_dir, world, s, summary, rep.test);
  write_file_atomic(rep.out_dir / "timing.json", timing_json(rep, world.p.size(), resumed).dump(2) + "\n");
  if (opt.figures && record.figures) draw_run_figures(s, rep);
  if (complete) std::filesystem::remove(checkpoint_path(rep.out_dir));  // nothing is left to resume
  std::vector<std::string> written;
  for (const char* f : run_file_names())
    if (std::filesystem::exists(rep.out_dir / f) || std::string(f) == "outputs.txt") written.emplace_back(f);
  written.insert(written.end(), earlier_files.begin(), earlier_files.end());
  for (const std::string& f : rep.captures)
    if (std::find(written.begin(), written.end(), f) == written.end()) written.push_back(f);
  const std::string resume_hint = "bpm2d resume " + rep.out_dir.string();
  const std::string resume_line = checkpoints.enabled && !checkpoints.saved_note.empty() &&
                                          std::filesystem::exists(checkpoint_path(rep.out_dir))
                                      ? "`" + resume_hint + "` goes on from the checkpoint (" +
                                            checkpoints.saved_note +
                                            "), or run the same command again to start over.\n"
                                      : "Run the same command again to start over.\n";
  const std::string note = partial_note(s, rep, resume_line);
  rep.resume_hint = rep.interrupt_signal != 0 ? resume_line : std::string();
  finish_run_folder(rep.out_dir, written, note);
}

RunReport continue_run(const Scenario& s, const RunOptions& opt, World& world, PlatenTestState st,
                       RunRecord record, bool resumed, RunReport rep) {
  ProgressLine line(opt.progress && !opt.live && stderr_is_terminal());
  char buf[256];
  const auto say = [&line](const std::string& text) {
    line.finish();  // the progress line is redrawn below the printed one
    std::printf("%s\n", text.c_str());
    std::fflush(stdout);
  };
  Checkpoints checkpoints{opt.checkpoints && !opt.live, rep.out_dir, s, world, record, {}};
  if (!resumed) checkpoints.save(st);  // the specimen made and the test begun: genesis is not repeated

  auto t0 = std::chrono::steady_clock::now();
  double peak = 0.0;
  const auto progress = [&](const char* pass, const Sample& smp) {
    peak = std::max(peak, smp.axial_stress);
    std::snprintf(
        buf, sizeof buf, "%s: %sstep %lld  strain %.4f%%  stress %.2f MPa (peak %.2f)  cracks %lld  %.0f s",
        s.name.c_str(), pass, static_cast<long long>(smp.step), 100 * smp.axial_strain,
        smp.axial_stress / 1e6, peak / 1e6, static_cast<long long>(smp.cracks()), seconds_since(t0));
    line.update(buf);
  };

  std::vector<Sample> first_series;
  if (has_retrospective(s) && !record.resolved_known) {
    first_series = first_pass(s, world, st, rep.out_dir, progress, checkpoints.saved_note,
                              "bpm2d resume " + rep.out_dir.string());
    record.resolved = resolve_retrospective(s.timeline, first_series);
    record.resolved_known = true;
    record.first_pass_seconds = seconds_since(t0);
    checkpoints.save(st);  // a resumed run need not repeat the first pass
  }
  if (has_retrospective(s)) rep.passes = 2;
  rep.first_pass_seconds = record.first_pass_seconds;

  const bool captures = opt.captures && record.captures;
  std::unique_ptr<CaptureThread> capture = start_capture(s, opt, captures, rep.out_dir);
  TimelineHooks hooks;
  hooks.capture = captures || opt.live ? capture.get() : nullptr;
  hooks.print = say;
  hooks.live = opt.live;
  TimelineDriver driver(s, record.resolved, hooks);
  std::vector<std::string> earlier_files;
  if (resumed) {
    for (const std::string& f : driver.resume(world, st.res.series))
      if (std::filesystem::exists(rep.out_dir / f)) earlier_files.push_back(f);
    if (!st.res.series.empty()) peak = st.peak;
  }
  std::unique_ptr<LiveSession> live;
  if (opt.live) live = std::make_unique<LiveSession>(s, driver, *capture, say);

  t0 = std::chrono::steady_clock::now();
  const ControlObserver observe = [&](const World& w, const Sample& smp, PlatenControl& c) {
    driver.on_sample(w, smp, c);
    if (live) live->on_sample(w, smp, c);
    progress(rep.passes == 2 ? "pass 2/2  " : "", smp);
  };
  load_to_stop(world, st, s, opt, observe, checkpoints, rep, t0);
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
  if (rep.passes == 2 && !resumed && rep.interrupt_signal == 0 && rep.failure.empty() &&
      !same_series(first_series, rep.test.series))
    throw std::runtime_error(
        "the two passes of the timeline gave different tests (they must be identical: "
        "the simulation is deterministic); the retrospective captures would be wrong");
  write_run_outcome(s, opt, world, record, resumed, checkpoints, earlier_files, rep);
  return rep;
}
}  // namespace

RunReport resume_run(const std::filesystem::path& dir, const RunOptions& opt, int threads) {
  namespace fs = std::filesystem;
  const fs::path file = checkpoint_path(dir);
  if (!fs::is_directory(dir)) throw std::runtime_error("'" + dir.string() + "' is not a run's output folder");
  if (!fs::exists(file)) {
    const bool finished = fs::exists(dir / "summary.json") && !fs::exists(dir / "PARTIAL");
    throw std::runtime_error(
        finished ? "the run in '" + dir.string() + "' is complete (no PARTIAL marker): nothing to resume"
                 : "'" + dir.string() +
                       "' has no checkpoint.bpm2d: the run stopped before its test began (an "
                       "interrupt during genesis writes nothing), or it ran without checkpoints; run its "
                       "scenario again");
  }
  CheckpointContents c = read_checkpoint_file(file);
  const std::string here = build_id();
  if (c.build_id != here)
    throw CheckpointError("checkpoint '" + file.string() + "' was written by build " + c.build_id +
                          " and this is build " + here +
                          ": a resumed run would not be the same bits as one never stopped; resume it with "
                          "the build that wrote it, or run the scenario again");
  Scenario s = load_scenario_string(c.scenario, file.string() + " (its scenario)");
  const RunRecord record = parse_record(c.run, "checkpoint '" + file.string() + "'");
  World world;
  world.rules = pair_rules(s);
  deserialize_world(c.world, world);
  if (threads >= 0) {
    s.solver.threads = threads;  // results do not depend on it (world.h)
    world.set_threads(threads, s.solver.adapt_threads);
  }
  if (record.in_genesis) {
    RunReport rep;
    rep.out_dir = dir;
    RunOptions o = opt;
    o.out_dir = dir;
    o.figures = opt.figures && record.figures;
    o.captures = opt.captures && record.captures;
    rep.genesis = run_genesis(s, o, world, rep, &record.cursor, record.genesis_seconds);
    rep.resumed_from_step = 0;
    return test_after_genesis(s, o, world, std::move(rep));
  }
  PlatenTestState st = deserialize_platen_test(c.test);
  // What a writer killed mid-write left behind; the finished files of the first part stay.
  remove_temporary_files(dir);
  RunReport rep;
  rep.out_dir = dir;
  rep.genesis = record.genesis;
  rep.genesis_seconds = record.genesis_seconds;
  rep.resumed_from_step = st.res.series.empty() ? 0 : st.res.series.back().step;
  write_file_atomic(dir / "PARTIAL", "bpm2d resume " + dir.string() + ": resumed at test step " +
                                         std::to_string(rep.resumed_from_step) + " and not finished\n");
  return continue_run(s, opt, world, std::move(st), record, true, std::move(rep));
}

}  // namespace bpm2d
