// A bpm2d specimen as ESyS-Particle 2.3.5 can hold it: its bonded pairs in groups of ESyS
// rotational bonds (RotBondPrms, one stiffness and one set of break forces per group), its
// linear contacts as ESyS's frictional contacts between particle tags, its platens as ESyS walls,
// its rigid clumps as grains of unbreakable bonds. What maps exactly, what approximately and what
// not at all: src/lab/README.md, "Larger models".
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/world.h"

namespace bpm2d {

/// A specimen ESyS cannot take as mapped today (smooth joints, flat joints, softening bonds, more
/// than a matrix and a clump material): the message says which.
class EsysMappingError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One group of ESyS rotational bonds (RotBondPrms with scaling off: absolute stiffnesses and
/// break forces, the same for every bond of the group; a bond breaks in ESyS when
/// Fn/fn_max + |Fs|/fs_max + |Mt|/mt_max + |Mb|/mb_max >= 1, Fn counted in tension only).
struct EsysBondGroup {
  int tag = 0;
  std::string kind;                               ///< matrix, clump interface, joint, clump member
  double kr = 0.0, ks = 0.0, kt = 0.0, kb = 0.0;  ///< N/m, N/m, N m/rad, N m/rad
  double fn_max = 0.0, fs_max = 0.0;              ///< N
  double mt_max = 0.0, mb_max = 0.0;              ///< N m
  std::size_t bonds = 0;
};

/// ESyS's frictional contact (RotFrictionPrms, scaling off) between particles tagged tag1 and
/// tag2 (createInteractionGroupTagged, either order).
struct EsysContactGroup {
  int tag1 = 0, tag2 = 0;
  double kn = 0.0, ks = 0.0, mu = 0.0;
};

struct EsysMapOptions {
  int stiffness_bins = 2, strength_bins = 16, shear_bins = 16;
  /// A clump's members are joined where their gap is below this ratio of the smaller radius
  /// (the specimen's bond_gap_ratio), by bonds of the clump material that never break.
  double clump_gap_ratio = 1e-3;
  /// The clumps' member bonds' stiffnesses as this many times the clump material's (1: quartz's
  /// own; larger comes closer to bpm2d's rigid clump, at a time step smaller by its square root).
  double clump_stiffness_factor = 1.0;
  double dt_safety = 0.8;  ///< ESyS's time step: this times the smallest sqrt(m / sum k)
};

/// How a specimen maps, and how far the mapping is from the specimen it stands for.
struct EsysMapping {
  std::vector<EsysBondGroup> groups;
  /// Every ESyS bond: the specimen's intact parallel bonds (World::bonds order), then the clumps'
  /// member bonds; its ends and group tag.
  std::vector<std::int32_t> bond_a, bond_b, bond_tag;
  std::size_t clump_bonds = 0;
  /// Per particle: bit 0 the material (0 matrix, 1 clump), bit 1 the parity of its band between
  /// joint planes (so that a contact across a plane joins two tags of different parity).
  std::vector<int> particle_tag;
  std::vector<double> tag_density;  ///< kg/m^3 (t = 1 m), by tag
  std::vector<EsysContactGroup> contacts;
  /// The specimen's pairs whose linear contact differs from their tags' group's (more than one
  /// law for a pair of tags): 0 when the tags say everything.
  std::size_t contact_mismatches = 0;
  /// Root mean square of (group value - bond's own value) over the mean value: normal stiffness,
  /// tensile break force, shear break force (the specimen's bonds; the clumps' members aside).
  double kr_rms = 0.0, fn_max_rms = 0.0, fs_max_rms = 0.0;
  /// ESyS rests a bond at r1 + r2; bpm2d at the distance at which it was installed. The gap
  /// (distance - r1 - r2) over the bond's radius at export: root mean square and largest.
  double gap_over_radius_rms = 0.0, gap_over_radius_max = 0.0;
  /// s: dt_safety times the smallest sqrt(mass / (the particle's bond and contact stiffnesses)),
  /// for ESyS's particles one by one (a clump is no rigid body there).
  double dt = 0.0;
};

/// Maps the World's bonded specimen: each intact parallel bond's stiffnesses kn_bar A, ks_bar A,
/// kn_bar I (bending; torsion the same, unused in 2D) and break forces sigma_c A, tau_c A,
/// sigma_c I / R_bar, grouped by bond kind and, within a kind, in stiffness x tensile x shear
/// quantile bins (a property the same for every bond of a kind gets one bin, and a kind whose
/// strengths are all the same spends all its bins on stiffness); each group the mean of its bonds. Throws
/// EsysMappingError for what it cannot map.
EsysMapping map_to_esys(const World& w, const EsysMapOptions& o = {});

}  // namespace bpm2d
