#include "app/run.h"

#include <chrono>
#include <cstdio>

#include "app/model.h"
#include "app/output.h"
#include "app/plot.h"
#include "app/progress.h"
#include "app/scenario_schema.h"

namespace bpm2d {

Scenario builtin_scenario(const std::string& name) {
  std::string names;
  for (const auto& [n, text] : embedded_scenarios()) {
    if (n == name) return load_scenario_string(std::string(text), "<builtin:" + name + ">");
    names += (names.empty() ? "" : ", ") + std::string(n);
  }
  throw ScenarioError("no built-in scenario '" + name + "' (built-in: " + names + ")");
}

GenesisReport build_specimen(World& world, const Scenario& s, const ProgressFn& progress) {
  return generate_specimen(world, s.genesis, pair_rules(s), s.step, s.wall, s.seed, progress);
}

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

RunReport run_scenario(const Scenario& s, const RunOptions& opt) {
  RunReport rep;
  rep.out_dir = !opt.out_dir.empty()       ? opt.out_dir
                : !s.output.dir.empty()    ? std::filesystem::path(s.output.dir)
                                           : std::filesystem::path("captures") / s.name;
  ProgressLine line(opt.progress && stderr_is_terminal());
  char buf[256];

  World world;
  auto t0 = std::chrono::steady_clock::now();
  rep.genesis = build_specimen(world, s, [&](std::string_view stage, double f) {
    std::snprintf(buf, sizeof buf, "%s: genesis %3.0f%% (%.*s)", s.name.c_str(), 100 * f,
                  static_cast<int>(stage.size()), stage.data());
    line.update(buf);
  });
  rep.genesis_seconds = seconds_since(t0);

  t0 = std::chrono::steady_clock::now();
  double peak = 0.0;
  rep.test = run_platen_test(world, s.test, s.loading, [&](const World& w, const Sample& smp) {
    peak = std::max(peak, smp.axial_stress);
    std::snprintf(buf, sizeof buf,
                  "%s: step %lld  strain %.4f%%  stress %.2f MPa (peak %.2f)  cracks %lld  %.0f s",
                  s.name.c_str(), static_cast<long long>(smp.step), 100 * smp.axial_strain,
                  smp.axial_stress / 1e6, peak / 1e6, static_cast<long long>(smp.cracks()),
                  seconds_since(t0));
    line.update(buf);
    return true;
  });
  rep.test_seconds = seconds_since(t0);
  line.finish();

  std::filesystem::create_directories(rep.out_dir);
  nlohmann::json summary = summary_json(world, rep.test);
  summary["scenario"] = s.name;
  summary["seed"] = s.seed;
  summary["genesis"] = {{"particles", rep.genesis.particles},
                        {"bonds", rep.genesis.bonds},
                        {"floaters", rep.genesis.floaters},
                        {"isotropic_stress_MPa", rep.genesis.isotropic_stress / 1e6},
                        {"porosity", rep.genesis.porosity},
                        {"steps", rep.genesis.steps}};
  write_file_atomic(rep.out_dir / "series.csv", series_csv(rep.test));
  write_file_atomic(rep.out_dir / "cracks.csv", cracks_csv(world));
  write_file_atomic(rep.out_dir / "scenario.toml", scenario_to_toml(s));
  // summary.json holds only what the scenario and seed determine (it is compared bit for bit);
  // wall-clock times go to timing.json.
  write_file_atomic(rep.out_dir / "summary.json", summary.dump(2) + "\n");
  nlohmann::json timing = {{"genesis_seconds", rep.genesis_seconds},
                           {"test_seconds", rep.test_seconds},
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
  }
  return rep;
}

}  // namespace bpm2d
