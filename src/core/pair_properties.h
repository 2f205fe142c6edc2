// Which properties a pair gets, by what it joins (paper sections 2.3 and 3; PHYSICS.md):
//   - two unclumped particles: the matrix (mica) set;
//   - two particles of different clumps: the clump (quartz, clp_) set;
//   - a clump particle and an unclumped one: the interface rules (ClumpSettings);
//   - a pair separated by a joint plane (by default only between unclumped particles, the paper's
//     "the rest unclumped particles were divided by joint planes"): the joint (j_) set.
// Members of one clump form no pair at all (a clump is rigid and cannot break).
#pragma once

#include <cstdint>
#include <vector>

#include "core/kinds.h"
#include "core/linear_contact.h"
#include "core/parallel_bond.h"
#include "core/random.h"
#include "core/settings.h"

namespace bpm2d {

/// The particle attributes a pair rule reads.
struct PairEnds {
  double ra = 0.0, rb = 0.0;
  std::int32_t mat_a = 0, mat_b = 0;  ///< material index: 0 matrix, 1 clump
  std::int32_t clump_a = -1, clump_b = -1;
  std::int32_t layer_a = -1, layer_b = -1;
};

struct PairRules {
  std::vector<MaterialSettings> materials;  ///< [0] matrix, [1] clump (if any)
  MaterialSettings joint;                   ///< joint-plane set (used when joints.enabled)
  ClumpSettings clumps;
  JointSettings joints;

  /// ContactKind of a pair (Matrix, ClumpInterface or Joint).
  ContactKind kind(const PairEnds& e) const;
  /// The linear contact law of a pair; kn_a, ks_a are the particles' own stiffnesses (2 t Ec).
  LinearContact contact(const PairEnds& e, double kn_a, double kn_b, double ks_a, double ks_b) const;
  /// A new parallel bond with strengths drawn from the pair's distributions.
  ParallelBond bond(const PairEnds& e, Random& rng) const;
};

}  // namespace bpm2d
