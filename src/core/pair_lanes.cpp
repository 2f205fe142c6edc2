#include "core/pair_lanes.h"

#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <cstring>

#include "core/avx2.h"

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

using namespace avx2;

/// pair_kinematics for four pairs.
struct Kinematics4 {
  __m256d nx, ny, tx, ty, overlap, la, lb, dun, dus, dtheta;
};

/// The four pairs' separation and radii: what the contact sweep's test before the kinematics
/// reads, and the start of the kinematics (computed once for both).
struct Reach4 {
  __m256d dx, dy, d2, ra, rb;
};

BPM2D_AVX2 inline Reach4 reach4(const PairParticles& p, const std::int32_t* ia, const std::int32_t* ib) {
  __m256d xa, ya, xb, yb;
  gather_vec2(p.x, ia, xa, ya);
  gather_vec2(p.x, ib, xb, yb);
  Reach4 q;
  q.ra = gather(p.r, ia);
  q.rb = gather(p.r, ib);
  q.dx = _mm256_sub_pd(xb, xa);
  q.dy = _mm256_sub_pd(yb, ya);
  q.d2 = _mm256_add_pd(_mm256_mul_pd(q.dx, q.dx), _mm256_mul_pd(q.dy, q.dy));
  return q;
}

/// The scalar contact sweep's test before the kinematics, |xb - xa|^2 >= (ra + rb)^2: its lanes
/// are where d2 < reach^2 or not a number.
BPM2D_AVX2 inline __m256d near4(const Reach4& q) {
  const __m256d reach = _mm256_add_pd(q.ra, q.rb);
  return _mm256_cmp_pd(q.d2, _mm256_mul_pd(reach, reach), _CMP_NGE_UQ);
}

BPM2D_AVX2 inline Kinematics4 kinematics4(const PairParticles& p, const std::int32_t* ia,
                                          const std::int32_t* ib, const Reach4& q) {
  const Vec2* v = p.v;
  const double* w = p.w;
  const __m256d zero = _mm256_setzero_pd();
  Kinematics4 k;
  __m256d vxa, vya, vxb, vyb;
  gather_vec2(v, ia, vxa, vya);
  gather_vec2(v, ib, vxb, vyb);
  const __m256d wa = gather(w, ia), wb = gather(w, ib);
  const __m256d ra = q.ra, rb = q.rb;
  const __m256d dt = _mm256_set1_pd(p.dt);
  const __m256d dx = q.dx, dy = q.dy;
  const __m256d d = _mm256_sqrt_pd(q.d2);
  const __m256d apart = _mm256_cmp_pd(d, zero, _CMP_GT_OQ);  // d > 0 ? dx / d : (1, 0)
  k.nx = _mm256_blendv_pd(_mm256_set1_pd(1.0), _mm256_div_pd(dx, d), apart);
  k.ny = _mm256_and_pd(apart, _mm256_div_pd(dy, d));
  k.tx = neg(k.ny);  // t = perp(n)
  k.ty = k.nx;
  k.overlap = _mm256_sub_pd(_mm256_add_pd(ra, rb), d);
  const __m256d half_overlap = _mm256_mul_pd(_mm256_set1_pd(0.5), k.overlap);
  k.la = _mm256_sub_pd(ra, half_overlap);
  k.lb = _mm256_sub_pd(rb, half_overlap);
  const __m256d spin = _mm256_add_pd(_mm256_mul_pd(wb, k.lb), _mm256_mul_pd(wa, k.la));
  const __m256d vrx = _mm256_sub_pd(_mm256_sub_pd(vxb, vxa), _mm256_mul_pd(spin, k.tx));
  const __m256d vry = _mm256_sub_pd(_mm256_sub_pd(vyb, vya), _mm256_mul_pd(spin, k.ty));
  k.dun = _mm256_mul_pd(_mm256_add_pd(_mm256_mul_pd(vrx, k.nx), _mm256_mul_pd(vry, k.ny)), dt);
  k.dus = _mm256_mul_pd(_mm256_add_pd(_mm256_mul_pd(vrx, k.tx), _mm256_mul_pd(vry, k.ty)), dt);
  k.dtheta = _mm256_mul_pd(_mm256_sub_pd(wb, wa), dt);
  return k;
}

