// AVX2 helpers shared by the vector lanes (pair_lanes.cpp, body_lanes.cpp): loads, transposes
// and gathers, each a data movement or an exact operation (negation, absolute value), so the lanes
// compute what the scalar code computes. Functions that use them carry BPM2D_AVX2; the CPU is
// asked at run time (wanted()) before any is called.
#pragma once

#include <immintrin.h>

#include <cstddef>
#include <cstdint>

#include "core/vec2.h"

#define BPM2D_AVX2 __attribute__((target("avx2")))

namespace bpm2d::avx2 {

/// True when this CPU has AVX2 and the environment does not say BPM2D_SIMD=0.
bool wanted();

/// Rows r0..r3 of 4 doubles each become columns: r_j[i] <- r_i[j].
BPM2D_AVX2 inline void transpose4(__m256d& r0, __m256d& r1, __m256d& r2, __m256d& r3) {
  const __m256d t0 = _mm256_unpacklo_pd(r0, r1);  // r0[0] r1[0] r0[2] r1[2]
  const __m256d t1 = _mm256_unpackhi_pd(r0, r1);  // r0[1] r1[1] r0[3] r1[3]
  const __m256d t2 = _mm256_unpacklo_pd(r2, r3);
  const __m256d t3 = _mm256_unpackhi_pd(r2, r3);
  r0 = _mm256_permute2f128_pd(t0, t2, 0x20);
  r1 = _mm256_permute2f128_pd(t1, t3, 0x20);
  r2 = _mm256_permute2f128_pd(t0, t2, 0x31);
  r3 = _mm256_permute2f128_pd(t1, t3, 0x31);
}

/// Four records of 4 doubles at p[0], p[1], ... (stride in doubles) as four columns.
BPM2D_AVX2 inline void load4x4(const double* p, std::size_t stride, __m256d& c0, __m256d& c1, __m256d& c2,
                               __m256d& c3) {
  c0 = _mm256_loadu_pd(p);
  c1 = _mm256_loadu_pd(p + stride);
  c2 = _mm256_loadu_pd(p + 2 * stride);
  c3 = _mm256_loadu_pd(p + 3 * stride);
  transpose4(c0, c1, c2, c3);
}

/// The vectors p[idx[0..3]] as their x and y lanes.
BPM2D_AVX2 inline void gather_vec2(const Vec2* p, const std::int32_t* idx, __m256d& x, __m256d& y) {
  const __m128d p0 = _mm_loadu_pd(p[idx[0]].data());
  const __m128d p1 = _mm_loadu_pd(p[idx[1]].data());
  const __m128d p2 = _mm_loadu_pd(p[idx[2]].data());
  const __m128d p3 = _mm_loadu_pd(p[idx[3]].data());
  const __m256d t02 = _mm256_insertf128_pd(_mm256_castpd128_pd256(p0), p2, 1);
  const __m256d t13 = _mm256_insertf128_pd(_mm256_castpd128_pd256(p1), p3, 1);
  x = _mm256_unpacklo_pd(t02, t13);
  y = _mm256_unpackhi_pd(t02, t13);
}

BPM2D_AVX2 inline __m256d gather(const double* p, const std::int32_t* idx) {
  return _mm256_set_pd(p[idx[3]], p[idx[2]], p[idx[1]], p[idx[0]]);
}

/// gather_vec2 where idx[0..3] are i, i+1, i+2, i+3: two loads.
BPM2D_AVX2 inline void load_vec2_run(const Vec2* p, std::int32_t i, __m256d& x, __m256d& y) {
  const __m256d t01 = _mm256_loadu_pd(p[i].data());      // x0 y0 x1 y1
  const __m256d t23 = _mm256_loadu_pd(p[i + 2].data());  // x2 y2 x3 y3
  const __m256d t02 = _mm256_permute2f128_pd(t01, t23, 0x20), t13 = _mm256_permute2f128_pd(t01, t23, 0x31);
  x = _mm256_unpacklo_pd(t02, t13);
  y = _mm256_unpackhi_pd(t02, t13);
}

/// scatter_vec2 where idx[0..3] are i, i+1, i+2, i+3: two stores.
BPM2D_AVX2 inline void store_vec2_run(Vec2* p, std::int32_t i, __m256d x, __m256d y) {
  const __m256d t02 = _mm256_unpacklo_pd(x, y), t13 = _mm256_unpackhi_pd(x, y);
  _mm256_storeu_pd(p[i].data(), _mm256_permute2f128_pd(t02, t13, 0x20));
  _mm256_storeu_pd(p[i + 2].data(), _mm256_permute2f128_pd(t02, t13, 0x31));
}

BPM2D_AVX2 inline __m256d neg(__m256d a) { return _mm256_xor_pd(a, _mm256_set1_pd(-0.0)); }
BPM2D_AVX2 inline __m256d abs(__m256d a) { return _mm256_andnot_pd(_mm256_set1_pd(-0.0), a); }

/// The lanes x, y as the vectors p[idx[0..3]].
BPM2D_AVX2 inline void scatter_vec2(Vec2* p, const std::int32_t* idx, __m256d x, __m256d y) {
  const __m256d t02 = _mm256_unpacklo_pd(x, y);  // x0 y0 x2 y2
  const __m256d t13 = _mm256_unpackhi_pd(x, y);  // x1 y1 x3 y3
  _mm_storeu_pd(p[idx[0]].data(), _mm256_castpd256_pd128(t02));
  _mm_storeu_pd(p[idx[1]].data(), _mm256_castpd256_pd128(t13));
  _mm_storeu_pd(p[idx[2]].data(), _mm256_extractf128_pd(t02, 1));
  _mm_storeu_pd(p[idx[3]].data(), _mm256_extractf128_pd(t13, 1));
}

/// The lanes of a as p[idx[0..3]].
BPM2D_AVX2 inline void scatter(double* p, const std::int32_t* idx, __m256d a) {
  const __m128d lo = _mm256_castpd256_pd128(a), hi = _mm256_extractf128_pd(a, 1);
  _mm_store_sd(p + idx[0], lo);
  _mm_storeh_pd(p + idx[1], lo);
  _mm_store_sd(p + idx[2], hi);
  _mm_storeh_pd(p + idx[3], hi);
}

}  // namespace bpm2d::avx2
