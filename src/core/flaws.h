// Pre-existing flaws, made after genesis (issue #5: the effects a laboratory specimen has and a
// freshly bonded assembly lacks).
//
//  * Open microcracks (initial crack closure, Martin's region I): a fraction of the bonded pairs
//    lose their bond and get an aperture g drawn uniform in [0, aperture_max]; their linear
//    contact carries no load until the pair has closed by g (LinearContact::gap = U0 + g, U0 the
//    pair's overlap when the flaw is made). Pairs are drawn without replacement with weight
//    |cos(theta - normal)|^concentration, theta the pair's centre-line angle from the loading
//    axis: concentration 0 is isotropic; a large one puts the cracks' normals near `normal_deg`
//    (0: crack planes perpendicular to the load, the foliation of the paper's sample 1).
//    With bridged_normal_ratio > 0 the bond stays, softened in its normal direction only.
//  * Random damage: a further fraction of bonded pairs loses its bond with no aperture (closed,
//    unbonded, frictional contacts), drawn uniformly.
// Bonds inside a clump are never flaws (a clump is one rigid grain). Flaws are not cracks: the
// crack log stays empty. Deterministic from the seed.
#pragma once

#include <cstdint>

#include "core/world.h"

namespace bpm2d {

struct FlawSettings {
  double open_fraction = 0.0;  ///< fraction of eligible bonds made open cracks, [0, 1)
  double aperture_max = 1e-6;  ///< m, apertures uniform in [0, aperture_max]
  double normal_deg = 0.0;     ///< preferred crack normal, degrees from the loading (y) axis
  double concentration = 0.0;  ///< weight exponent on |cos|; 0 = isotropic
  /// true: two conjugate sets, normals about +normal_deg and -normal_deg (weight the larger of the
  /// two |cos|), symmetric about the loading axis; false: one set about normal_deg. The same for
  /// normal_deg 0 and 90.
  bool conjugate = false;
  double damage_fraction = 0.0;  ///< fraction of eligible bonds broken without aperture, [0, 1)
  /// 0: an open crack loses its bond. In (0, 1]: it stays bridged (asperities, cement): its bond
  /// keeps its shear stiffness and strengths, its normal stiffness (and so its bending) is scaled
  /// by this ratio, and its contact still waits for the aperture to close. Such a crack is
  /// compliant in normal and stiff in shear; closing under an inclined load it shortens the
  /// specimen across the load as well as along it (the negative apparent Poisson's ratio of
  /// cracked rock at low stress), where an unbridged one lets the rest widen it.
  double bridged_normal_ratio = 0.0;
  bool any() const { return open_fraction > 0.0 || damage_fraction > 0.0; }
};

struct FlawReport {
  std::size_t eligible = 0;  ///< bonded pairs not inside one clump
  std::size_t open = 0, damaged = 0;
  double mean_aperture = 0.0;  ///< m, over the open cracks
};

/// Makes the flaws in a bonded specimen (after genesis). Throws std::invalid_argument for a
/// fraction outside [0, 1) or fractions summing to 1 or more, or a negative aperture.
FlawReport apply_flaws(World& world, const FlawSettings& f, std::uint64_t seed);

}  // namespace bpm2d
