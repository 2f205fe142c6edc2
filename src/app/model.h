// The pair rules (materials, clumps, joints) of a scenario, as genesis and the World take them.
#pragma once

#include "app/scenario.h"
#include "core/pair_properties.h"

namespace bpm2d {

inline PairRules pair_rules(const Scenario& s) {
  PairRules r;
  r.materials = {s.material};
  if (s.clumps.content > 0.0) r.materials.push_back(s.clump_material);
  r.joint = s.joint_material;
  r.clumps = s.clumps;
  r.joints = s.joints;
  return r;
}

}  // namespace bpm2d
