// The pair lanes' kernels, written once for a vector type V (simd.h). Not a header of its own:
// pair_lanes.cpp includes it twice, each time inside a namespace of its own that defines
// BPM2D_LANES (the functions' target: AVX2, or AVX-512) and VW (the widest vector that target
// runs, V4 or V8). A range of groups of four pairs goes through VW, VW::W pairs at a time, and the
// groups that do not fill a VW through V4. No #pragma once, for that reason.

/// pair_kinematics for V::W pairs.
template <class V>
struct Kinematics {
  typename V::D nx, ny, tx, ty, overlap, la, lb, dun, dus, dtheta;
};

/// The pairs' separation and radii: what the contact sweep's test before the kinematics reads,
/// and the start of the kinematics (computed once for both).
template <class V>
struct Reach {
  typename V::D dx, dy, d2, ra, rb;
};

template <class V>
BPM2D_LANES inline Reach<V> reach(const PairParticles& p, const std::int32_t* ia, const std::int32_t* ib) {
  typename V::D xa, ya, xb, yb;
  V::gather(p.x, ia, xa, ya);
  V::gather(p.x, ib, xb, yb);
  Reach<V> q;
  q.ra = V::gather(p.r, ia);
  q.rb = V::gather(p.r, ib);
  q.dx = V::sub(xb, xa);
  q.dy = V::sub(yb, ya);
  q.d2 = V::add(V::mul(q.dx, q.dx), V::mul(q.dy, q.dy));
  return q;
}

/// The scalar contact sweep's test before the kinematics, |xb - xa|^2 >= (ra + rb)^2: its lanes
/// are where d2 < reach^2 or not a number.
template <class V>
BPM2D_LANES inline typename V::M near(const Reach<V>& q) {
  const typename V::D reach = V::add(q.ra, q.rb);
  return V::template cmp<_CMP_NGE_UQ>(q.d2, V::mul(reach, reach));
}

template <class V>
BPM2D_LANES inline Kinematics<V> kinematics(const PairParticles& p, const std::int32_t* ia,
                                            const std::int32_t* ib, const Reach<V>& q) {
  using D = typename V::D;
  Kinematics<V> k;
  D vxa, vya, vxb, vyb;
  V::gather(p.v, ia, vxa, vya);
  V::gather(p.v, ib, vxb, vyb);
  const D wa = V::gather(p.w, ia), wb = V::gather(p.w, ib);
  const D dt = V::set1(p.dt);
  const D d = V::sqrt(q.d2);
  const auto apart = V::template cmp<_CMP_GT_OQ>(d, V::zero());  // d > 0 ? dx / d : (1, 0)
  k.nx = V::select(apart, V::set1(1.0), V::div(q.dx, d));
  k.ny = V::keep(apart, V::div(q.dy, d));
  k.tx = V::neg(k.ny);  // t = perp(n)
  k.ty = k.nx;
  k.overlap = V::sub(V::add(q.ra, q.rb), d);
  const D half_overlap = V::mul(V::set1(0.5), k.overlap);
  k.la = V::sub(q.ra, half_overlap);
  k.lb = V::sub(q.rb, half_overlap);
  const D spin = V::add(V::mul(wb, k.lb), V::mul(wa, k.la));
  const D vrx = V::sub(V::sub(vxb, vxa), V::mul(spin, k.tx));
  const D vry = V::sub(V::sub(vyb, vya), V::mul(spin, k.ty));
  k.dun = V::mul(V::add(V::mul(vrx, k.nx), V::mul(vry, k.ny)), dt);
  k.dus = V::mul(V::add(V::mul(vrx, k.tx), V::mul(vry, k.ty)), dt);
  k.dtheta = V::mul(V::sub(wb, wa), dt);
  return k;
}

/// linear_contact for V::W pairs: the force and moments (zero where u <= 0, or outside `live`),
/// the new stored shear force and the normal force (both zero there too).
template <class V>
struct Contact {
  typename V::D fx, fy, ma, mb, fs, fn;
};

template <class V>
BPM2D_LANES inline Contact<V> contact(const LinearContact* law, const double* stored_fs,
                                      const Kinematics<V>& k, typename V::M live) {
  using D = typename V::D;
  D ckn, cks, cmu, cgap;
  V::columns(&law->kn, 4, ckn, cks, cmu, cgap);
  const D u = V::sub(k.overlap, cgap);
  const auto touch = V::both(live, V::template cmp<_CMP_NLE_UQ>(u, V::zero()));  // !(u <= 0)
  const D fn = V::mul(ckn, u);
  D fs = V::sub(V::load(stored_fs), V::mul(cks, k.dus));
  const D limit = V::mul(cmu, fn);
  fs = V::select(V::template cmp<_CMP_GT_OQ>(fs, limit), fs, limit);
  const D neg_limit = V::neg(limit);
  fs = V::select(V::template cmp<_CMP_LT_OQ>(fs, neg_limit), fs, neg_limit);
  Contact<V> c;
  // force_b = fn n + fs perp(n); moment_b = -lb fs; moment_a = -la fs
  c.fx = V::keep(touch, V::add(V::mul(fn, k.nx), V::mul(fs, k.tx)));
  c.fy = V::keep(touch, V::add(V::mul(fn, k.ny), V::mul(fs, k.ty)));
  c.mb = V::keep(touch, V::mul(V::neg(k.lb), fs));
  c.ma = V::keep(touch, V::mul(V::neg(k.la), fs));
  c.fs = V::keep(touch, fs);
  c.fn = V::keep(touch, fn);
  return c;
}