BPM2D_AVX2 inline Kinematics4 kinematics4(const PairParticles& p, const std::int32_t* ia,
                                          const std::int32_t* ib) {
  return kinematics4(p, ia, ib, reach4(p, ia, ib));
}

/// linear_contact for four pairs: the force and moments (zero where u <= 0, or outside `live`),
/// the new stored shear force and the normal force (both zero there too).
struct Contact4 {
  __m256d fx, fy, ma, mb, fs, fn;
};

BPM2D_AVX2 inline Contact4 contact4(const LinearContact* law, const double* stored_fs, const Kinematics4& k,
                                    __m256d live) {
  const __m256d zero = _mm256_setzero_pd();
  __m256d ckn, cks, cmu, cgap;
  load4x4(&law->kn, 4, ckn, cks, cmu, cgap);
  const __m256d u = _mm256_sub_pd(k.overlap, cgap);
  const __m256d touch = _mm256_and_pd(live, _mm256_cmp_pd(u, zero, _CMP_NLE_UQ));  // !(u <= 0)
  const __m256d fn = _mm256_mul_pd(ckn, u);
  __m256d fs = _mm256_sub_pd(_mm256_loadu_pd(stored_fs), _mm256_mul_pd(cks, k.dus));
  const __m256d limit = _mm256_mul_pd(cmu, fn);
  fs = _mm256_blendv_pd(fs, limit, _mm256_cmp_pd(fs, limit, _CMP_GT_OQ));
  const __m256d neg_limit = neg(limit);
  fs = _mm256_blendv_pd(fs, neg_limit, _mm256_cmp_pd(fs, neg_limit, _CMP_LT_OQ));
  Contact4 c;
  // force_b = fn n + fs perp(n); moment_b = -lb fs; moment_a = -la fs
  c.fx = _mm256_and_pd(touch, _mm256_add_pd(_mm256_mul_pd(fn, k.nx), _mm256_mul_pd(fs, k.tx)));
  c.fy = _mm256_and_pd(touch, _mm256_add_pd(_mm256_mul_pd(fn, k.ny), _mm256_mul_pd(fs, k.ty)));
  c.mb = _mm256_and_pd(touch, _mm256_mul_pd(neg(k.lb), fs));
  c.ma = _mm256_and_pd(touch, _mm256_mul_pd(neg(k.la), fs));
  c.fs = _mm256_and_pd(touch, fs);
  c.fn = _mm256_and_pd(touch, fn);
  return c;
}

/// One slot's four doubles: stored, or streamed past the caches (two 16-byte non-temporal stores:
/// a slot is 16-byte aligned; PairParticles::stream). A template argument, so that the choice,
/// made once per call of the lanes, costs the loops nothing.
template <bool Stream>
BPM2D_AVX2 inline void put_slot(double* at, __m256d v) {
  if constexpr (Stream) {
    _mm_stream_pd(at, _mm256_castpd256_pd128(v));
    _mm_stream_pd(at + 2, _mm256_extractf128_pd(v, 1));
  } else {
    _mm256_storeu_pd(at, v);
  }
}

