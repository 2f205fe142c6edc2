// The smooth-joint model (Mas Ivars et al. 2011; PFC's smooth-joint contact), offered for the
// joint planes as an alternative to the paper's parallel bond across them.
//
// A pair on a joint plane interacts along the plane's own normal n_j (oriented from A's side to
// B's), not along the centre line, so the two particles can slide past each other along the plane
// without riding over one another: a planar joint, not a bumpy one. With du the relative
// displacement of the contact point over the step (B's minus A's, rotations included, as the
// linear contact takes it: pair_kinematics.h), so that the work of the joint's force and moments
// is what its springs store:
//   U_n <- U_n - du.n_j   (normal overlap along n_j, compression positive, 0 when installed)
//   F_s <- F_s - k_s A du.t_j
//   bonded:   F_n = -k_n A U_n (tension positive, as ParallelBondState.fn), breaks in tension at
//             F_n / A >= sigma_c or in shear at |F_s| / A >= tau_c;
//   unbonded: F_n = -k_n A max(U_n, 0) (compression only), |F_s| <= mu max(-F_n, 0), no dilation;
//             once the disks no longer touch (centre-line overlap <= 0) there is no contact: no
//             force, and F_s is reset (U_n keeps following the motion, so a pair that slides back
//             meets the plane where it is).
// The force acts at the contact point on the centre line (moments r x F on both particles);
// relative rotation is not resisted. k_n, k_s, A and the strengths are the pair's parallel-bond
// values (the joint set's j_pb_*), mu is the joint contact friction (j_mu); the joint's linear
// contact is not used. State: ParallelBondState with m holding U_n.
#pragma once

#include <algorithm>
#include <cmath>

#include "core/pair_kinematics.h"
#include "core/parallel_bond.h"

namespace bpm2d {

inline PairForce smooth_joint(const ParallelBond& b, double mu, ParallelBondState& s, bool bonded,
                              const Vec2& nj, const Vec2& du, const PairKinematics& k, CrackMode& broke) {
  const Vec2 tj = perp(nj);
  s.m -= du.dot(nj);  // U_n
  s.fs -= b.ks * b.area * du.dot(tj);
  broke = CrackMode::None;
  if (bonded) {
    s.fn = -b.kn * b.area * s.m;
    if (s.fn / b.area >= b.sigma_c)
      broke = CrackMode::Tension;
    else if (std::fabs(s.fs) / b.area >= b.tau_c)
      broke = CrackMode::Shear;
  }
  if (!bonded || broke != CrackMode::None) {
    if (k.overlap <= 0.0) {
      s.fn = 0.0;
      s.fs = 0.0;
      return PairForce{};
    }
    s.fn = -b.kn * b.area * std::max(s.m, 0.0);
    const double limit = mu * std::max(-s.fn, 0.0);
    s.fs = std::clamp(s.fs, -limit, limit);
  }
  PairForce out;
  out.force_b = -s.fn * nj + s.fs * tj;
  const double nxf = k.n.x() * out.force_b.y() - k.n.y() * out.force_b.x();
  out.moment_b = -k.lb * nxf;
  out.moment_a = -k.la * nxf;
  return out;
}

}  // namespace bpm2d
