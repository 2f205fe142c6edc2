// Specimen genesis, the Potyondy & Cundall (2004, section 3.1) procedure:
//   1. a walled box; particles at half size at random non-overlapping positions, radii uniform in
//      [Rmin, Rmax] scaled so that the solid area gives the target porosity;
//   2. radius expansion to full size in stages, frictionless, cycling to equilibrium;
//   3. isotropic stress installation: all radii scaled until the wall stress is the target;
//   4. floater elimination: a particle with fewer than min_contacts contacts grows until it touches
//      that many neighbours (at most by half its radius);
//   5. parallel bonds between all pairs in contact or within bond_gap_ratio * min(RA, RB);
//   6. (disk) particles outside the disk removed; walls removed; relaxation to equilibrium.
#pragma once

#include <cstdint>
#include <functional>
#include <string_view>

#include "core/flaws.h"
#include "core/settings.h"
#include "core/world.h"

namespace bpm2d {

struct GenesisReport {
  std::size_t particles = 0;
  std::size_t bonds = 0;
  std::size_t floaters = 0;           ///< particles still below min_contacts after elimination
  std::size_t loose_removed = 0;      ///< unbonded grains that stood out of the top or bottom, removed
  double isotropic_stress = 0.0;      ///< Pa, measured before bonding
  double porosity = 0.0;              ///< of the box before bonding (overlaps not subtracted)
  std::int64_t steps_expansion = 0;   ///< cycles spent in radius expansion
  std::int64_t steps_isotropic = 0;   ///< in installing the isotropic stress
  std::int64_t steps_relaxation = 0;  ///< in the relaxation after bonding (and after flaws)
  /// Cycles spent in genesis, all stages.
  std::int64_t steps() const { return steps_expansion + steps_isotropic + steps_relaxation; }
  /// Bonds that broke in the final relaxation (after bonding, before the test): not in the test's
  /// crack log, which starts empty; `bonds` counts the intact ones after it.
  std::size_t relaxation_breaks = 0;
  double clumped_fraction = 0.0;  ///< of the solid area
  std::size_t clumps = 0;
  std::size_t joint_planes = 0;
  std::size_t open_flaws = 0;     ///< bonds made open cracks (flaws.h), 0 without [flaws]
  std::size_t damaged_flaws = 0;  ///< bonds broken as random damage
  double mean_aperture = 0.0;     ///< m, of the open cracks
  std::size_t flat_joints = 0;    ///< bonds made flat joints (flat_joint.h), 0 without [flat_joint]
};

/// Called with a stage name and a fraction in [0, 1] of genesis done.
using ProgressFn = std::function<void(std::string_view stage, double fraction)>;

/// Removes the grains with no intact bond and no clump that stand above or below the bonded ones,
/// where the platens go (genesis does this last). Returns how many went; a specimen without any is left
/// untouched.
std::size_t remove_protruding_loose_grains(World& world);

/// Estimated particle count for a box of the given area.
std::size_t estimate_particle_count(const SpecimenSettings& g);

/// Where a genesis stands between two of its long stages (a radius-expansion stage or an
/// isotropic-stress iteration done), with what it has counted: with the World's bytes
/// (core/checkpoint.h), what a genesis needs to go on bit for bit.
struct GenesisCursor {
  int stage = 0;  ///< 1: expansion stage `index` (1-5) done; 2: isotropic iteration `index` done
  int index = 0;
  double modulus = 0.0, sigma = 0.0;  ///< the isotropic stage's secant estimate and wall stress
  GenesisReport rep;                  ///< the steps counted so far
};
/// Called at each such point (a caller writes a checkpoint there, or not).
using GenesisCheckpoint = std::function<void(const World&, const GenesisCursor&)>;

/// Builds the specimen into an empty World. rules.materials[0] is the matrix; with clumps
/// (rules.clumps.content > 0) rules.materials[1] is the clump material; with rules.joints.enabled
/// the joint planes cut the specimen (genesis steps 5a-5b: clumps grown and planes placed after
/// floater elimination, before bonding, so every bond gets the properties of what it joins).
GenesisReport generate_specimen(World& world, const SpecimenSettings& g, const PairRules& rules,
                                const SolverSettings& step, const WallSettings& wall, std::uint64_t seed,
                                const ProgressFn& progress = {}, const GenesisCheckpoint& checkpoint = {});
/// Goes on with a genesis from a cursor it gave its checkpoint callback, in the World restored
/// from that point's bytes (rules set as for generate_specimen): the same specimen bit for bit.
GenesisReport resume_specimen(World& world, const SpecimenSettings& g, const PairRules& rules,
                              const SolverSettings& step, std::uint64_t seed, const GenesisCursor& from,
                              const ProgressFn& progress = {}, const GenesisCheckpoint& checkpoint = {});
/// A plain bonded assembly of one material.
GenesisReport generate_specimen(World& world, const SpecimenSettings& g, const MaterialSettings& material,
                                const SolverSettings& step, const WallSettings& wall, std::uint64_t seed,
                                const ProgressFn& progress = {});

/// The specimen's last touches after generate_specimen or resume_specimen: flaws (flaws.h; open
/// cracks and random damage, then the specimen settles again, its velocities zeroed and its crack
/// log cleared), and flat joints (flat_joint.h) taking over the settled bonds and contacts with
/// their forces. Each adds its counts to `rep`; without [flaws] or [flat_joint] nothing changes.
void finish_specimen(World& world, const SpecimenSettings& g, const FlawSettings& flaws,
                     const FlatJointSettings& flat_joint, std::uint64_t seed, const ProgressFn& progress,
                     GenesisReport& rep);

/// Cycles until the unbalanced-force ratio (measured as `measure` says) falls below `ratio`
/// (checked every `every` steps) or max_steps pass. Returns the steps taken. `between`, if
/// given, is called at each check (a progress line, or a caller's stop request thrown from it).
std::int64_t cycle_to_equilibrium(World& world, EquilibriumMeasure measure, double ratio,
                                  std::int64_t max_steps, std::int64_t every = 200,
                                  const std::function<void()>& between = {});

}  // namespace bpm2d
