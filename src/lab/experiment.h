// An experiment: the specimen, its materials, the solver and the laboratory test, with the values
// measured elsewhere that its results are compared with. It is the physics part of a scenario
// (app/scenario.h adds the output folder, the pictures and the timeline), and what every laboratory
// procedure (studies, calibration, the loop with measured data) varies and runs.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "core/flaws.h"
#include "core/genesis.h"
#include "core/pair_properties.h"
#include "core/settings.h"
#include "lab/platen_test.h"
#include "lab/settings.h"

namespace bpm2d {

/// [reference]: values measured elsewhere that summary.json compares the run with (0: not given).
struct ReferenceValues {
  double lab_peak = 0.0;                        ///< Pa, the laboratory's peak strength
  double lab_crack_initiation_over_peak = 0.0;  ///< the laboratory's crack initiation / peak
  double lab_crack_damage_over_peak =
      0.0;  ///< the laboratory's crack damage / peak (volumetric strain reversal)
  double paper_crack_initiation_over_peak = 0.0;  ///< the paper's PFC2D crack initiation / peak
  double paper_crack_damage_over_peak = 0.0;      ///< the paper's PFC2D crack damage / peak (crack count)
};

struct Experiment {
  std::string name = "scenario";
  std::string description;
  std::uint64_t seed = 1;
  MaterialSettings material;        ///< [material]: the unclumped (matrix, mica) set
  MaterialSettings clump_material;  ///< [clump_material]: the clumped (quartz, clp_) set
  MaterialSettings joint_material;  ///< [joint_material]: the joint-plane (j_) set
  ClumpSettings clumps;             ///< [clump]
  JointSettings joints;             ///< [joint]
  FlawSettings flaws;               ///< [flaws]: pre-existing open cracks and damage (issue #5)
  FlatJointSettings flat_joint;  ///< [flat_joint]: flat-joint interfaces instead of bonds (not in the paper)
  SpecimenSettings specimen;     ///< [specimen]
  SolverSettings solver;         ///< [solver]
  WallSettings wall;             ///< [wall]
  TestSettings test;             ///< [test]
  ReferenceValues reference;     ///< [reference]
};

/// Keys set to numbers in the keys' units ("material.pb_tensile_MPa" = 40): how a laboratory
/// procedure varies an experiment (the app sets them through the scenario schema, with a file's
/// checks on each value).
using Overrides = std::vector<std::pair<std::string, double>>;

/// The pair rules (materials, clumps, joints) of an experiment, as genesis and the World take them.
PairRules pair_rules(const Experiment& e);

/// Builds the specimen of an experiment (genesis, flaws, flat joints), from the start or, with
/// `from`, from a checkpoint inside genesis (core/genesis.h resume_specimen).
GenesisReport build_specimen(World& world, const Experiment& e, const ProgressFn& progress = {},
                             const GenesisCheckpoint& checkpoint = {}, const GenesisCursor* from = nullptr);

/// What one experiment gave: its specimen's genesis and its test.
struct ExperimentResult {
  GenesisReport genesis;
  PlatenTestResult test;
};

/// Builds the specimen into `world` and runs the test on it. `progress` is called during genesis
/// and `observer` after every sample of the test (false stops it), so a caller can stop either
/// by throwing. Throws TestFailed (lab/platen_test.h) as run_platen_test does.
ExperimentResult run_experiment(World& world, const Experiment& e, const ProgressFn& progress = {},
                                const SampleObserver& observer = {});

/// summary.json of a run: summary_json (lab/summary.h) plus the experiment's name and seed, its
/// comparison with the reference values, and the genesis report. `complete` false: the test ended
/// early (an interrupt) and the summary describes it up to there.
nlohmann::json experiment_summary(const World& world, const Experiment& e, const GenesisReport& genesis,
                                  const PlatenTestResult& test, bool complete = true);

}  // namespace bpm2d
