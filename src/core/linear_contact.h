// Linear contact model (Potyondy & Cundall 2004, section 2.2; ../shared/PHYSICS.md "Linear contact").
//   Fn = kn U (compression only); Fs <- Fs - ks dUs, |Fs| <= mu Fn.
// An open flaw (flaws.h) carries a gap g: U is replaced by U - g, so it takes no load until closed.
// Particle stiffnesses are kn_p = 2 t Ec (paper eq. 3 and Fig. 3a) and combine in series:
//   kn = knA knB / (knA + knB), so two equal disks give kn = t Ec, a beam of modulus Ec.
#pragma once

#include <cmath>

#include "core/pair_kinematics.h"

namespace bpm2d {

struct LinearContact {
  double kn = 0.0;  ///< N/m, contact (series) normal stiffness
  double ks = 0.0;  ///< N/m, contact shear stiffness
  double mu = 0.0;  ///< friction coefficient
  /// m, an initial aperture the pair must close before it carries load: U_eff = U - gap (a
  /// pre-existing open microcrack, flaws.h); 0 for every ordinary contact.
  double gap = 0.0;
};

/// Series combination of two springs (0 if either is 0).
inline double series_stiffness(double ka, double kb) {
  return (ka > 0.0 && kb > 0.0) ? ka * kb / (ka + kb) : 0.0;
}

/// One step of the law. fs is the stored shear force on B along t; it is reset when the disks
/// separate (the contact ceases to exist). fn_out receives the normal force (compression positive).
inline PairForce linear_contact(const LinearContact& c, double& fs, const PairKinematics& k, double& fn_out) {
  PairForce out;
  const double u = k.overlap - c.gap;
  if (u <= 0.0) {
    fs = 0.0;
    fn_out = 0.0;
    return out;
  }
  const double fn = c.kn * u;
  fs -= c.ks * k.dus;
  const double limit = c.mu * fn;
  if (fs > limit) fs = limit;
  if (fs < -limit) fs = -limit;
  fn_out = fn;
  out.force_b = fn * k.n + fs * perp(k.n);
  // r x F with r_B = -lb n and r_A = la n; only the tangential part gives a moment.
  out.moment_b = -k.lb * fs;
  out.moment_a = -k.la * fs;
  return out;
}

}  // namespace bpm2d
