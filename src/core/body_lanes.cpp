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

/// A particle's force and moment, (f.x, f.y, m, padding) at once, as the scalar sweep gathers
/// them: its slots summed in order, then the walls it is near; f and moment stored.
BPM2D_AVX2 inline __m256d sum_slots(const FreeParticleArrays& s, std::int32_t i) {
  const double* slots = &s.slots->f.x();
  __m256d acc = _mm256_setzero_pd();
  for (std::int32_t k = s.slot_offset[i]; k < s.slot_offset[i + 1]; ++k)
    acc = _mm256_add_pd(acc, _mm256_loadu_pd(slots + 4 * static_cast<std::ptrdiff_t>(k)));
  if (s.wall_mask[i] != 0) {
    alignas(32) double sum[4];
    _mm256_store_pd(sum, acc);
    Vec2 f(sum[0], sum[1]);
    double m = sum[2];
    s.wall_forces(s.world, i, f, m);
    acc = _mm256_set_pd(0.0, m, f.y(), f.x());
  }
  _mm_storeu_pd(s.f[i].data(), _mm256_castpd256_pd128(acc));
  _mm_store_sd(s.moment + i, _mm256_extractf128_pd(acc, 1));
  return acc;
}

/// How the free-particle lanes read and write the particles' arrays: at four indices, or, where
/// the four are consecutive (Run: every group in genesis, before any clump exists), as runs of
/// four, loads and stores instead of gathers and scatters. The same values either way.
template <bool Run>
struct Lanes4 {
  const std::int32_t* idx;
  BPM2D_AVX2 __m256d get(const double* p) const {
    if constexpr (Run)
      return _mm256_loadu_pd(p + idx[0]);
    else
      return gather(p, idx);
  }
  BPM2D_AVX2 void get(const Vec2* p, __m256d& x, __m256d& y) const {
    if constexpr (Run)
      load_vec2_run(p, idx[0], x, y);
    else
      gather_vec2(p, idx, x, y);
  }
  BPM2D_AVX2 void put(double* p, __m256d a) const {
    if constexpr (Run)
      _mm256_storeu_pd(p + idx[0], a);
    else
      scatter(p, idx, a);
  }
  BPM2D_AVX2 void put(Vec2* p, __m256d x, __m256d y) const {
    if constexpr (Run)
      store_vec2_run(p, idx[0], x, y);
    else
      scatter_vec2(p, idx, x, y);
  }
};

/// Particles idx[0..3] (none with a fixed degree of freedom): their squared displacements since
/// the build.
template <bool Run>
BPM2D_AVX2 inline __m256d free_particles4(const FreeParticleArrays& s, const std::int32_t* idx) {
  const Lanes4<Run> at{idx};
  // Each particle's slots in order and its walls, (f.x, f.y, m, padding) at once: the scalar sweep's.
  __m256d sum[4];
  for (int j = 0; j < 4; ++j) sum[j] = sum_slots(s, idx[j]);
  transpose4(sum[0], sum[1], sum[2], sum[3]);
  const __m256d fx = sum[0], fy = sum[1], m = sum[2];
  const __m256d dt = _mm256_set1_pd(s.dt), alpha = _mm256_set1_pd(s.alpha);
  __m256d vx, vy, x, y, xb, yb;
  at.get(s.v, vx, vy);
  at.get(s.x, x, y);
  at.get(s.x_build, xb, yb);
  // v += damped(f) * (1 / (m scale_t)) dt; x += v dt
  const __m256d inv_m = _mm256_div_pd(_mm256_set1_pd(1.0), _mm256_mul_pd(at.get(s.mass), at.get(s.scale_t)));
  vx = _mm256_add_pd(vx, _mm256_mul_pd(_mm256_mul_pd(damped4(fx, vx, alpha), inv_m), dt));
  vy = _mm256_add_pd(vy, _mm256_mul_pd(_mm256_mul_pd(damped4(fy, vy, alpha), inv_m), dt));
  x = _mm256_add_pd(x, _mm256_mul_pd(vx, dt));
  y = _mm256_add_pd(y, _mm256_mul_pd(vy, dt));
  // w += damped(M) / (I scale_r) dt; rot += w dt
  __m256d w = at.get(s.w);
  const __m256d rot_inertia = _mm256_mul_pd(at.get(s.inertia), at.get(s.scale_r));
  w = _mm256_add_pd(w, _mm256_mul_pd(_mm256_div_pd(damped4(m, w, alpha), rot_inertia), dt));
  const __m256d rot = _mm256_add_pd(at.get(s.rot), _mm256_mul_pd(w, dt));
  at.put(s.v, vx, vy);
  at.put(s.x, x, y);
  at.put(s.w, w);
  at.put(s.rot, rot);
  const __m256d dx = _mm256_sub_pd(x, xb), dy = _mm256_sub_pd(y, yb);
  return _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy));
}

