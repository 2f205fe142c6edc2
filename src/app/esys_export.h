// `bpm2d export --engine esys`: a scenario's specimen, after genesis, as an ESyS-Particle 2.3.5
// model (specimen.geo, model.json and the driver bpm2d_esys.py) that loads it between platens as
// bpm2d's uniaxial test does; and `bpm2d import-results --engine esys`: the driver's output read
// back into bpm2d's series.csv and summary.json keys. The mapping: src/lab/README.md, "Larger
// models".
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "lab/esys_mapping.h"
#include "scenario/scenario.h"

namespace bpm2d {

struct EsysExportOptions {
  int workers = 2;  ///< ESyS worker processes (mpirun -np workers + 1: the master busy-waits)
  int stiffness_bins = 2, strength_bins = 16, shear_bins = 16;  ///< lab/esys_mapping.h
  double grain_stiffness = 1.0;                                 ///< EsysMapOptions::clump_stiffness_factor
  int tiles_x = 1, tiles_y = 1;  ///< a block of copies of the specimen (lab/specimen_block.h), for timing
};

/// Builds the scenario's specimen and writes DIR/specimen.geo, DIR/model.json and
/// DIR/bpm2d_esys.py (each atomically). Returns model.json's content. Throws InputError for a
/// specimen that does not map (lab/esys_mapping.h), ScenarioError for a test other than uniaxial
/// or platen friction.
nlohmann::json export_esys(const Scenario& s, const std::filesystem::path& dir, const EsysExportOptions& opt);

/// Reads DIR/esys_series.csv, DIR/bonds*.dat and DIR/model.json (an exported model that ran) and
/// writes DIR/series.csv and DIR/summary.json (and gives the test's samples and metrics in `test`) with
/// bpm2d's definitions (lab/metrics.h), so every bpm2d tool reads an ESyS run. Broken bonds are counted as
/// cracks of unknown type (cracks_tension holds them all, summary.json says so). Returns summary.json's
/// content. Throws InputError (lab/input_file.h) naming the file and line of what it cannot read.
nlohmann::json import_esys_results(const std::filesystem::path& dir, PlatenTestResult* test = nullptr);

/// The argument vector that runs an exported model in DIR with its workers (run_program,
/// app/subprocess.h: no shell), `extra` appended to the driver's arguments.
std::vector<std::string> esys_run_argv(const std::filesystem::path& dir, int workers,
                                       const std::vector<std::string>& extra = {});

/// `bpm2d export` and `bpm2d import-results`.
struct EsysArgs {
  std::string engine = "esys";
  std::string scenario;
  std::string out_dir;
  std::vector<std::string> assignments;
  EsysExportOptions opt;
  std::vector<int> tiles;  ///< --tiles NX,NY
  bool run = false;        ///< export --run: mpirun, import and bpm2d's own test, side by side
  std::string dir;         ///< import-results
};
CLI::App* add_export(CLI::App& app, EsysArgs& a);
int export_command(const EsysArgs& a);
CLI::App* add_import_results(CLI::App& app, EsysArgs& a);
int import_results_command(const EsysArgs& a);

}  // namespace bpm2d
