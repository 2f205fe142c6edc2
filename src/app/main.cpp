// bpm2d: a 2D bonded-particle model of rock. Subcommands: run, bench, keys, scenarios.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <iostream>

#include "app/bench.h"
#include "app/run.h"
#include "app/scenario_schema.h"

namespace {

using namespace bpm2d;

/// A path to a scenario file, or the name of a built-in one.
Scenario resolve_scenario(const std::string& arg) {
  if (arg.empty()) return builtin_scenario("biotite_ucs");
  if (std::filesystem::exists(arg)) return load_scenario_file(arg);
  if (arg.find('/') == std::string::npos && arg.find(".toml") == std::string::npos)
    return builtin_scenario(arg);
  throw ScenarioError("cannot open scenario file '" + arg + "'");
}

void print_report(const RunReport& r) {
  const Metrics& m = r.test.metrics;
  std::printf("particles %zu, bonds %zu, floaters %zu (genesis %.1f s)\n", r.genesis.particles,
              r.genesis.bonds, r.genesis.floaters, r.genesis_seconds);
  std::printf("test: %lld steps of %.3g s, stopped at %s (%.1f s)\n",
              static_cast<long long>(r.test.steps), r.test.dt, r.test.stop_reason.c_str(),
              r.test_seconds);
  if (r.test.kind == TestKind::Brazilian)
    std::printf("tensile strength %.2f MPa\n", r.test.tensile_strength / 1e6);
  else
    std::printf("E %.2f GPa, Poisson's ratio %.3f, peak %.2f MPa at axial strain %.4f %%\n",
                m.youngs_modulus / 1e9, m.poisson_ratio, m.peak_stress / 1e6, 100 * m.peak_strain);
  std::printf("crack initiation %.2f MPa (%.1f %% of peak), crack damage %.2f MPa (%.1f %%), "
              "volumetric reversal %.2f MPa\n",
              m.crack_initiation / 1e6, m.peak_stress > 0 ? 100 * m.crack_initiation / m.peak_stress : 0.0,
              m.crack_damage / 1e6, m.peak_stress > 0 ? 100 * m.crack_damage / m.peak_stress : 0.0,
              m.crack_damage_volumetric_2d / 1e6);
  std::printf("cracks: %lld tension, %lld shear\n", static_cast<long long>(m.cracks_tension),
              static_cast<long long>(m.cracks_shear));
  std::printf("outputs in %s\n", r.out_dir.string().c_str());
  if (!r.figure_note.empty()) std::fprintf(stderr, "bpm2d: warning: no figure: %s\n", r.figure_note.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bpm2d: a 2D bonded-particle simulator of rock (Potyondy & Cundall 2004 in the line of PFC2D)"};
  app.require_subcommand(1);

  auto* run = app.add_subcommand("run", "Run a scenario: genesis, the laboratory test, its measurements and outputs");
  std::string scenario_arg, out_dir;
  int threads = -1;
  long long seed = -1;
  bool quiet = false, no_figures = false;
  run->add_option("scenario", scenario_arg, "Scenario file, or a built-in name (default: biotite_ucs)");
  run->add_option("--out", out_dir, "Output folder (default: captures/<scenario name>)");
  run->add_option("--threads", threads, "OpenMP threads (default: the scenario's, 0 = all cores)")->check(CLI::NonNegativeNumber);
  run->add_option("--seed", seed, "Override the scenario's seed")->check(CLI::NonNegativeNumber);
  run->add_flag("--quiet", quiet, "No progress line");
  run->add_flag("--no-figures", no_figures, "Skip the PNG figure");

  auto* bench = app.add_subcommand("bench", "Benchmark: ns per particle-step on the 3,700- and 12,000-particle UCS specimens");
  BenchOptions bopt;
  bench->add_option("--steps", bopt.steps, "Timed steps per case")->check(CLI::PositiveNumber);
  bench->add_option("--rmin-mm", bopt.rmin_mm, "Specimen Rmin values (mm)");

  auto* keys = app.add_subcommand("keys", "Print every scenario key (Markdown)");
  auto* list = app.add_subcommand("scenarios", "List the built-in scenarios");

  CLI11_PARSE(app, argc, argv);
  try {
    if (*run) {
      Scenario s = resolve_scenario(scenario_arg);
      if (threads >= 0) s.step.threads = threads;
      if (seed >= 0) s.seed = static_cast<std::uint64_t>(seed);
      RunOptions opt;
      opt.out_dir = out_dir;
      opt.progress = !quiet;
      opt.figures = !no_figures;
      std::printf("bpm2d run %s (%s)\n", s.name.c_str(), s.source.c_str());
      print_report(run_scenario(s, opt));
    } else if (*bench) {
      return run_bench(bopt);
    } else if (*keys) {
      std::cout << scenario_keys_markdown();
    } else if (*list) {
      for (const auto& [name, text] : embedded_scenarios()) std::printf("%.*s\n", static_cast<int>(name.size()), name.data());
    }
  } catch (const ScenarioError& e) {
    std::fprintf(stderr, "bpm2d: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bpm2d: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
