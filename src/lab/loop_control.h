// The loop's steps after calibration (app/loop.h gives the whole loop): the calibrated model
// polished by the fit's own scale steps (before), the residual traced to the candidate effects,
// and the best-ranked effect the particle model has added, fitted and kept only when it lowers
// the error by more than the scatter between seeds.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "lab/loop_fit.h"

namespace bpm2d {

/// The runs the loop's steps ask for: one evaluation of a set over the seeds (app/loop.cpp runs
/// them side by side, keeps and logs them), and the count of runs made so far.
class LoopRunner {
 public:
  virtual ~LoopRunner() = default;
  virtual LoopEval evaluate(const Overrides& set, const std::string& label) = 0;
  virtual int runs() const = 0;
};

/// Step 2: the calibrated model with no effect, its moduli and strength scales polished over
/// `iterations` evaluations by the steps the effect fit takes (so that before and after get the
/// same care). The best scales are folded into `keys.base`.
LoopEval polish_before(const LoopData& data, FitKeys& keys, int iterations, LoopRunner& runner);

/// Step 3: the residual's region, component and shape, and the candidate effects ranked.
struct ResidualTrace {
  std::string region, component, shape;
  std::vector<Candidate> ranking;
  bool has_decomposition = false;  ///< curve mode: the residual's decomposition below
  ResidualDiagnosis decomposition;
};
ResidualTrace trace_residual(const LoopData& data, const LoopEval& before);

/// What the effect search needs of the specimen and the budget.
struct EffectSearchSettings {
  double mean_radius = 0.0;  ///< m, the specimen's mean particle radius
  bool joints = false;       ///< the specimen has joint planes, dipping at joint_dip_deg
  double joint_dip_deg = 0.0;
  int fit_iterations = 6;  ///< evaluations of each candidate effect
  int seeds = 2;           ///< per evaluation
  int max_runs = 80;       ///< budget over the whole loop
};

/// One effect fitted: its best evaluation's numbers and whether it was kept.
struct EffectTrial {
  std::string effect, from_candidate, form;
  double error = 0.0, scatter = 0.0, peak_error = 0.0, gain = 0.0, needed = 0.0;
  bool accepted = false;
  std::vector<std::pair<std::string, double>> parameters;  ///< flaws keys without "flaws.", scales
  bool conjugate = false;                                  ///< two crack sets
};

/// Steps 4 and 5.
struct EffectSearch {
  LoopEval after;  ///< the effect kept, else `before`
  std::string effect_added = "none";
  EffectTrial added;  ///< when one was added
  std::vector<EffectTrial> tried;
  std::vector<std::string> not_in_model;  ///< ranked candidates the particle model has no effect for
  bool have_rejected = false;             ///< best_rejected holds the best fit not kept
  LoopEval best_rejected;
};
EffectSearch search_effects(const LoopData& data, const FitKeys& keys, const LoopEval& before,
                            const ResidualTrace& trace, const EffectSearchSettings& settings,
                            LoopRunner& runner);

}  // namespace bpm2d
