#include "core/body_lanes.h"

#include "core/avx2.h"

namespace bpm2d {

namespace {

using namespace avx2;

/// damped() of the body sweep: force + (v > 0 ? -alpha |F| : 0) + (v < 0 ? alpha |F| : 0).
BPM2D_AVX2 inline __m256d damped4(__m256d force, __m256d velocity, __m256d alpha) {
  const __m256d zero = _mm256_setzero_pd();
  const __m256d a = _mm256_mul_pd(alpha, abs(force));
  const __m256d up = _mm256_and_pd(_mm256_cmp_pd(velocity, zero, _CMP_GT_OQ), neg(a));
  const __m256d down = _mm256_and_pd(_mm256_cmp_pd(velocity, zero, _CMP_LT_OQ), a);
  return _mm256_add_pd(force, _mm256_add_pd(up, down));
}

BPM2D_AVX2 bool free_particles_avx2(const FreeParticleArrays& s, const std::int32_t* idx, double* d2_out) {
  const std::int32_t i0 = idx[0], i1 = idx[1], i2 = idx[2], i3 = idx[3];
  if ((s.fixed[i0] | s.fixed[i1] | s.fixed[i2] | s.fixed[i3] | s.wall_mask[i0] | s.wall_mask[i1] |
       s.wall_mask[i2] | s.wall_mask[i3]) != 0)
    return false;
  // Each particle's slots in order, (f.x, f.y, m, padding) at once: the sums of the scalar sweep.
  const double* slots = &s.slots->f.x();
  __m256d sum[4];
  for (int j = 0; j < 4; ++j) {
    const std::int32_t i = idx[j];
    __m256d acc = _mm256_setzero_pd();
    for (std::int32_t k = s.slot_offset[i]; k < s.slot_offset[i + 1]; ++k)
      acc = _mm256_add_pd(acc, _mm256_loadu_pd(slots + 4 * static_cast<std::ptrdiff_t>(k)));
    _mm_storeu_pd(s.f[i].data(), _mm256_castpd256_pd128(acc));
    _mm_store_sd(s.moment + i, _mm256_extractf128_pd(acc, 1));
    sum[j] = acc;
  }
  transpose4(sum[0], sum[1], sum[2], sum[3]);
  const __m256d fx = sum[0], fy = sum[1], m = sum[2];
  const __m256d dt = _mm256_set1_pd(s.dt), alpha = _mm256_set1_pd(s.alpha);
  __m256d vx, vy, x, y, xb, yb;
  gather_vec2(s.v, idx, vx, vy);
  gather_vec2(s.x, idx, x, y);
  gather_vec2(s.x_build, idx, xb, yb);
  // v += damped(f) * (1 / (m scale_t)) dt; x += v dt
  const __m256d inv_m = _mm256_div_pd(_mm256_set1_pd(1.0), _mm256_mul_pd(gather(s.mass, idx), gather(s.scale_t, idx)));
  vx = _mm256_add_pd(vx, _mm256_mul_pd(_mm256_mul_pd(damped4(fx, vx, alpha), inv_m), dt));
  vy = _mm256_add_pd(vy, _mm256_mul_pd(_mm256_mul_pd(damped4(fy, vy, alpha), inv_m), dt));
  x = _mm256_add_pd(x, _mm256_mul_pd(vx, dt));
  y = _mm256_add_pd(y, _mm256_mul_pd(vy, dt));
  // w += damped(M) / (I scale_r) dt; rot += w dt
  __m256d w = gather(s.w, idx);
  const __m256d rot_inertia = _mm256_mul_pd(gather(s.inertia, idx), gather(s.scale_r, idx));
  w = _mm256_add_pd(w, _mm256_mul_pd(_mm256_div_pd(damped4(m, w, alpha), rot_inertia), dt));
  const __m256d rot = _mm256_add_pd(gather(s.rot, idx), _mm256_mul_pd(w, dt));
  scatter_vec2(s.v, idx, vx, vy);
  scatter_vec2(s.x, idx, x, y);
  scatter(s.w, idx, w);
  scatter(s.rot, idx, rot);
  const __m256d dx = _mm256_sub_pd(x, xb), dy = _mm256_sub_pd(y, yb);
  _mm256_storeu_pd(d2_out, _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)));
  return true;
}

}  // namespace

FreeParticlesX4 free_particles_x4() {
  static const FreeParticlesX4 chosen = wanted() ? &free_particles_avx2 : nullptr;
  return chosen;
}

}  // namespace bpm2d
