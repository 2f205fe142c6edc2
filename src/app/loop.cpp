#include "app/loop.h"

#include <toml++/toml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>

#include "app/calibrate.h"
#include "app/kept_runs.h"
#include "app/loop_figure.h"
#include "app/output.h"
#include "app/run.h"
#include "app/study.h"
#include "lab/format.h"
#include "lab/loop_control.h"
#include "scenario/key_table.h"
#include "scenario/scenario_schema.h"

namespace bpm2d {

namespace {

nlohmann::json curve_error_json(const CurveError& e) {
  return {{"error_pct", e.error_pct},
          {"axial_rms_pct", e.axial_rms_pct},
          {"lateral_rms_pct", e.lateral_rms_pct},
          {"peak_error_pct", e.peak_error_pct},
          {"levels_skipped", e.levels_skipped},
          {"post_peak_rms_pct", e.post_peak_rms_pct}};
}

nlohmann::json target_error_json(const TargetError& e) {
  nlohmann::json t = nlohmann::json::array();
  for (const auto& x : e.terms)
    t.push_back({{"key", x.key},
                 {"target", x.target},
                 {"simulated", x.simulated},
                 {"relative_error_pct", x.relative_error_pct}});
  return {{"mean_relative_error_pct", e.mean_relative_error_pct}, {"terms", t}};
}

/// The loop's runs: each evaluation over the seeds side by side (one thread each when jobs > 1),
/// a run kept in OUT/kept_runs taken instead of run again, each evaluation logged for the report
/// and, with progress, printed.
class KeptLoopRunner final : public LoopRunner {
 public:
  KeptLoopRunner(const LoopOptions& opt, const LoopData& data, const std::filesystem::path& out)
      : opt_(opt), data_(data), kept_(out / "kept_runs", opt.resume) {}

  Scenario base;       ///< the scenario the loop varies (calibrated once step 1 is done)
  int extra_runs = 0;  ///< runs made outside the evaluations (the calibration's)
  nlohmann::json log = nlohmann::json::array();

  int runs() const override { return runs_ + extra_runs; }
  int taken() const { return kept_.taken(); }

  LoopEval evaluate(const Overrides& set, const std::string& label) override {
    const auto n = static_cast<std::size_t>(std::max(1, opt_.seeds));
    std::vector<std::vector<Sample>> series(n);
    run_parallel(n, opt_.jobs, [&](std::size_t i) {
      Scenario s = with_overrides(base, set, "loop (" + label + ")");
      s.seed = static_cast<std::uint64_t>(1 + i);
      s.solver.threads = opt_.jobs > 1 ? 1 : 0;
      if (const auto taken = kept_.find(s)) {
        series[i] = deserialize_series(*taken);
        return;
      }
      World w;
      series[i] = run_experiment(w, s).test.series;
      kept_.keep(s, serialize_series(series[i]));
    });
    runs_ += static_cast<int>(n);
    LoopEval ev = score_evaluation(data_, label, set, std::move(series));
    nlohmann::json j = {{"step", label},
                        {"runs", runs()},
                        {"error_pct", ev.error},
                        {"error_scatter", ev.scatter},
                        {"peak_error_pct", ev.peak_error},
                        {"E_GPa", ev.feat.E / 1e9},
                        {"eps0_pct", ev.feat.eps0 * 100},
                        {"closure_strain_pct", ev.feat.closure * 100},
                        {"nonlinearity", ev.feat.nonlin},
                        {"nu", ev.feat.nu},
                        {"nu_low", ev.feat.nu_low}};
    nlohmann::json o = nlohmann::json::object();
    for (const auto& [k, v] : set)
      if (k.rfind("flaws.", 0) == 0) o[k] = v;
    j["flaws"] = o;
    log.push_back(j);
    if (opt_.progress) {
      std::printf(
          "loop %-22s runs %3d  error %6.2f %% (+-%.2f)  peak error %+6.2f %%  E %.2f GPa  closure %.3f %%\n",
          label.c_str(), runs(), ev.error, ev.scatter, ev.peak_error, ev.feat.E / 1e9, ev.feat.closure * 100);
      std::fflush(stdout);
    }
    return ev;
  }

