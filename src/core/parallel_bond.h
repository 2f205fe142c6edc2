// Parallel bond (Potyondy & Cundall 2004, section 2.3; paper eqs. 2-4; ../shared/PHYSICS.md).
//   R_bar = lambda min(RA, RB), A = 2 R_bar t, I = t (2 R_bar)^3 / 12, t = 1.
//   kn_bar = Ec_bar / (RA + RB) (Pa/m), ks_bar = kn_bar / (kn_bar/ks_bar).
//   dT = kn_bar A dUn (T positive in tension), dV = -ks_bar A dUs, dM = -kn_bar I dtheta.
//   sigma_max = T/A + |M| R_bar / I, tau_max = |V| / A; sigma_max >= sigma_c: tension crack,
//   else tau_max >= tau_c: shear crack. Forces are stored as scalars along the current n and t, so they
//   rotate with the bond (in 2D this is exactly PFC's rotation of the stored force vector).
// Tension softening (optional, in the spirit of PFC's soft-bond model; not in the paper): with a
// softening factor zeta > 0 a bond that reaches sigma_c does not break but softens. Its opening
// beyond the strength, delta (the excess stress over kn_bar, at the bond's most stretched fibre),
// lowers the strength linearly, sigma_eff = sigma_c (1 - delta / delta_s) with delta_s = zeta
// sigma_c / kn_bar, and the stored force and moment are scaled back onto sigma_eff. The bond breaks
// (a tension crack) when delta reaches delta_s: in pure tension the force rises to sigma_c A at
// the opening u_c = sigma_c / kn_bar and falls linearly to zero at (1 + zeta) u_c. Unloading is
// elastic at kn_bar; the shear strength falls with the same damage, tau_eff = tau_c (1 - delta /
// delta_s). zeta = 0 is the brittle bond above.
#pragma once

#include <cmath>
#include <cstdint>

#include "core/kinds.h"
#include "core/pair_kinematics.h"

namespace bpm2d {

/// Properties of one bond, fixed when the bond is created.
struct ParallelBond {
  double kn = 0.0;         ///< Pa/m, normal stiffness per unit area
  double ks = 0.0;         ///< Pa/m
  double radius = 0.0;     ///< m, R_bar
  double area = 0.0;       ///< m^2 (per metre thickness: 2 R_bar)
  double inertia = 0.0;    ///< m^4 (per metre thickness: (2 R_bar)^3 / 12)
  double sigma_c = 0.0;    ///< Pa, tensile strength
  double tau_c = 0.0;      ///< Pa, shear strength
  double softening = 0.0;  ///< zeta: softening opening over the elastic opening at strength; 0 = brittle
};

/// The bond's stored forces, zero at creation.
struct ParallelBondState {
  double fn = 0.0;      ///< N, normal force, positive in tension
  double fs = 0.0;      ///< N, shear force on B along t
  double m = 0.0;       ///< N m, moment on B
  double damage = 0.0;  ///< m, opening beyond the strength (delta; softening bonds only)
};

/// A bond of the paper's eq. 2-3 between disks of radii ra and rb.
inline ParallelBond make_parallel_bond(double ra, double rb, double pb_Ec, double pb_kn_ks, double lambda,
                                       double sigma_c, double tau_c) {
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

/// Softening opening delta_s of a bond (m); 0 for a brittle bond.
inline double bond_softening_opening(const ParallelBond& b) {
  return b.softening > 0.0 ? b.softening * b.sigma_c / b.kn : 0.0;
}

/// The force and moment the bond's stored state puts on the pair.
inline PairForce bond_force(const ParallelBondState& s, const PairKinematics& k) {
  PairForce out;
  out.force_b = -s.fn * k.n + s.fs * perp(k.n);
  out.moment_b = -k.lb * s.fs + s.m;
  out.moment_a = -k.la * s.fs - s.m;
  return out;
}

/// A softening bond's check after the elastic update: damage grows by the stress above the current
/// strength, the state is scaled back onto the lowered strength, and the bond breaks when the damage
/// reaches delta_s.
inline CrackMode soften_bond(const ParallelBond& b, ParallelBondState& s) {
  const double ds = bond_softening_opening(b);
  const double strength = b.sigma_c * (1.0 - s.damage / ds);
  const double sigma = bond_sigma_max(b, s);
  if (sigma > strength) {
    s.damage += (sigma - strength) / b.kn;
    if (s.damage >= ds) return CrackMode::Tension;
    const double target = b.sigma_c * (1.0 - s.damage / ds);
    if (s.fn > 0.0) {
      const double f = target / sigma;
      s.fn *= f;
      s.m *= f;
    } else {
      // Compression on the axis: only the bending stress is above the strength.
      s.m = std::copysign((target - s.fn / b.area) * b.inertia / b.radius, s.m);
    }
  }
  if (bond_tau_max(b, s) >= b.tau_c * (1.0 - s.damage / ds)) return CrackMode::Shear;
  return CrackMode::None;
}

/// One step of the law. On a break the state is zeroed and no force is returned.
inline PairForce parallel_bond(const ParallelBond& b, ParallelBondState& s, const PairKinematics& k,
                               CrackMode& broke) {
  s.fn += b.kn * b.area * k.dun;
  s.fs -= b.ks * b.area * k.dus;
  s.m -= b.kn * b.inertia * k.dtheta;
  broke = CrackMode::None;
  if (b.softening > 0.0) {
    broke = soften_bond(b, s);
  } else if (bond_sigma_max(b, s) >= b.sigma_c) {
    broke = CrackMode::Tension;
  } else if (bond_tau_max(b, s) >= b.tau_c) {
    broke = CrackMode::Shear;
  }
  if (broke != CrackMode::None) {
    s = ParallelBondState{};
    return PairForce{};
  }
  return bond_force(s, k);
}

}  // namespace bpm2d