/// Slots: B gets (force_b, moment_b), A (-force_b, moment_a); the fourth double is padding.
template <bool Stream>
BPM2D_AVX2 inline void scatter4(const std::int32_t* so, ForceSlot* slot_base, __m256d fx, __m256d fy,
                                __m256d ma, __m256d mb) {
  __m256d b0 = fx, b1 = fy, b2 = mb, b3 = ma;
  transpose4(b0, b1, b2, b3);
  __m256d a0 = neg(fx), a1 = neg(fy), a2 = ma, a3 = mb;
  transpose4(a0, a1, a2, a3);
  double* slots = &slot_base->f.x();
  put_slot<Stream>(slots + 4 * static_cast<std::ptrdiff_t>(so[0]), a0);
  put_slot<Stream>(slots + 4 * static_cast<std::ptrdiff_t>(so[1]), b0);
  put_slot<Stream>(slots + 4 * static_cast<std::ptrdiff_t>(so[2]), a1);
  put_slot<Stream>(slots + 4 * static_cast<std::ptrdiff_t>(so[3]), b1);
  put_slot<Stream>(slots + 4 * static_cast<std::ptrdiff_t>(so[4]), a2);
  put_slot<Stream>(slots + 4 * static_cast<std::ptrdiff_t>(so[5]), b2);
  put_slot<Stream>(slots + 4 * static_cast<std::ptrdiff_t>(so[6]), a3);
  put_slot<Stream>(slots + 4 * static_cast<std::ptrdiff_t>(so[7]), b3);
}

/// Whether the contact sweep's four pairs k .. k+3 may be skipped: apart now (`near`, near4's
/// mask, false in every lane) and apart at the last sweep, so their zero result is already stored
/// (fn > 0 wherever a pair touched, kn > 0, so fn = fs = +0 means apart).
BPM2D_AVX2 inline bool apart4(const ContactArrays& s, std::int64_t k, __m256d near) {
  const __m256i stored = _mm256_or_si256(_mm256_castpd_si256(_mm256_loadu_pd(s.fn + k)),
                                         _mm256_castpd_si256(_mm256_loadu_pd(s.fs + k)));
  return _mm256_movemask_pd(near) == 0 && _mm256_testz_si256(stored, stored) != 0;
}

/// The store fence after a lanes call whose slots were streamed (put_slot).
BPM2D_AVX2 inline void fence_streamed(const PairParticles& p) {
  if (p.stream) _mm_sfence();
}

/// The contact sweep's laws for the groups at live[0 .. n) from their kinematics and near4 masks.
template <bool Stream>
BPM2D_AVX2 inline void contact_laws4(const ContactArrays& s, const Kinematics4* kin, const __m256d* near,
                                     const std::int64_t* live, int n) {
  for (int j = 0; j < n; ++j) {
    const std::int64_t k = live[j];
    const Contact4 c = contact4(s.law + k, s.fs + k, kin[j], near[j]);
    _mm256_storeu_pd(s.fs + k, c.fs);
    _mm256_storeu_pd(s.fn + k, c.fn);
    scatter4<Stream>(s.slot_of + 2 * k, s.p.slots, c.fx, c.fy, c.ma, c.mb);
  }
}

/// Groups g0 .. g1 - 1 of the contact sweep (zero where the disks are apart, else the linear
/// contact), in blocks as the bonded pairs: every group's kinematics, then every group's law. The
/// operations are those of one pass, so the results are the same bits.
BPM2D_AVX2 void linear_contacts_avx2(const ContactArrays& s, std::int64_t g0, std::int64_t g1) {
  const bool skip_apart = s.skip_apart;
  Kinematics4 kin[kPairBlock];
  __m256d near[kPairBlock];
  std::int64_t live[kPairBlock];
  for (std::int64_t b0 = g0; b0 < g1; b0 += kPairBlock) {
    const int groups = static_cast<int>(std::min<std::int64_t>(kPairBlock, g1 - b0));
    int n = 0;
    for (int g = 0; g < groups; ++g) {
      const std::int64_t k = 4 * (b0 + g);
      const Reach4 q = reach4(s.p, s.a + k, s.b + k);
      near[n] = near4(q);
      if (skip_apart && apart4(s, k, near[n])) continue;
      kin[n] = kinematics4(s.p, s.a + k, s.b + k, q);
      live[n++] = k;
    }
    if (s.p.stream)
      contact_laws4<true>(s, kin, near, live, n);
    else
      contact_laws4<false>(s, kin, near, live, n);
  }
  fence_streamed(s.p);
}

