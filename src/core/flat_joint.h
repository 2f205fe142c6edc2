// Flat-joint contact (Potyondy 2012, "A flat-jointed bonded-particle material for hard rock"; PFC's
// flatjoint model), in 2D. An option beside the paper's parallel bond (PHYSICS.md "Flat joints").
//
// The pair's interface is a straight segment of length L = 2 R_bar (R_bar = lambda min(RA, RB), the
// parallel bond's radius) across the centre line at the contact point, split into N elements of
// length L_e = L / N centred at s_e = -R_bar + (e + 1/2) L_e along t. Each element e carries
//   g_e   its normal gap (m, positive opening), from the pair's relative motion at s_e:
//         dg_e = dUn - s_e dtheta (B's face point relative to A's, t = perp(n), so z x t = -n);
//   tau_e its shear stress, dtau_e = -ks dUs (the same for every element, as for the bond).
// Normal stress (tension positive): bonded sigma_e = kn g_e; unbonded sigma_e = min(kn g_e, 0).
// A bonded element breaks in tension at sigma_e >= sigma_c, else in shear at |tau_e| >= tau_c
// (the bond's drawn strengths: every element of one interface shares them). An unbonded element
// carries compression only and slides at |tau_e| = mu max(-sigma_e, 0).
// The interface sums its elements: F_n = sum sigma_e L_e (tension positive), F_s = sum tau_e L_e,
// M = sum s_e sigma_e L_e (on B), with force on B -F_n n + F_s t and moments r x F as for the bond.
//   With every element bonded: dF_n = kn L dUn, dM = -kn I_N dtheta, I_N = sum s_e^2 L_e =
//   L^3 / 12 (1 - 1/N^2) (the bond's L^3 / 12 as N grows).
// What it changes against a parallel bond plus a point contact: an interface breaks element by
// element (each break is one crack of length L_e), and once broken it still carries compression
// over its width, so it resists rotation under load (the interlock of angular grains) instead of
// rolling freely on a point contact.
// Stiffness: kn = kn_bar + kn_c / L and ks = ks_bar + ks_c / L, the bond's per-area stiffness plus
// the pair's linear contact spread over the interface, so that a bonded interface is as stiff in
// compression and shear as the bond and contact it replaces (set by flat_joint_from).
// The flat joint is a small-displacement model: the faces are not re-paired after sliding by more
// than an element. Not in the paper.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "core/linear_contact.h"
#include "core/pair_kinematics.h"
#include "core/parallel_bond.h"

