// Small scenarios the determinism and checkpoint tests share.
#pragma once

#include "app/run.h"

namespace bpm2d::test {

/// The calibrated DanBa model cut down to a 10 x 20 mm specimen (about 470 particles).
inline Scenario small_danba() {
  Scenario s = builtin_scenario("danba_calibrated_sample1_ucs");
  s.specimen.width = 0.010;
  s.specimen.height = 0.020;
  s.clumps.radius = 0.6e-3;
  s.clumps.radius_spread = 0.2e-3;
  s.timeline.clear();
  return s;
}

/// The same with every law at once: body scaling, as the calibrated files run, joint planes as
/// smooth joints, flat joints in the matrix, flaws and platen friction.
inline Scenario small_danba_every_law() {
  Scenario s = small_danba();
  s.solver.body_scaling = true;
  s.joints.smooth = true;
  s.flat_joint.scope = FlatJointScope::Matrix;
  s.flaws.open_fraction = 0.05;
  s.flaws.damage_fraction = 0.02;
  s.test.platen_friction = 0.3;
  return s;
}

}  // namespace bpm2d::test