/// The bonded pairs' kinematics as pass 1 stores it (tx = -ny and ty = nx are rebuilt exactly).
struct StoredKinematics4 {
  __m256d nx, ny, overlap, la, lb, dun, dus, dtheta;
};

BPM2D_AVX2 inline Kinematics4 unpack(const StoredKinematics4& st) {
  Kinematics4 k;
  k.nx = st.nx;
  k.ny = st.ny;
  k.tx = neg(st.ny);
  k.ty = st.nx;
  k.overlap = st.overlap;
  k.la = st.la;
  k.lb = st.lb;
  k.dun = st.dun;
  k.dus = st.dus;
  k.dtheta = st.dtheta;
  return k;
}

/// The bonded pairs k .. k+3 from their kinematics: the linear contact and, where intact, the
/// brittle parallel bond; false (nothing written) when a bond breaks or softens.
template <bool Stream>
BPM2D_AVX2 inline bool parallel_bonds_law4(const ParallelBondArrays& s, std::int64_t k,
                                           const Kinematics4& kin) {
  const __m256d zero = _mm256_setzero_pd();
  // Which lanes hold an intact bond (all bits set), and whether an intact one softens.
  std::uint32_t intact4;
  std::memcpy(&intact4, s.intact + k, sizeof intact4);
  const __m256i iv = _mm256_cvtepu8_epi64(_mm_cvtsi32_si128(static_cast<int>(intact4)));
  const __m256d intact = _mm256_castsi256_pd(_mm256_cmpgt_epi64(iv, _mm256_setzero_si256()));
  __m256d kn, ks, radius, area, inertia, sigma_c, tau_c, softening;
  const double* law = &s.law[k].kn;
  load4x4(law + 4, 8, inertia, sigma_c, tau_c, softening);
  if (_mm256_movemask_pd(_mm256_and_pd(intact, _mm256_cmp_pd(softening, zero, _CMP_GT_OQ))) != 0)
    return false;
  load4x4(law, 8, kn, ks, radius, area);

  // parallel_bond (brittle): the increments, then the break test; a break goes to the scalar law.
  // The break is decided before the contact is computed, so fewer values are live at once.
  __m256d sfn, sfs, sm, sdamage;
  ParallelBondState* state = s.state + k;
  load4x4(&state->fn, 4, sfn, sfs, sm, sdamage);
  const __m256d bfn = _mm256_add_pd(sfn, _mm256_mul_pd(_mm256_mul_pd(kn, area), kin.dun));
  const __m256d bfs = _mm256_sub_pd(sfs, _mm256_mul_pd(_mm256_mul_pd(ks, area), kin.dus));
  const __m256d bm = _mm256_sub_pd(sm, _mm256_mul_pd(_mm256_mul_pd(kn, inertia), kin.dtheta));
  const __m256d sigma =
      _mm256_add_pd(_mm256_div_pd(bfn, area), _mm256_div_pd(_mm256_mul_pd(abs(bm), radius), inertia));
  const __m256d tension = _mm256_cmp_pd(sigma, sigma_c, _CMP_GE_OQ);
  const __m256d shear = _mm256_cmp_pd(_mm256_div_pd(abs(bfs), area), tau_c, _CMP_GE_OQ);
  if (_mm256_movemask_pd(_mm256_and_pd(intact, _mm256_or_pd(tension, shear))) != 0) return false;
  // Nothing can hand the group back now. The contact (no distance test before a bonded pair's).
  const Contact4 c =
      contact4(s.contact + k, s.contact_fs + k, kin, _mm256_castsi256_pd(_mm256_set1_epi64x(-1)));
  _mm256_storeu_pd(s.contact_fs + k, c.fs);
  _mm256_storeu_pd(s.contact_fn + k, c.fn);
  // bond_force: force_b = -fn n + fs perp(n); moment_b = -lb fs + m; moment_a = -la fs - m
  const __m256d neg_bfn = neg(bfn);
  const __m256d bfx = _mm256_add_pd(_mm256_mul_pd(neg_bfn, kin.nx), _mm256_mul_pd(bfs, kin.tx));
  const __m256d bfy = _mm256_add_pd(_mm256_mul_pd(neg_bfn, kin.ny), _mm256_mul_pd(bfs, kin.ty));
  const __m256d bmb = _mm256_add_pd(_mm256_mul_pd(neg(kin.lb), bfs), bm);
  const __m256d bma = _mm256_sub_pd(_mm256_mul_pd(neg(kin.la), bfs), bm);

  __m256d n0 = _mm256_blendv_pd(sfn, bfn, intact), n1 = _mm256_blendv_pd(sfs, bfs, intact);
  __m256d n2 = _mm256_blendv_pd(sm, bm, intact), n3 = sdamage;
  transpose4(n0, n1, n2, n3);
  double* out = &state->fn;
  _mm256_storeu_pd(out, n0);
  _mm256_storeu_pd(out + 4, n1);
  _mm256_storeu_pd(out + 8, n2);
  _mm256_storeu_pd(out + 12, n3);
  // The pair's force: the contact's, plus the bond's where intact.
  const __m256d fx = _mm256_blendv_pd(c.fx, _mm256_add_pd(c.fx, bfx), intact);
  const __m256d fy = _mm256_blendv_pd(c.fy, _mm256_add_pd(c.fy, bfy), intact);
  const __m256d mb = _mm256_blendv_pd(c.mb, _mm256_add_pd(c.mb, bmb), intact);
  const __m256d ma = _mm256_blendv_pd(c.ma, _mm256_add_pd(c.ma, bma), intact);
  scatter4<Stream>(s.slot_of + 2 * k, s.p.slots, fx, fy, ma, mb);
  return true;
}