/// Whether the contact sweep's pairs k .. k + W - 1 may be skipped: apart now (`near` false in
/// every lane) and apart at the last sweep, so their zero result is already stored (fn > 0
/// wherever a pair touched, kn > 0, so fn = fs = +0 means apart).
template <class V>
BPM2D_LANES inline bool apart(const ContactArrays& s, std::int64_t k, typename V::M near) {
  return !V::any(near) && V::zero_bits(V::load(s.fn + k), V::load(s.fs + k));
}

/// The store fence after a lanes call whose slots were streamed (V::put).
BPM2D_LANES inline void fence_streamed(const PairParticles& p) {
  if (p.stream) _mm_sfence();
}

/// The contact sweep's laws for the vectors at live[0 .. n) from their kinematics and near masks.
template <class V, bool Stream>
BPM2D_LANES inline void contact_laws(const ContactArrays& s, const Kinematics<V>* kin,
                                     const typename V::M* near, const std::int64_t* live, int n) {
  for (int j = 0; j < n; ++j) {
    const std::int64_t k = live[j];
    const Contact<V> c = contact<V>(s.law + k, s.fs + k, kin[j], near[j]);
    V::store(s.fs + k, c.fs);
    V::store(s.fn + k, c.fn);
    V::template slots<Stream>(s.slot_of + 2 * k, &s.p.slots->f.x(), c.fx, c.fy, c.ma, c.mb);
  }
}

/// Pairs k0 .. k1 - 1 of the contact sweep (k1 - k0 a multiple of V::W; zero where the disks are
/// apart, else the linear contact), in blocks as the bonded pairs: every vector's kinematics, then
/// every vector's law. The operations are those of one pass, so the results are the same bits.
template <class V>
BPM2D_LANES void contacts(const ContactArrays& s, std::int64_t k0, std::int64_t k1) {
  constexpr int kBlock = 4 * kPairBlock / V::W;  // vectors a block
  Kinematics<V> kin[kBlock];
  typename V::M near_mask[kBlock];
  std::int64_t live[kBlock];
  for (std::int64_t b0 = k0; b0 < k1; b0 += kBlock * V::W) {
    const int vectors = static_cast<int>(std::min<std::int64_t>(kBlock, (k1 - b0) / V::W));
    int n = 0;
    for (int j = 0; j < vectors; ++j) {
      const std::int64_t k = b0 + V::W * j;
      const Reach<V> q = reach<V>(s.p, s.a + k, s.b + k);
      near_mask[n] = near<V>(q);
      if (s.skip_apart && apart<V>(s, k, near_mask[n])) continue;
      kin[n] = kinematics<V>(s.p, s.a + k, s.b + k, q);
      live[n++] = k;
    }
    if (s.p.stream)
      contact_laws<V, true>(s, kin, near_mask, live, n);
    else
      contact_laws<V, false>(s, kin, near_mask, live, n);
  }
}

/// Groups g0 .. g1 - 1 of four contacts (LinearContactsX4).
BPM2D_LANES void linear_contacts_lanes(const ContactArrays& s, std::int64_t g0, std::int64_t g1) {
  constexpr int per = VW::W / 4;  // groups of four a vector
  const std::int64_t whole = g0 + (g1 - g0) / per * per;
  contacts<VW>(s, 4 * g0, 4 * whole);
  if (whole < g1) contacts<simd::V4>(s, 4 * whole, 4 * g1);
  fence_streamed(s.p);
}

/// The bonded pairs' kinematics as pass 1 stores it (tx = -ny and ty = nx are rebuilt exactly).
template <class V>
struct StoredKinematics {
  typename V::D nx, ny, overlap, la, lb, dun, dus, dtheta;
};