BPM2D_AVX2 std::int64_t free_particles_avx2(const FreeParticleArrays& s, const std::int32_t* bodies,
                                            std::int64_t g0, std::int64_t g1, Displacement& disp) {
  // Displacement::add over the lanes: the largest d2 (max_pd keeps `most` where d2 is not a
  // number) and whether one is not a number.
  __m256d most = _mm256_set1_pd(disp.max2), bad = _mm256_setzero_pd();
  std::int64_t g = g0;
  for (; g < g1; ++g) {
    const std::int32_t* idx = bodies + 4 * g;
    if ((s.fixed[idx[0]] | s.fixed[idx[1]] | s.fixed[idx[2]] | s.fixed[idx[3]]) != 0) break;
    const bool run = idx[1] == idx[0] + 1 && idx[2] == idx[0] + 2 && idx[3] == idx[0] + 3;
    const __m256d d2 = run ? free_particles4<true>(s, idx) : free_particles4<false>(s, idx);
    most = _mm256_max_pd(d2, most);
    bad = _mm256_or_pd(bad, _mm256_cmp_pd(d2, d2, _CMP_UNORD_Q));
  }
  alignas(32) double lanes[4];
  _mm256_store_pd(lanes, most);
  for (double d : lanes) disp.add(d);
  if (_mm256_movemask_pd(bad) != 0) disp.nonfinite = 1;
  return g;
}

BPM2D_AVX2 void clumps_avx2(const ClumpArrays& s, const std::int32_t* bodies, Displacement& disp) {
  const std::int32_t c[4] = {~bodies[0], ~bodies[1], ~bodies[2], ~bodies[3]};
  // The members' forces, then each clump's sums in member order (clump_sum, as the scalar sweep).
  double fx[4], fy[4], m[4];
  for (int j = 0; j < 4; ++j) {
    for (std::int32_t k = s.offset[c[j]]; k < s.offset[c[j] + 1]; ++k) sum_slots(s.p, s.members[k]);
    Vec2 f;
    clump_sum(s, c[j], s.x[c[j]], f, m[j]);
    fx[j] = f.x();
    fy[j] = f.y();
  }
  const __m256d dt = _mm256_set1_pd(s.p.dt), alpha = _mm256_set1_pd(s.p.alpha);
  // v = v0 + damped(f) / (m scale_t) dt; x += v dt; w += damped(M) / (I scale_r) dt
  __m256d vx, vy, x, y, qx, qy;
  gather_vec2(s.v, c, vx, vy);
  gather_vec2(s.x, c, x, y);
  gather_vec2(s.q, c, qx, qy);
  const __m256d mc = _mm256_mul_pd(gather(s.mass, c), gather(s.scale_t, c));
  vx = _mm256_add_pd(vx, _mm256_mul_pd(_mm256_div_pd(damped4(_mm256_loadu_pd(fx), vx, alpha), mc), dt));
  vy = _mm256_add_pd(vy, _mm256_mul_pd(_mm256_div_pd(damped4(_mm256_loadu_pd(fy), vy, alpha), mc), dt));
  x = _mm256_add_pd(x, _mm256_mul_pd(vx, dt));
  y = _mm256_add_pd(y, _mm256_mul_pd(vy, dt));
  __m256d w = gather(s.w, c);
  const __m256d ic = _mm256_mul_pd(gather(s.inertia, c), gather(s.scale_r, c));
  w = _mm256_add_pd(w, _mm256_mul_pd(_mm256_div_pd(damped4(_mm256_loadu_pd(m), w, alpha), ic), dt));
  // The Cayley transform: q <- (cr q + sr perp(q)) / |.|, (cr, sr) = (1 - h^2/4, h) / (1 + h^2/4)
  const __m256d h = _mm256_mul_pd(w, dt);
  const __m256d quarter_h2 = _mm256_mul_pd(_mm256_mul_pd(_mm256_set1_pd(0.25), h), h);
  const __m256d one = _mm256_set1_pd(1.0);
  const __m256d den = _mm256_add_pd(one, quarter_h2);
  const __m256d cr = _mm256_div_pd(_mm256_sub_pd(one, quarter_h2), den), sr = _mm256_div_pd(h, den);
  __m256d nqx = _mm256_add_pd(_mm256_mul_pd(cr, qx), _mm256_mul_pd(sr, neg(qy)));
  __m256d nqy = _mm256_add_pd(_mm256_mul_pd(cr, qy), _mm256_mul_pd(sr, qx));
  const __m256d norm = _mm256_sqrt_pd(_mm256_add_pd(_mm256_mul_pd(nqx, nqx), _mm256_mul_pd(nqy, nqy)));
  nqx = _mm256_div_pd(nqx, norm);
  nqy = _mm256_div_pd(nqy, norm);
  scatter_vec2(s.v, c, vx, vy);
  scatter_vec2(s.x, c, x, y);
  scatter(s.w, c, w);
  scatter_vec2(s.q, c, nqx, nqy);
  // The members, clump by clump (place_members, as the scalar sweep).
  alignas(32) double lx[4], ly[4], lqx[4], lqy[4], lvx[4], lvy[4], lw[4];
  _mm256_store_pd(lx, x);
  _mm256_store_pd(ly, y);
  _mm256_store_pd(lqx, nqx);
  _mm256_store_pd(lqy, nqy);
  _mm256_store_pd(lvx, vx);
  _mm256_store_pd(lvy, vy);
  _mm256_store_pd(lw, w);
  for (int j = 0; j < 4; ++j)
    place_members(s, c[j], Vec2(lx[j], ly[j]), Vec2(lqx[j], lqy[j]), Vec2(lvx[j], lvy[j]), lw[j], disp);
}

}  // namespace

ClumpsX4 clumps_x4() {
  static const ClumpsX4 chosen = wanted() ? &clumps_avx2 : nullptr;
  return chosen;
}

FreeParticlesX4 free_particles_x4() {
  static const FreeParticlesX4 chosen = wanted() ? &free_particles_avx2 : nullptr;
  return chosen;
}

}  // namespace bpm2d
