#include "core/pair_lanes.h"

#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <cstring>

#include "core/avx2.h"
#include "core/simd.h"

namespace bpm2d {

static_assert(sizeof(ForceSlot) == 32 && offsetof(ForceSlot, m) == 16, "a slot is stored as 4 doubles");
static_assert(sizeof(LinearContact) == 4 * sizeof(double), "a contact is loaded as 4 doubles");
static_assert(sizeof(ParallelBond) == 8 * sizeof(double), "a bond is loaded as 8 doubles");
static_assert(sizeof(ParallelBondState) == 4 * sizeof(double), "a bond state is loaded as 4 doubles");
static_assert(sizeof(Vec2) == 2 * sizeof(double), "a vector is loaded as 2 doubles");
// The lanes name the fields by their place in the record (load4x4): keep these orders.
static_assert(offsetof(LinearContact, ks) == 8 && offsetof(LinearContact, mu) == 16 &&
              offsetof(LinearContact, gap) == 24);
static_assert(offsetof(ParallelBond, ks) == 8 && offsetof(ParallelBond, radius) == 16 &&
              offsetof(ParallelBond, area) == 24 && offsetof(ParallelBond, inertia) == 32 &&
              offsetof(ParallelBond, sigma_c) == 40 && offsetof(ParallelBond, tau_c) == 48 &&
              offsetof(ParallelBond, softening) == 56);
static_assert(offsetof(ParallelBondState, fs) == 8 && offsetof(ParallelBondState, m) == 16 &&
              offsetof(ParallelBondState, damage) == 24);

namespace {

// The kernels at both widths (pair_lanes_kernels.h): four doubles a vector for CPUs with AVX2,
// eight for those with AVX-512 (the same operations lane by lane, so the same bits).
namespace lanes4 {
using VW = simd::V4;
#define BPM2D_LANES BPM2D_AVX2
#include "core/pair_lanes_kernels.h"
#undef BPM2D_LANES
}  // namespace lanes4

// GCC 12 takes the self-initialised _mm512_undefined_pd() inside some AVX-512 intrinsics (the
// insertion of a half, the square root) for an uninitialised read.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
namespace lanes8 {
using VW = simd::V8;
#define BPM2D_LANES BPM2D_AVX512
#include "core/pair_lanes_kernels.h"
#undef BPM2D_LANES
}  // namespace lanes8
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

}  // namespace

int pair_lane_width() {
  static const int width = [] {
    if (!avx2::wanted()) return 0;
    const char* env = std::getenv("BPM2D_SIMD");
    if (env != nullptr && std::strcmp(env, "avx2") == 0) return 4;
    __builtin_cpu_init();
    const bool avx512 = __builtin_cpu_supports("avx512f") != 0 && __builtin_cpu_supports("avx512vl") != 0 &&
                        __builtin_cpu_supports("avx512dq") != 0;
    return avx512 ? 8 : 4;
  }();
  return width;
}

ParallelBondsX4 parallel_bonds_x4(int width) {
  if (width > pair_lane_width()) return nullptr;
  return width == 8 ? &lanes8::parallel_bonds_lanes : width == 4 ? &lanes4::parallel_bonds_lanes : nullptr;
}

LinearContactsX4 linear_contacts_x4(int width) {
  if (width > pair_lane_width()) return nullptr;
  return width == 8 ? &lanes8::linear_contacts_lanes : width == 4 ? &lanes4::linear_contacts_lanes : nullptr;
}

}  // namespace bpm2d