namespace bpm2d {

constexpr int kMaxFlatJointElements = 4;

/// The fixed part of a flat joint: geometry, stiffness per unit area, strengths, friction.
struct FlatJoint {
  int elements = 2;      ///< N, 1..kMaxFlatJointElements
  double half = 0.0;     ///< m, R_bar (the interface is 2 R_bar long)
  double kn = 0.0;       ///< Pa/m
  double ks = 0.0;       ///< Pa/m
  double sigma_c = 0.0;  ///< Pa
  double tau_c = 0.0;    ///< Pa
  double mu = 0.0;       ///< friction of the unbonded elements
  double element_length() const { return 2.0 * half / elements; }
  double offset(int e) const { return -half + (e + 0.5) * element_length(); }
};

/// Per-element state. bonded: bit e set while element e is bonded.
struct FlatJointState {
  std::array<double, kMaxFlatJointElements> g{};    ///< m, normal gap (opening positive)
  std::array<double, kMaxFlatJointElements> tau{};  ///< Pa, shear stress
  std::uint8_t bonded = 0;
  bool any_bonded() const { return bonded != 0; }
};

/// Elements that broke in one step, by mode.
struct FlatJointBreaks {
  int tension = 0, shear = 0;
  int total() const { return tension + shear; }
};

/// The flat joint replacing a pair's parallel bond and linear contact (see the header comment).
inline FlatJoint flat_joint_from(const ParallelBond& b, const LinearContact& c, int elements) {
  FlatJoint f;
  f.elements = std::clamp(elements, 1, kMaxFlatJointElements);
  f.half = b.radius;
  const double len = 2.0 * b.radius;
  f.kn = b.kn + (len > 0.0 ? c.kn / len : 0.0);
  f.ks = b.ks + (len > 0.0 ? c.ks / len : 0.0);
  f.sigma_c = b.sigma_c;
  f.tau_c = b.tau_c;
  f.mu = c.mu;
  return f;
}

/// A fully bonded interface carrying the normal force fn (tension positive), shear force fs and
/// moment m on B (with N >= 2; one element carries no moment), its normal stress linear across
/// the interface and its shear even: the state that takes over from a bond and contact.
inline FlatJointState flat_joint_state_from(const FlatJoint& f, double fn, double fs, double m) {
  FlatJointState s;
  const double le = f.element_length();
  const double len = 2.0 * f.half;
  double inertia = 0.0;
  for (int e = 0; e < f.elements; ++e) inertia += f.offset(e) * f.offset(e) * le;
  for (int e = 0; e < f.elements; ++e) {
    const double sig = (len > 0.0 ? fn / len : 0.0) + (inertia > 0.0 ? m / inertia * f.offset(e) : 0.0);
    s.g[e] = f.kn > 0.0 ? sig / f.kn : 0.0;
    s.tau[e] = len > 0.0 ? fs / len : 0.0;
  }
  s.bonded = static_cast<std::uint8_t>((1u << f.elements) - 1u);
  return s;
}

/// Normal stress of element e (tension positive).
inline double flat_joint_sigma(const FlatJoint& f, const FlatJointState& s, int e) {
  const double sig = f.kn * s.g[e];
  return (s.bonded & (1u << e)) ? sig : std::min(sig, 0.0);
}

/// One step of the law: updates the elements, breaks those over their strength, returns the
/// interface's force and moments. fn_out, fs_out, m_out receive F_n (tension positive), F_s, M.
inline PairForce flat_joint(const FlatJoint& f, FlatJointState& s, const PairKinematics& k,
                            FlatJointBreaks& broke, double& fn_out, double& fs_out, double& m_out) {
  broke = FlatJointBreaks{};
  const double le = f.element_length();
  double fn = 0.0, fs = 0.0, m = 0.0;
  for (int e = 0; e < f.elements; ++e) {
    const double se = f.offset(e);
    s.g[e] += k.dun - se * k.dtheta;
    s.tau[e] -= f.ks * k.dus;
    const std::uint8_t bit = static_cast<std::uint8_t>(1u << e);
    if (s.bonded & bit) {
      const double sig = f.kn * s.g[e];
      if (sig >= f.sigma_c) {
        s.bonded = static_cast<std::uint8_t>(s.bonded & ~bit);
        ++broke.tension;
      } else if (std::fabs(s.tau[e]) >= f.tau_c) {
        s.bonded = static_cast<std::uint8_t>(s.bonded & ~bit);
        ++broke.shear;
      }
    }
    const double sig = flat_joint_sigma(f, s, e);
    if (!(s.bonded & bit)) {
      const double limit = f.mu * std::max(-sig, 0.0);
      s.tau[e] = std::clamp(s.tau[e], -limit, limit);
    }
    fn += sig * le;
    fs += s.tau[e] * le;
    m += se * sig * le;
  }
  fn_out = fn;
  fs_out = fs;
  m_out = m;
  PairForce out;
  out.force_b = -fn * k.n + fs * perp(k.n);
  out.moment_b = -k.lb * fs + m;
  out.moment_a = -k.la * fs - m;
  return out;
}

/// Strain energy stored in the interface (J per metre of thickness).
inline double flat_joint_energy(const FlatJoint& f, const FlatJointState& s) {
  const double le = f.element_length();
  double e = 0.0;
  for (int i = 0; i < f.elements; ++i) {
    const double sig = flat_joint_sigma(f, s, i);
    if (f.kn > 0.0) e += 0.5 * sig * sig * le / f.kn;
    if (f.ks > 0.0) e += 0.5 * s.tau[i] * s.tau[i] * le / f.ks;
  }
  return e;
}

}  // namespace bpm2d