/// The laws of a block's groups from their stored kinematics: bit g set where group g was handed
/// back (parallel_bonds_law4).
template <bool Stream>
BPM2D_AVX2 inline std::uint32_t parallel_bonds_laws4(const ParallelBondArrays& s,
                                                     const StoredKinematics4* kin, std::int64_t k0,
                                                     int groups) {
  std::uint32_t handed = 0;
  for (int g = 0; g < groups; ++g)
    if (!parallel_bonds_law4<Stream>(s, k0 + 4 * g, unpack(kin[g]))) handed |= 1u << g;
  return handed;
}

/// A block of groups in two passes: every group's kinematics (gathers, square root, divisions:
/// a long chain of latencies, now independent from group to group), then every group's laws. The
/// operations are those of one pass, so the results are the same bits.
BPM2D_AVX2 std::uint32_t parallel_bonds_avx2(const ParallelBondArrays& s, std::int64_t k0, int groups) {
  StoredKinematics4 kin[kPairBlock];
  for (int g = 0; g < groups; ++g) {
    const std::int64_t k = k0 + 4 * g;
    const Kinematics4 full = kinematics4(s.p, s.a + k, s.b + k);
    kin[g] =
        StoredKinematics4{full.nx, full.ny, full.overlap, full.la, full.lb, full.dun, full.dus, full.dtheta};
  }
  const std::uint32_t handed = s.p.stream ? parallel_bonds_laws4<true>(s, kin, k0, groups)
                                          : parallel_bonds_laws4<false>(s, kin, k0, groups);
  fence_streamed(s.p);
  return handed;
}

}  // namespace

ParallelBondsX4 parallel_bonds_x4() {
  static const ParallelBondsX4 chosen = avx2::wanted() ? &parallel_bonds_avx2 : nullptr;
  return chosen;
}

LinearContactsX4 linear_contacts_x4() {
  static const LinearContactsX4 chosen = avx2::wanted() ? &linear_contacts_avx2 : nullptr;
  return chosen;
}

}  // namespace bpm2d
