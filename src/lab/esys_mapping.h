// A bpm2d specimen as ESyS-Particle 2.3.5 can hold it: its bonded pairs in groups of ESyS
// rotational bonds (RotBondPrms, one stiffness and one set of break forces per group), its
// linear contacts as ESyS's frictional contacts, its platens as ESyS walls. What maps exactly,
// what approximately and what not at all: src/lab/README.md, "Larger models".
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/world.h"

namespace bpm2d {

/// A specimen ESyS cannot take as mapped today (clumps, joint planes, flat joints, several
/// materials): the message says which.
class EsysMappingError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One group of ESyS rotational bonds (RotBondPrms with scaling off: absolute stiffnesses and
/// break forces, the same for every bond of the group; a bond breaks in ESyS when
/// Fn/fn_max + |Fs|/fs_max + |Mt|/mt_max + |Mb|/mb_max >= 1, Fn counted in tension only).
struct EsysBondGroup {
  int tag = 0;
  double kr = 0.0, ks = 0.0, kt = 0.0, kb = 0.0;  ///< N/m, N/m, N m/rad, N m/rad
  double fn_max = 0.0, fs_max = 0.0;              ///< N
  double mt_max = 0.0, mb_max = 0.0;              ///< N m
  std::size_t bonds = 0;
};

/// How a specimen maps, and how far the mapping is from the specimen it stands for.
struct EsysMapping {
  std::vector<EsysBondGroup> groups;
  /// Per intact parallel bond, in World::bonds order: the bond's a, b and group tag.
  std::vector<std::int32_t> bond_a, bond_b, bond_tag;
  double contact_kn = 0.0, contact_ks = 0.0, contact_mu = 0.0;  ///< the matrix's linear contact
  double density = 0.0;                                         ///< kg/m^3 (t = 1 m)
  /// Root mean square of (group value - bond's own value) over the mean value: normal stiffness,
  /// tensile break force, shear break force.
  double kr_rms = 0.0, fn_max_rms = 0.0, fs_max_rms = 0.0;
  /// ESyS rests a bond at r1 + r2; bpm2d at the distance at which it was installed. The gap
  /// (distance - r1 - r2) over the bond's radius at export: root mean square and largest.
  double gap_over_radius_rms = 0.0, gap_over_radius_max = 0.0;
};

/// Maps the World's bonded specimen: each intact parallel bond's stiffnesses kn_bar A, ks_bar A,
/// kn_bar I (bending; torsion the same, unused in 2D) and break forces sigma_c A, tau_c A,
/// sigma_c I / R_bar, in `stiffness_bins` x `strength_bins` x `shear_bins` groups (quantiles of
/// kn_bar A, of sigma_c A and of tau_c A, each drawn on its own; each group the mean of its
/// bonds). Throws EsysMappingError for what it cannot map.
EsysMapping map_to_esys(const World& w, int stiffness_bins = 2, int strength_bins = 16, int shear_bins = 16);

}  // namespace bpm2d
