// The paper's calibration sequence (section 4.3), automatic:
//   1. Young's modulus with the strengths set high, by scaling the moduli; then Poisson's ratio by
//      the stiffness ratios; repeated until both hold (they interact a little).
//   2. Peak strength by scaling the mean strengths, with their standard deviations at zero.
//   3. Crack initiation (as a fraction of peak) by the standard deviation of the unclumped
//      strengths; 2 and 3 repeat, since a wider spread lowers the peak too.
// With a second orientation (a jointed model calibrated at two angles of its planes, as the paper's
// laboratory tested 0 and 90 degrees), steps 1 and 2 each alternate with the same step there: its
// E by its own modulus keys, its peak by its own strength keys.
// Each evaluation is the mean over seeds, made by the caller (app/calibrate.cpp: the scenario's
// keys set through the schema, runs side by side and kept). It stops when every target is within
// its tolerance or the run budget is spent, and says which target it could not reach.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "lab/experiment.h"

namespace bpm2d {

/// The summary keys a calibration can aim at, in a fixed order.
const std::vector<std::string>& calibration_targets();

/// The second orientation: its runs are the base with `at` set (joint.dip_deg), and its own key
/// groups reach its own targets (youngs_modulus_GPa by modulus_keys, peak_strength_MPa by
/// strength_keys). Which group goes with which orientation is the caller's choice: a group should
/// act mostly on its own orientation's number (DanBa: the joint planes' stiffness sets E across the
/// foliation and the matrix's along it; the matrix's strengths the peak across it, the planes' along).
/// Each second target is reached together with the same target at the base (E with E, the peak with
/// the peak); one without its base counterpart is only judged (calibration files refuse it).
struct SecondOrientation {
  Overrides at;
  std::vector<std::string> modulus_keys, strength_keys;
  std::map<std::string, double> targets, tolerance;  ///< by summary key; empty: no second orientation
};

struct CalibrationPlan {
  int seeds = 3;                 ///< seeds per evaluation
  int max_runs = 60;             ///< budget: runs over the whole calibration
  int iterations = 3;            ///< rounds of each step
  double elastic_strain = 1e-3;  ///< axial strain the elastic step loads to (no peak with high strengths)
  std::vector<std::string> modulus_keys, ratio_keys, strength_keys, std_keys;
  std::map<std::string, double> targets, tolerance;  ///< by summary key
  SecondOrientation second;
};

/// One evaluation of the sequence: the scales in force and what the runs gave.
struct CalibrationStep {
  std::string step;  ///< "elastic", "peak", "initiation" or "final"; "..., second" at the second orientation
  int runs = 0;      ///< runs so far, this evaluation's included
  double e_scale = 1.0, ratio_scale = 1.0, strength_scale = 1.0, std_fraction = 0.0;
  double second_e_scale = 1.0, second_strength_scale = 1.0;  ///< the second orientation's groups
  std::map<std::string, double>
      got;  ///< mean over seeds of each calibration target, at the step's orientation
};

struct CalibrationOutcome {
  bool reached = false;
  std::vector<std::string> unreached;
  std::map<std::string, double>
      achieved;          ///< final mean of every target ("second." before a second orientation's)
  Overrides parameters;  ///< final values of every key varied, in plan order
  int runs = 0;
  std::vector<CalibrationStep> log;
};

/// The mean over the plan's seeds of calibration_targets() for the base experiment with `set`
/// applied (a metric the runs lack: 0).
using CalibrationEvaluator = std::function<std::map<std::string, double>(const Overrides& set)>;

/// Runs the sequence from `start` (each varied key's value in the base experiment). `on_step`, if
/// given, sees each evaluation as it ends. An evaluation asked for again (the final check after a
/// step that hit its target) is taken from the earlier one: runs are deterministic.
CalibrationOutcome calibrate(const CalibrationPlan& plan, const std::map<std::string, double>& start,
                             const CalibrationEvaluator& evaluate,
                             const std::function<void(const CalibrationStep&)>& on_step = {});

}  // namespace bpm2d
