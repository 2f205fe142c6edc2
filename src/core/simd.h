// The pair lanes' vectors at two widths (pair_lanes.cpp): V4, four doubles in AVX2, and V8, eight
// doubles in AVX-512 (F, VL and DQ). The kernels are written once against either; every operation
// here is the IEEE one of the scalar laws lane by lane (sum, product, quotient, square root,
// comparison) or an exact data movement, so both widths compute the scalar results bit for bit.
// A mask is what a comparison gives: a vector of all-ones lanes in V4, a bit per lane in V8.
// V8's loads and stores of records are two of V4's, one per half.
#pragma once

#include <immintrin.h>

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "core/avx2.h"

#define BPM2D_AVX512 __attribute__((target("avx2,avx512f,avx512vl,avx512dq")))

namespace bpm2d::simd {

struct V4 {
  using D = __m256d;
  using M = __m256d;
  static constexpr int W = 4;
  BPM2D_AVX2 static D zero() { return _mm256_setzero_pd(); }
  BPM2D_AVX2 static D set1(double a) { return _mm256_set1_pd(a); }
  BPM2D_AVX2 static D add(D a, D b) { return _mm256_add_pd(a, b); }
  BPM2D_AVX2 static D sub(D a, D b) { return _mm256_sub_pd(a, b); }
  BPM2D_AVX2 static D mul(D a, D b) { return _mm256_mul_pd(a, b); }
  BPM2D_AVX2 static D div(D a, D b) { return _mm256_div_pd(a, b); }
  BPM2D_AVX2 static D sqrt(D a) { return _mm256_sqrt_pd(a); }
  BPM2D_AVX2 static D neg(D a) { return avx2::neg(a); }
  BPM2D_AVX2 static D abs(D a) { return avx2::abs(a); }
  template <int Pred>
  BPM2D_AVX2 static M cmp(D a, D b) {
    return _mm256_cmp_pd(a, b, Pred);
  }
  /// m ? b : a, lane by lane.
  BPM2D_AVX2 static D select(M m, D a, D b) { return _mm256_blendv_pd(a, b, m); }
  /// m ? a : +0.
  BPM2D_AVX2 static D keep(M m, D a) { return _mm256_and_pd(m, a); }
  BPM2D_AVX2 static M both(M a, M b) { return _mm256_and_pd(a, b); }
  BPM2D_AVX2 static M either(M a, M b) { return _mm256_or_pd(a, b); }
  BPM2D_AVX2 static bool any(M m) { return _mm256_movemask_pd(m) != 0; }
  BPM2D_AVX2 static M every() { return _mm256_castsi256_pd(_mm256_set1_epi64x(-1)); }
  /// Lanes whose byte flags[i] is not zero.
  BPM2D_AVX2 static M flags(const std::uint8_t* f) {
    std::uint32_t four;
    std::memcpy(&four, f, sizeof four);
    const __m256i iv = _mm256_cvtepu8_epi64(_mm_cvtsi32_si128(static_cast<int>(four)));
    return _mm256_castsi256_pd(_mm256_cmpgt_epi64(iv, _mm256_setzero_si256()));
  }
  /// Whether every bit of a and b is zero.
  BPM2D_AVX2 static bool zero_bits(D a, D b) {
    const __m256i ab = _mm256_or_si256(_mm256_castpd_si256(a), _mm256_castpd_si256(b));
    return _mm256_testz_si256(ab, ab) != 0;
  }
  BPM2D_AVX2 static D load(const double* p) { return _mm256_loadu_pd(p); }
  BPM2D_AVX2 static void store(double* p, D a) { _mm256_storeu_pd(p, a); }
  BPM2D_AVX2 static D gather(const double* p, const std::int32_t* idx) { return avx2::gather(p, idx); }
  BPM2D_AVX2 static void gather(const Vec2* p, const std::int32_t* idx, D& x, D& y) {
    avx2::gather_vec2(p, idx, x, y);
  }
  /// W records of 4 doubles, `stride` doubles apart, as four columns.
  BPM2D_AVX2 static void columns(const double* p, std::size_t stride, D& c0, D& c1, D& c2, D& c3) {
    avx2::load4x4(p, stride, c0, c1, c2, c3);
  }
  /// Four columns as W consecutive records of 4 doubles.
  BPM2D_AVX2 static void records(double* p, D c0, D c1, D c2, D c3) {
    avx2::transpose4(c0, c1, c2, c3);
    _mm256_storeu_pd(p, c0);
    _mm256_storeu_pd(p + 4, c1);
    _mm256_storeu_pd(p + 8, c2);
    _mm256_storeu_pd(p + 12, c3);
  }
  /// Pair j's forces as slots: B's (fx, fy, mb, ma) at slot so[2j + 1], A's (-fx, -fy, ma, mb)
  /// at so[2j] (ForceSlot: force, moment, then padding); stored, or streamed past the caches.
  template <bool Stream>
  BPM2D_AVX2 static void slots(const std::int32_t* so, double* base, D fx, D fy, D ma, D mb) {
    D b0 = fx, b1 = fy, b2 = mb, b3 = ma;
    avx2::transpose4(b0, b1, b2, b3);
    D a0 = neg(fx), a1 = neg(fy), a2 = ma, a3 = mb;
    avx2::transpose4(a0, a1, a2, a3);
    put<Stream>(base + 4 * static_cast<std::ptrdiff_t>(so[0]), a0);
    put<Stream>(base + 4 * static_cast<std::ptrdiff_t>(so[1]), b0);
    put<Stream>(base + 4 * static_cast<std::ptrdiff_t>(so[2]), a1);
    put<Stream>(base + 4 * static_cast<std::ptrdiff_t>(so[3]), b1);
    put<Stream>(base + 4 * static_cast<std::ptrdiff_t>(so[4]), a2);
    put<Stream>(base + 4 * static_cast<std::ptrdiff_t>(so[5]), b2);
    put<Stream>(base + 4 * static_cast<std::ptrdiff_t>(so[6]), a3);
    put<Stream>(base + 4 * static_cast<std::ptrdiff_t>(so[7]), b3);
  }
  /// One slot's four doubles (two 16-byte non-temporal stores when streamed: a slot is 16-byte
  /// aligned).
  template <bool Stream>
  BPM2D_AVX2 static void put(double* at, D v) {
    if constexpr (Stream) {
      _mm_stream_pd(at, _mm256_castpd256_pd128(v));
      _mm_stream_pd(at + 2, _mm256_extractf128_pd(v, 1));
    } else {
      _mm256_storeu_pd(at, v);
    }
  }
};

struct V8 {
  using D = __m512d;
  using M = __mmask8;
  static constexpr int W = 8;
  BPM2D_AVX512 static D zero() { return _mm512_setzero_pd(); }
  BPM2D_AVX512 static D set1(double a) { return _mm512_set1_pd(a); }
  BPM2D_AVX512 static D add(D a, D b) { return _mm512_add_pd(a, b); }
  BPM2D_AVX512 static D sub(D a, D b) { return _mm512_sub_pd(a, b); }
  BPM2D_AVX512 static D mul(D a, D b) { return _mm512_mul_pd(a, b); }
  BPM2D_AVX512 static D div(D a, D b) { return _mm512_div_pd(a, b); }
  BPM2D_AVX512 static D sqrt(D a) { return _mm512_sqrt_pd(a); }
  BPM2D_AVX512 static D neg(D a) { return _mm512_xor_pd(a, _mm512_set1_pd(-0.0)); }
  BPM2D_AVX512 static D abs(D a) { return _mm512_andnot_pd(_mm512_set1_pd(-0.0), a); }
  template <int Pred>
  BPM2D_AVX512 static M cmp(D a, D b) {
    return _mm512_cmp_pd_mask(a, b, Pred);
  }
  BPM2D_AVX512 static D select(M m, D a, D b) { return _mm512_mask_blend_pd(m, a, b); }
  BPM2D_AVX512 static D keep(M m, D a) { return _mm512_maskz_mov_pd(m, a); }
  BPM2D_AVX512 static M both(M a, M b) { return static_cast<M>(a & b); }
  BPM2D_AVX512 static M either(M a, M b) { return static_cast<M>(a | b); }
  BPM2D_AVX512 static bool any(M m) { return m != 0; }
  BPM2D_AVX512 static M every() { return 0xff; }
  BPM2D_AVX512 static M flags(const std::uint8_t* f) {
    const __m512i iv = _mm512_cvtepu8_epi64(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(f)));
    return _mm512_test_epi64_mask(iv, iv);
  }
  BPM2D_AVX512 static bool zero_bits(D a, D b) {
    const __m512i ab = _mm512_or_si512(_mm512_castpd_si512(a), _mm512_castpd_si512(b));
    return _mm512_test_epi64_mask(ab, ab) == 0;
  }
  BPM2D_AVX512 static D load(const double* p) { return _mm512_loadu_pd(p); }
  BPM2D_AVX512 static void store(double* p, D a) { _mm512_storeu_pd(p, a); }
  BPM2D_AVX512 static D join(__m256d lo, __m256d hi) {
    return _mm512_insertf64x4(_mm512_castpd256_pd512(lo), hi, 1);
  }
  BPM2D_AVX512 static __m256d lo(D a) { return _mm512_castpd512_pd256(a); }
  BPM2D_AVX512 static __m256d hi(D a) { return _mm512_extractf64x4_pd(a, 1); }
  BPM2D_AVX512 static D gather(const double* p, const std::int32_t* idx) {
    return join(avx2::gather(p, idx), avx2::gather(p, idx + 4));
  }
  BPM2D_AVX512 static void gather(const Vec2* p, const std::int32_t* idx, D& x, D& y) {
    __m256d x0, y0, x1, y1;
    avx2::gather_vec2(p, idx, x0, y0);
    avx2::gather_vec2(p, idx + 4, x1, y1);
    x = join(x0, x1);
    y = join(y0, y1);
  }
  BPM2D_AVX512 static void columns(const double* p, std::size_t stride, D& c0, D& c1, D& c2, D& c3) {
    __m256d a0, a1, a2, a3, b0, b1, b2, b3;
    avx2::load4x4(p, stride, a0, a1, a2, a3);
    avx2::load4x4(p + 4 * stride, stride, b0, b1, b2, b3);
    c0 = join(a0, b0);
    c1 = join(a1, b1);
    c2 = join(a2, b2);
    c3 = join(a3, b3);
  }
  BPM2D_AVX512 static void records(double* p, D c0, D c1, D c2, D c3) {
    V4::records(p, lo(c0), lo(c1), lo(c2), lo(c3));
    V4::records(p + 16, hi(c0), hi(c1), hi(c2), hi(c3));
  }
  template <bool Stream>
  BPM2D_AVX512 static void slots(const std::int32_t* so, double* base, D fx, D fy, D ma, D mb) {
    V4::slots<Stream>(so, base, lo(fx), lo(fy), lo(ma), lo(mb));
    V4::slots<Stream>(so + 8, base, hi(fx), hi(fy), hi(ma), hi(mb));
  }
};

}  // namespace bpm2d::simd
