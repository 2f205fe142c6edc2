// Parallel bond (Potyondy & Cundall 2004, section 2.3; paper eqs. 2-4; ../shared/PHYSICS.md).
//   R_bar = lambda min(RA, RB), A = 2 R_bar t, I = t (2 R_bar)^3 / 12, t = 1.
//   kn_bar = Ec_bar / (RA + RB) (Pa/m), ks_bar = kn_bar / (kn_bar/ks_bar).
//   dT = kn_bar A dUn (T positive in tension), dV = -ks_bar A dUs, dM = -kn_bar I dtheta.
//   sigma_max = T/A + |M| R_bar / I, tau_max = |V| / A; sigma_max >= sigma_c: tension crack,
//   else tau_max >= tau_c: shear crack. Forces are stored as scalars along the current n and t, so they
//   rotate with the bond (in 2D this is exactly PFC's rotation of the stored force vector).
#pragma once

#include <cmath>
#include <cstdint>

#include "core/pair_kinematics.h"

namespace bpm2d {

enum class BondBreak : std::uint8_t { None = 0, Tension = 1, Shear = 2 };

/// Properties of one bond, fixed when the bond is created.
struct ParallelBond {
  double kn = 0.0;       ///< Pa/m, normal stiffness per unit area
  double ks = 0.0;       ///< Pa/m
  double radius = 0.0;   ///< m, R_bar
  double area = 0.0;     ///< m^2 (per metre thickness: 2 R_bar)
  double inertia = 0.0;  ///< m^4 (per metre thickness: (2 R_bar)^3 / 12)
  double sigma_c = 0.0;  ///< Pa, tensile strength
  double tau_c = 0.0;    ///< Pa, shear strength
};

/// The bond's stored forces, zero at creation.
struct ParallelBondState {
  double fn = 0.0;  ///< N, normal force, positive in tension
  double fs = 0.0;  ///< N, shear force on B along t
  double m = 0.0;   ///< N m, moment on B
};

/// A bond of the paper's eq. 2-3 between disks of radii ra and rb.
inline ParallelBond make_parallel_bond(double ra, double rb, double pb_Ec, double pb_kn_ks,
                                       double lambda, double sigma_c, double tau_c) {
  ParallelBond b;
  b.radius = lambda * (ra < rb ? ra : rb);
  b.area = 2.0 * b.radius;
  b.inertia = (2.0 * b.radius) * (2.0 * b.radius) * (2.0 * b.radius) / 12.0;
  b.kn = pb_Ec / (ra + rb);
  b.ks = b.kn / pb_kn_ks;
  b.sigma_c = sigma_c;
  b.tau_c = tau_c;
  return b;
}

/// Largest normal (tensile) and shear stress in the bond, paper eq. 4.
inline double bond_sigma_max(const ParallelBond& b, const ParallelBondState& s) {
  return s.fn / b.area + std::fabs(s.m) * b.radius / b.inertia;
}
inline double bond_tau_max(const ParallelBond& b, const ParallelBondState& s) {
  return std::fabs(s.fs) / b.area;
}

/// One step of the law. On a break the state is zeroed and no force is returned.
inline PairForce parallel_bond(const ParallelBond& b, ParallelBondState& s, const PairKinematics& k,
                               BondBreak& broke) {
  s.fn += b.kn * b.area * k.dun;
  s.fs -= b.ks * b.area * k.dus;
  s.m -= b.kn * b.inertia * k.dtheta;
  broke = BondBreak::None;
  if (bond_sigma_max(b, s) >= b.sigma_c) {
    broke = BondBreak::Tension;
  } else if (bond_tau_max(b, s) >= b.tau_c) {
    broke = BondBreak::Shear;
  }
  PairForce out;
  if (broke != BondBreak::None) {
    s = ParallelBondState{};
    return out;
  }
  out.force_b = -s.fn * k.n + s.fs * perp(k.n);
  out.moment_b = -k.lb * s.fs + s.m;
  out.moment_a = -k.la * s.fs - s.m;
  return out;
}

}  // namespace bpm2d
