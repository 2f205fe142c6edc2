// Four or eight pairs at once in vector lanes (World::sweep_interactions): the contact sweep's linear
// contacts, and the bonded pairs' linear contact with its parallel bond.
//
// The lanes do exactly the scalar operations of pair_kinematics, linear_contact and
// parallel_bond, one per lane in the same order (sums, products, one division, one square root,
// selects for the branches; no fused multiply-add, as everywhere: -ffp-contract=off), so every
// result is the scalar one bit for bit. What the lanes do not do they hand back: a group in which
// a bond breaks this step or softens (ParallelBond::softening > 0) is left untouched and the caller
// runs its four pairs through the scalar laws. The CPU is asked once whether it has AVX-512 or
// AVX2: the kernels then take eight or four pairs a vector (pair_lanes_kernels.h, simd.h; the
// interface stays in groups of four, and a vector of eight hands back both its groups). Without
// either, or with BPM2D_SIMD=0 in the environment, or World::set_vector_kernels(false), every pair
// takes the scalar path; BPM2D_SIMD=avx2 keeps the lanes at four (tests/test_determinism.cpp
// compares all three). Contacts never hand back.
#pragma once

#include <cstdint>

#include "core/linear_contact.h"
#include "core/parallel_bond.h"
#include "core/vec2.h"

namespace bpm2d {

/// One side of an interaction's result, as the body sweep gathers it: the force on the particle
/// and its moment. 32 bytes (Vec2 is 16-byte aligned), written whole by the lanes.
struct ForceSlot {
  Vec2 f{0.0, 0.0};
  double m = 0.0;
};

/// What every pair sweep reads of the particles, and the slots it writes.
struct PairParticles {
  const Vec2* x = nullptr;
  const Vec2* v = nullptr;
  const double* w = nullptr;
  const double* r = nullptr;
  double dt = 0.0;
  ForceSlot* slots = nullptr;
  /// Write the slots with non-temporal stores (the lanes end with a store fence): for slots too
  /// many for the caches, which the body sweep reads back from memory anyway; the same values.
  bool stream = false;
};

/// What the bonded-pair sweep reads and writes (World::bonds).
struct ParallelBondArrays {
  PairParticles p;
  const std::int32_t* a = nullptr;
  const std::int32_t* b = nullptr;
  const ParallelBond* law = nullptr;
  ParallelBondState* state = nullptr;
  const LinearContact* contact = nullptr;
  double* contact_fs = nullptr;
  double* contact_fn = nullptr;
  const std::uint8_t* intact = nullptr;
  /// Bond k writes its A side to p.slots[slot_of[2k]], its B side to p.slots[slot_of[2k + 1]].
  const std::int32_t* slot_of = nullptr;
};

/// What the contact sweep reads and writes (World::contacts).
struct ContactArrays {
  PairParticles p;
  const std::int32_t* a = nullptr;
  const std::int32_t* b = nullptr;
  const LinearContact* law = nullptr;
  double* fs = nullptr;
  double* fn = nullptr;
  const std::int32_t* slot_of = nullptr;  ///< as ParallelBondArrays::slot_of
  /// True when every contact's slots, fs and fn hold what its last sweep wrote (no rebuild since)
  /// and every contact's kn is positive: then four pairs that are apart now and were apart then
  /// (fn and fs stored as +0) would write exactly what is there, and the lanes skip them.
  bool skip_apart = false;
};

/// Contacts 4 g0 .. 4 g1 - 1, four at a time, always done in the lanes.
using LinearContactsX4 = void (*)(const ContactArrays& s, std::int64_t g0, std::int64_t g1);

/// The most groups of four pairs in one block of the lanes: one call of ParallelBondsX4, one
/// pass of kinematics then laws in the contact lanes.
inline constexpr int kPairBlock = 16;

/// Pairs k0 .. k0 + 4 groups - 1 (groups <= kPairBlock), four at a time: bit g of the
/// result is set when group g was not done in the lanes (an intact bond of the four breaks or
/// softens); nothing of that group was written and the caller runs its four through the scalar laws.
using ParallelBondsX4 = std::uint32_t (*)(const ParallelBondArrays& s, std::int64_t k0, int groups);

/// The widest lanes this CPU has and the environment allows, in doubles: 8 (AVX-512 F, VL and
/// DQ), 4 (AVX2, or BPM2D_SIMD=avx2 in the environment), or 0 (neither, or BPM2D_SIMD=0).
int pair_lane_width();

/// The lanes' kernels at `width` doubles (4 or 8), or nullptr when the CPU or the environment
/// does not allow that width (pair_lane_width) or width is 0. Every width gives the same bits.
ParallelBondsX4 parallel_bonds_x4(int width = pair_lane_width());
LinearContactsX4 linear_contacts_x4(int width = pair_lane_width());

}  // namespace bpm2d