 private:
  const LoopOptions& opt_;
  const LoopData& data_;
  KeptRuns kept_;
  int runs_ = 0;
};

}  // namespace

void write_curve_csv(const std::filesystem::path& file, const std::vector<Sample>& series) {
  std::ostringstream o;
  o << "axial_strain,lateral_strain,axial_stress_MPa\n";
  o.precision(10);
  for (const Sample& s : series)
    o << s.axial_strain << ',' << s.lateral_strain << ',' << s.axial_stress / 1e6 << '\n';
  write_file_atomic(file, o.str());
}

namespace {

/// What the loop starts from: the input file, the data read from it, the scenario it varies (at
/// the loop's specimen size) and the output folder.
struct LoopSetup {
  std::filesystem::path input, out;
  LoopData data;
  Scenario base;
};

LoopSetup setup_loop(const LoopOptions& opt) {
  LoopSetup st;
  const bool curve_mode = !opt.data.empty();
  if (curve_mode == !opt.targets.empty())
    throw ScenarioError("loop: give one of --data (a measured curve) and --targets (key values)");
  std::string scenario_name = opt.scenario;
  std::string targets_scenario;
  if (curve_mode) {
    st.input = opt.data;
    st.data = loop_data(read_shared_dataset(opt.data));  // throws "file:line: ..."
    if (opt.progress) {
      const MartinRegions& R = st.data.regions;
      for (const auto& c : st.data.measured.columns) std::printf("loop: read %s\n", c.c_str());
      std::printf("loop: measured E %.2f GPa, nu %.3f, peak %.2f MPa, closure to %.3f %% axial strain\n",
                  R.E_linear / 1e9, R.nu_linear, R.peak_stress / 1e6, 100 * R.closure_strain);
    }
  } else {
    st.input = opt.targets;
    st.data = loop_data(read_key_targets(opt.targets, &targets_scenario));
    if (scenario_name.empty()) scenario_name = targets_scenario;
  }
  if (scenario_name.empty()) scenario_name = "biotite_ucs";
  st.out = opt.out_dir.empty() ? std::filesystem::path("captures") / ("loop_" + st.input.stem().string())
                               : opt.out_dir;
  check_output_folder(st.out);
  std::filesystem::create_directories(st.out);
  const std::filesystem::path ref = (curve_mode || targets_scenario.empty() || !opt.scenario.empty())
                                        ? std::filesystem::current_path() / "x"
                                        : std::filesystem::absolute(opt.targets);
  const Scenario base = load_base_scenario(ref, scenario_name);
  Overrides size;
  if (opt.width_mm > 0) size.emplace_back("specimen.width_mm", opt.width_mm);
  if (opt.height_mm > 0) size.emplace_back("specimen.height_mm", opt.height_mm);
  st.base = with_overrides(base, size, base.source + " (loop specimen)");
  return st;
}

/// The report's opening: the input, the mode, the specimen and what the data gives.
nlohmann::json report_head(const LoopSetup& st, const LoopOptions& opt) {
  const LoopData& d = st.data;
  nlohmann::json rep;
  rep["input"] = st.input.string();
  rep["mode"] = d.curve_mode ? "measured curve" : "key-value targets";
  rep["scenario"] = st.base.name;
  rep["specimen_mm"] = {st.base.specimen.width * 1e3, st.base.specimen.height * 1e3};
  rep["seeds"] = opt.seeds;
  if (!d.curve_mode) {
    rep["notes"] = d.targets.notes;
    return rep;
  }
  const MartinRegions& R = d.regions;
  rep["columns_read"] = d.measured.columns;
  rep["notes"] = d.measured.notes;
  rep["measured"] = {{"peak_MPa", R.peak_stress / 1e6},
                     {"peak_strain", R.peak_strain},
                     {"E_linear_GPa", R.E_linear / 1e9},
                     {"nu_linear", R.nu_linear},
                     {"closure_end_MPa", R.closure_stress / 1e6},
                     {"closure_end_strain", R.closure_strain},
                     {"crack_initiation_MPa", finite_or(R.crack_initiation_stress / 1e6, -1)},
                     {"crack_damage_MPa", finite_or(R.crack_damage_stress / 1e6, -1)},
                     {"has_post_peak", R.has_post_peak},
                     {"unloaded_without_failure", d.unfailed},
                     {"eps0_intercept", d.meas.eps0},
                     {"nonlinearity", d.meas.nonlin},
                     {"nu_window", d.meas.nu},
                     {"nu_at_10pct_of_peak", finite_or(d.meas.nu_low, -99)},
                     {"regions_notes", R.notes}};
  return rep;
}

/// Step 1's calibration: E, nu, peak and crack initiation, as far as the data gives them, on
/// the moduli, ratios and strengths of every material section.
CalibrationSpec loop_calibration_spec(const LoopSetup& st, const LoopOptions& opt, nlohmann::json& rep) {
  const LoopData& d = st.data;
  CalibrationSpec spec;
  spec.name = "loop_calibration";
  spec.source = st.input.string();
  spec.base = st.base;
  spec.seeds = std::max(1, opt.seeds);
  spec.jobs = opt.jobs;
  spec.max_runs = std::max(spec.seeds, opt.max_runs / 2);
  spec.iterations = 2;
  for (const auto& sec : material_sections(st.base)) {
    spec.modulus_keys.push_back(sec + ".Ec_GPa");
    spec.modulus_keys.push_back(sec + ".pb_Ec_GPa");
    spec.ratio_keys.push_back(sec + ".kn_ks");
    spec.ratio_keys.push_back(sec + ".pb_kn_ks");
    spec.strength_keys.push_back(sec + ".pb_tensile_MPa");
    spec.strength_keys.push_back(sec + ".pb_shear_MPa");
  }
  spec.std_keys = {"material.pb_tensile_std_MPa", "material.pb_shear_std_MPa"};
  const auto target = [&](const char* k, double v, double tol) {
    spec.targets[k] = v;
    spec.tolerance[k] = tol;
  };
  if (d.curve_mode) {
    const MartinRegions& R = d.regions;
    target("youngs_modulus_GPa", R.E_linear / 1e9, 0.05);
    if (R.has_lateral && R.nu_linear >= 0.1 && R.nu_linear <= 0.45)
      target("poisson_ratio", R.nu_linear, 0.02);
    target("peak_strength_MPa", d.meas.peak / 1e6, 0.03);
    const double ci = R.crack_initiation_stress / R.peak_stress;
    if (!d.unfailed && std::isfinite(ci) && ci > 0.1 && ci < 0.9)
      target("crack_initiation_over_peak", ci, 0.04);
    if (d.unfailed)
      rep["strength_target"] = {
          {"MPa", d.meas.peak / 1e6},
          {"why", "the record unloads without failing at " + format_number("%.1f", R.peak_stress / 1e6) +
                      " MPa; crack damage (" +
                      format_number("%.1f", finite_or(R.crack_damage_stress, R.peak_stress) / 1e6) +
                      " MPa, the maximum when the volumetric strain does not reverse) is at most "
                      "85 % of the strength (paper section 4.2), so the model gets the least "
                      "strength that allows; the peak error counts only a simulated peak below "
                      "the measured maximum"}};
  } else {
    const KeyTargets& t = d.targets;
    if (std::isfinite(t.youngs_modulus)) target("youngs_modulus_GPa", t.youngs_modulus / 1e9, 0.05);
    if (std::isfinite(t.poisson_ratio)) target("poisson_ratio", t.poisson_ratio, 0.02);
    if (std::isfinite(t.peak_stress)) target("peak_strength_MPa", t.peak_stress / 1e6, 0.03);
    if (std::isfinite(t.crack_initiation_stress) && std::isfinite(t.peak_stress))
      target("crack_initiation_over_peak", t.crack_initiation_stress / t.peak_stress, 0.04);
  }
  return spec;
}

/// Step 1: calibrates the runner's base scenario (when the options ask for it); the report's
/// "calibration" entry. Returns the runs it took from the kept runs.
int calibrate_for_loop(const LoopSetup& st, const LoopOptions& opt, KeptLoopRunner& runner,
                       nlohmann::json& rep) {
  CalibrationSpec spec = loop_calibration_spec(st, opt, rep);
  nlohmann::json cal = {{"targets", spec.targets}};
  int taken = 0;
  if (opt.calibrate && !spec.targets.empty()) {
    if (opt.progress)
      std::printf("loop: calibrating %s to %s\n", st.base.name.c_str(), st.input.filename().string().c_str());
    spec.resume = opt.resume;
    const CalibrationResult cr = run_calibration(spec, st.out / "calibration");
    taken = cr.taken;
    runner.extra_runs += cr.runs;
    Overrides set(cr.parameters.begin(), cr.parameters.end());
    runner.base = with_overrides(runner.base, set, st.base.source + " (loop calibration)");
    cal["reached"] = cr.reached;
    cal["unreached"] = cr.unreached;
    cal["achieved"] = cr.achieved;
    cal["parameters"] = cr.parameters;
    cal["runs"] = cr.runs;
  } else {
    cal["skipped"] = true;
  }
  rep["calibration"] = cal;
  return taken;
}

nlohmann::json trace_json(const ResidualTrace& t, nlohmann::json& rep) {
  if (t.has_decomposition) {
    const ResidualDiagnosis& d = t.decomposition;
    rep["residual_decomposition"] = {{"axial_L", d.axial_L},        {"axial_H", d.axial_H},
                                     {"axial_Q", d.axial_Q},        {"lateral_L", d.lateral_L},
                                     {"lateral_H", d.lateral_H},    {"lateral_Q", d.lateral_Q},
                                     {"significant", d.significant}};
  }
  nlohmann::json ranking = nlohmann::json::array();
  for (const auto& c : t.ranking)
    ranking.push_back({{"effect", c.effect}, {"score", c.score}, {"reason", c.reason}});
  return ranking;
}

nlohmann::json parameters_json(const EffectTrial& t) {
  nlohmann::json params = nlohmann::json::object();
  for (const auto& [k, v] : t.parameters) params[k] = v;
  if (t.conjugate) params["conjugate"] = true;
  return params;
}

/// Steps 4 and 5 in the report: every effect tried, the one added, the errors before and after.
void effects_json(const LoopData& d, const LoopEval& before, const EffectSearch& es, nlohmann::json& rep) {
  nlohmann::json tried = nlohmann::json::array();
  for (const EffectTrial& t : es.tried)
    tried.push_back({{"effect", t.effect},
                     {"from_candidate", t.from_candidate},
                     {"form", t.form},
                     {"error_pct", t.error},
                     {"error_scatter", t.scatter},
                     {"peak_error_pct", t.peak_error},
                     {"gain_pct", t.gain},
                     {"needed_pct", t.needed},
                     {"accepted", t.accepted},
                     {"parameters", parameters_json(t)}});
  rep["effects_tried"] = tried;
  rep["not_in_model"] = es.not_in_model;
  rep["effect_added"] = es.effect_added;
  rep["effect_parameters"] = es.effect_added == "none" ? nlohmann::json::object() : parameters_json(es.added);
  rep["error_before"] = before.error;
  rep["error_after"] = es.after.error;
  rep["error_scatter_before"] = before.scatter;
  rep["peak_error_before"] = before.peak_error;
  rep["peak_error_after"] = es.after.peak_error;
  if (d.curve_mode) {
    rep["before"] = curve_error_json(before.curve.front());
    rep["after"] = curve_error_json(es.after.curve.front());
  } else {
    rep["before"] = target_error_json(before.target.front());
    rep["after"] = target_error_json(es.after.target.front());
  }
  rep["metric"] =
      d.curve_mode
          ? "RMS of axial and lateral strain residuals at 40 stress levels (5-95 % of measured peak) "
            "over the measured peak strain, combined as sqrt((a^2 + l^2) / 2), percent; mean over seeds"
          : "mean |relative error| over the given key values, percent; mean over seeds";
}

}  // namespace

nlohmann::json run_loop(const LoopOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  LoopSetup st = setup_loop(opt);
  KeptLoopRunner runner(opt, st.data, st.out);
  runner.base = st.base;
  nlohmann::json rep = report_head(st, opt);

  // 1. Calibration to E, nu, peak and crack initiation (the targets the data gives).
  const int cal_taken = calibrate_for_loop(st, opt, runner, rep);
  write_file_atomic(st.out / "calibrated.toml", scenario_to_toml(runner.base));

  // The fit's keys and their calibrated values.
  FitKeys keys;
  for (const auto& sec : material_sections(st.base)) {
    keys.modulus.push_back(sec + ".Ec_GPa");
    keys.modulus.push_back(sec + ".pb_Ec_GPa");
    keys.strength.push_back(sec + ".pb_tensile_MPa");
    keys.strength.push_back(sec + ".pb_shear_MPa");
  }
  keys.strength.push_back("material.pb_tensile_std_MPa");
  keys.strength.push_back("material.pb_shear_std_MPa");
  for (const auto* v : {&keys.modulus, &keys.strength})
    for (const auto& k : *v) keys.base[k] = number_in_scenario(runner.base, k);

  // 2. Before: the calibrated model, no effect, its scales polished.
  const LoopEval before = polish_before(st.data, keys, opt.before_iterations, runner);
  Overrides polished;
  for (const auto* v : {&keys.modulus, &keys.strength})
    for (const auto& k : *v) polished.emplace_back(k, keys.base.at(k));
  runner.base = with_overrides(runner.base, polished, st.base.source + " (loop before)");
  write_file_atomic(st.out / "calibrated.toml", scenario_to_toml(runner.base));

  // Without an E in the data (DanBa's key values) the fit keeps the calibrated model's E: the
  // flaws must not soften the rock beyond its closure.
  if (!std::isfinite(st.data.meas.E)) {
    st.data.meas.E = before.feat.E;
    rep["E_held_at_calibrated_GPa"] = before.feat.E / 1e9;
  }

  // 3. Trace: the residual's region, component and shape; the candidates ranked.
  const ResidualTrace trace = trace_residual(st.data, before);
  rep["candidates"] = trace_json(trace, rep);
  rep["residual_region"] = trace.region;
  rep["residual_component"] = trace.component;
  rep["residual_signature"] = trace.shape;

  // 4. Add the best-ranked effect the model has; fit it; 5. keep it if it beats the scatter.
  EffectSearchSettings ss;
  ss.mean_radius = 0.5 * st.base.specimen.rmin * (1.0 + st.base.specimen.rmax_over_rmin);
  ss.joints = st.base.joints.enabled;
  ss.joint_dip_deg = st.base.joints.dip_deg;
  ss.fit_iterations = opt.fit_iterations;
  ss.seeds = opt.seeds;
  ss.max_runs = opt.max_runs;
  const EffectSearch es = search_effects(st.data, keys, before, trace, ss, runner);
  effects_json(st.data, before, es, rep);
  rep["fit_log"] = runner.log;
  rep["runs"] = runner.runs();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  rep["wall_time_s"] = wall;
  write_file_atomic(st.out / "loop-report.json", rep.dump(2) + "\n");

  const std::string title = st.input.filename().string() + ": error " + format_number("%.1f", before.error) +
                            " % -> " + format_number("%.1f", es.after.error) + " % (" + es.effect_added +
                            "), peak error " + format_number("%+.1f", before.peak_error) + " -> " +
                            format_number("%+.1f", es.after.peak_error) + " %";
  const bool added = es.effect_added != "none";
  // When nothing was kept, the figure shows the best rejected fit, labelled so.
  const LoopEval* shown = added ? &es.after : (es.have_rejected ? &es.best_rejected : &before);
  write_curve_csv(st.out / "before_seed1.csv", before.series.front());
  write_curve_csv(st.out / "after_seed1.csv", shown->series.front());
  write_loop_figure(st.data, before, *shown, added || !es.have_rejected, st.out, title);
  if (opt.progress)
    std::printf(
        "loop: error %.2f %% -> %.2f %% (%s); peak error %+.2f %% -> %+.2f %%; %d runs (%d of them "
        "taken from the kept runs), %.0f s; %s\n",
        before.error, es.after.error, es.effect_added.c_str(), before.peak_error, es.after.peak_error,
        runner.runs(), runner.taken() + cal_taken, wall, (st.out / "loop-report.json").string().c_str());
  return rep;
}

namespace {

/// A curve the loop wrote (write_curve_csv) read back as samples.
std::vector<Sample> read_curve_csv(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw ScenarioError("loop --replot: cannot open '" + file.string() + "'");
  std::string line;
  std::getline(in, line);
  if (line != "axial_strain,lateral_strain,axial_stress_MPa")
    throw ScenarioError(file.string() +
                        ":1: not a loop curve (axial_strain,lateral_strain,axial_stress_MPa)");
  std::vector<Sample> out;
  for (int n = 2; std::getline(in, line); ++n) {
    Sample x;
    double mpa = 0.0;
    if (std::sscanf(line.c_str(), "%lf,%lf,%lf", &x.axial_strain, &x.lateral_strain, &mpa) != 3)
      throw ScenarioError(file.string() + ":" + std::to_string(n) + ": expected three numbers");
    x.axial_stress = mpa * 1e6;
    out.push_back(x);
  }
  if (out.size() < 3) throw ScenarioError(file.string() + ": fewer than three rows");
  return out;
}

}  // namespace

void replot_loop(const std::filesystem::path& dir) {
  const std::filesystem::path report = dir / "loop-report.json";
  std::ifstream in(report);
  if (!in) throw ScenarioError("loop --replot: no loop report at '" + report.string() + "'");
  nlohmann::json rep;
  try {
    rep = nlohmann::json::parse(in);
    const std::filesystem::path input = rep.at("input").get<std::string>();
    const bool curve_mode = rep.at("mode").get<std::string>() == "measured curve";
    const LoopData data =
        curve_mode ? loop_data(read_shared_dataset(input)) : loop_data(read_key_targets(input));
    const LoopEval before = score_evaluation(data, "before", {}, {read_curve_csv(dir / "before_seed1.csv")});
    const LoopEval after = score_evaluation(data, "after", {}, {read_curve_csv(dir / "after_seed1.csv")});
    const std::string added = rep.at("effect_added").get<std::string>();
    bool rejected = false;  // the figure's "after" is the best rejected fit
    for (const auto& t : rep.at("effects_tried")) rejected = rejected || !t.at("accepted").get<bool>();
    const std::string title =
        input.filename().string() + ": error " + format_number("%.1f", rep.at("error_before").get<double>()) +
        " % -> " + format_number("%.1f", rep.at("error_after").get<double>()) + " % (" + added +
        "), peak error " + format_number("%+.1f", rep.at("peak_error_before").get<double>()) + " -> " +
        format_number("%+.1f", rep.at("peak_error_after").get<double>()) + " %";
    write_loop_figure(data, before, after, added != "none" || !rejected, dir, title);
  } catch (const nlohmann::json::exception& e) {
    throw ScenarioError(report.string() + ": " + e.what());
  }
}

}  // namespace bpm2d