/// The bonded pairs k .. k + W - 1 from their kinematics: the linear contact and, where intact,
/// the brittle parallel bond; false (nothing written) when a bond breaks or softens.
template <class V, bool Stream>
BPM2D_LANES inline bool parallel_bonds_law(const ParallelBondArrays& s, std::int64_t k,
                                           const StoredKinematics<V>& st) {
  using D = typename V::D;
  const Kinematics<V> kin{st.nx, st.ny, V::neg(st.ny), st.nx,  st.overlap,
                          st.la, st.lb, st.dun,        st.dus, st.dtheta};
  // Which lanes hold an intact bond, and whether an intact one softens.
  const auto intact = V::flags(s.intact + k);
  D kn, ks, radius, area, inertia, sigma_c, tau_c, softening;
  const double* law = &s.law[k].kn;
  V::columns(law + 4, 8, inertia, sigma_c, tau_c, softening);
  if (V::any(V::both(intact, V::template cmp<_CMP_GT_OQ>(softening, V::zero())))) return false;
  V::columns(law, 8, kn, ks, radius, area);

  // parallel_bond (brittle): the increments, then the break test; a break goes to the scalar law.
  // The break is decided before the contact is computed, so fewer values are live at once.
  D sfn, sfs, sm, sdamage;
  ParallelBondState* state = s.state + k;
  V::columns(&state->fn, 4, sfn, sfs, sm, sdamage);
  const D bfn = V::add(sfn, V::mul(V::mul(kn, area), kin.dun));
  const D bfs = V::sub(sfs, V::mul(V::mul(ks, area), kin.dus));
  const D bm = V::sub(sm, V::mul(V::mul(kn, inertia), kin.dtheta));
  const D sigma = V::add(V::div(bfn, area), V::div(V::mul(V::abs(bm), radius), inertia));
  const auto tension = V::template cmp<_CMP_GE_OQ>(sigma, sigma_c);
  const auto shear = V::template cmp<_CMP_GE_OQ>(V::div(V::abs(bfs), area), tau_c);
  if (V::any(V::both(intact, V::either(tension, shear)))) return false;
  // Nothing can hand the vector back now. The contact (no distance test before a bonded pair's).
  const Contact<V> c = contact<V>(s.contact + k, s.contact_fs + k, kin, V::every());
  V::store(s.contact_fs + k, c.fs);
  V::store(s.contact_fn + k, c.fn);
  // bond_force: force_b = -fn n + fs perp(n); moment_b = -lb fs + m; moment_a = -la fs - m
  const D neg_bfn = V::neg(bfn);
  const D bfx = V::add(V::mul(neg_bfn, kin.nx), V::mul(bfs, kin.tx));
  const D bfy = V::add(V::mul(neg_bfn, kin.ny), V::mul(bfs, kin.ty));
  const D bmb = V::add(V::mul(V::neg(kin.lb), bfs), bm);
  const D bma = V::sub(V::mul(V::neg(kin.la), bfs), bm);
  V::records(&state->fn, V::select(intact, sfn, bfn), V::select(intact, sfs, bfs), V::select(intact, sm, bm),
             sdamage);
  // The pair's force: the contact's, plus the bond's where intact.
  const D fx = V::select(intact, c.fx, V::add(c.fx, bfx));
  const D fy = V::select(intact, c.fy, V::add(c.fy, bfy));
  const D mb = V::select(intact, c.mb, V::add(c.mb, bmb));
  const D ma = V::select(intact, c.ma, V::add(c.ma, bma));
  V::template slots<Stream>(s.slot_of + 2 * k, &s.p.slots->f.x(), fx, fy, ma, mb);
  return true;
}

/// The laws of a block's vectors from their stored kinematics: bit g set for each group of four
/// of a vector that was handed back (parallel_bonds_law).
template <class V, bool Stream>
BPM2D_LANES inline std::uint32_t parallel_bonds_laws(const ParallelBondArrays& s,
                                                     const StoredKinematics<V>* kin, std::int64_t k0,
                                                     int vectors) {
  constexpr int per = V::W / 4;
  std::uint32_t handed = 0;
  for (int j = 0; j < vectors; ++j)
    if (!parallel_bonds_law<V, Stream>(s, k0 + V::W * j, kin[j])) handed |= ((1u << per) - 1u) << (per * j);
  return handed;
}

/// `vectors` vectors of bonded pairs from k0 in two passes: every vector's kinematics (gathers,
/// square root, divisions: a long chain of latencies, now independent from vector to vector),
/// then every vector's laws. The operations are those of one pass, so the results are the same bits.
template <class V>
BPM2D_LANES std::uint32_t bonds(const ParallelBondArrays& s, std::int64_t k0, int vectors) {
  StoredKinematics<V> kin[4 * kPairBlock / V::W];
  for (int j = 0; j < vectors; ++j) {
    const std::int64_t k = k0 + V::W * j;
    const Kinematics<V> full = kinematics<V>(s.p, s.a + k, s.b + k, reach<V>(s.p, s.a + k, s.b + k));
    kin[j] = StoredKinematics<V>{full.nx, full.ny,  full.overlap, full.la,
                                 full.lb, full.dun, full.dus,     full.dtheta};
  }
  return s.p.stream ? parallel_bonds_laws<V, true>(s, kin, k0, vectors)
                    : parallel_bonds_laws<V, false>(s, kin, k0, vectors);
}

/// Groups of four bonded pairs from k0 (ParallelBondsX4).
BPM2D_LANES std::uint32_t parallel_bonds_lanes(const ParallelBondArrays& s, std::int64_t k0, int groups) {
  constexpr int per = VW::W / 4;
  const int whole = groups / per * per;
  std::uint32_t handed = bonds<VW>(s, k0, whole / per);
  if (whole < groups) handed |= bonds<simd::V4>(s, k0 + 4 * whole, groups - whole) << whole;
  fence_streamed(s.p);
  return handed;
}
