#include "lab/experiment.h"

#include "lab/summary.h"

namespace bpm2d {

PairRules pair_rules(const Experiment& e) {
  PairRules r;
  r.materials = {e.material};
  if (e.clumps.content > 0.0) r.materials.push_back(e.clump_material);
  r.joint = e.joint_material;
  r.clumps = e.clumps;
  r.joints = e.joints;
  return r;
}

GenesisReport build_specimen(World& world, const Experiment& e, const ProgressFn& progress,
                             const GenesisCheckpoint& checkpoint, const GenesisCursor* from) {
  GenesisReport rep =
      from ? resume_specimen(world, e.specimen, pair_rules(e), e.solver, e.seed, *from, progress, checkpoint)
           : generate_specimen(world, e.specimen, pair_rules(e), e.solver, e.wall, e.seed, progress,
                               checkpoint);
  finish_specimen(world, e.specimen, e.flaws, e.flat_joint, e.seed, progress, rep);
  return rep;
}

ExperimentResult run_experiment(World& world, const Experiment& e, const ProgressFn& progress,
                                const SampleObserver& observer) {
  ExperimentResult r;
  r.genesis = build_specimen(world, e, progress);
  r.test = run_platen_test(world, e.test, observer);
  return r;
}

nlohmann::json experiment_summary(const World& world, const Experiment& e, const GenesisReport& genesis,
                                  const PlatenTestResult& test, bool complete) {
  nlohmann::json summary = summary_json(world, test);
  // false: the run was interrupted and the test ends where it stopped (interrupt.h).
  summary["complete"] = complete;
  summary["scenario"] = e.name;
  // Against the values the scenario gives as references ([reference]): laboratory and paper.
  const ReferenceValues& ref = e.reference;
  const Metrics& m = test.metrics;
  nlohmann::json compared = nlohmann::json::object();
  auto compare = [&](const char* key, double reference, double model, const char* model_key) {
    if (reference > 0.0)
      compared[key] = {{"reference", reference}, {model_key, model}, {"difference", model - reference}};
  };
  compare("laboratory_peak_MPa", ref.lab_peak / 1e6, m.peak_stress / 1e6, "peak_strength_MPa");
  compare("laboratory_crack_initiation_over_peak", ref.lab_crack_initiation_over_peak,
          m.over_peak(m.crack_initiation), "crack_initiation_over_peak");
  compare("laboratory_crack_damage_over_peak", ref.lab_crack_damage_over_peak,
          m.over_peak(m.crack_damage_volumetric_2d), "volumetric_reversal_over_peak");
  compare("paper_crack_initiation_over_peak", ref.paper_crack_initiation_over_peak,
          m.over_peak(m.crack_initiation), "crack_initiation_over_peak");
  compare("paper_crack_damage_over_peak", ref.paper_crack_damage_over_peak, m.over_peak(m.crack_damage),
          "crack_damage_over_peak");
  if (!compared.empty()) summary["compared_with_reference"] = compared;
  summary["seed"] = e.seed;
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
  if (e.flaws.any())
    summary["genesis"]["flaws"] = {{"open_cracks", genesis.open_flaws},
                                   {"damaged_bonds", genesis.damaged_flaws},
                                   {"mean_aperture_um", genesis.mean_aperture * 1e6},
                                   {"bridged_normal_ratio", e.flaws.bridged_normal_ratio},
                                   {"conjugate", e.flaws.conjugate}};
  if (e.flat_joint.scope != FlatJointScope::None)
    summary["genesis"]["flat_joints"] = {{"interfaces", genesis.flat_joints},
                                         {"elements", e.flat_joint.elements}};
  return summary;
}

}  // namespace bpm2d
