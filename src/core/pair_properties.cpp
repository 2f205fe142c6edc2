#include "core/pair_properties.h"

#include <algorithm>

namespace bpm2d {

namespace {

const MaterialSettings& weaker_tensile(const MaterialSettings& a, const MaterialSettings& b) {
  return a.pb_tensile.mean <= b.pb_tensile.mean ? a : b;
}
const MaterialSettings& weaker_shear(const MaterialSettings& a, const MaterialSettings& b) {
  return a.pb_shear.mean <= b.pb_shear.mean ? a : b;
}
}  // namespace

ContactKind PairRules::kind(const PairEnds& e) const {
  const bool clumped = e.clump_a >= 0 || e.clump_b >= 0;
  if (joints.enabled && e.layer_a != e.layer_b && (!joints.unclumped_only || !clumped))
    return ContactKind::Joint;
  return clumped ? ContactKind::ClumpInterface : ContactKind::Matrix;
}

LinearContact PairRules::contact(const PairEnds& e, double kn_a, double kn_b, double ks_a,
                                 double ks_b) const {
  LinearContact c;
  const ContactKind k = kind(e);
  if (k == ContactKind::Joint) {
    c.kn = kThickness * joint.Ec;  // j_kn read as the pair's modulus, like t Ec for equal disks
    c.ks = c.kn / joint.kn_ks;
    c.mu = joint.mu;
    return c;
  }
  const MaterialSettings& ma = materials[static_cast<std::size_t>(e.mat_a)];
  const MaterialSettings& mb = materials[static_cast<std::size_t>(e.mat_b)];
  c.mu = std::min(ma.mu, mb.mu);
  if (e.mat_a == e.mat_b) {
    c.kn = series_stiffness(kn_a, kn_b);
    c.ks = series_stiffness(ks_a, ks_b);
    return c;
  }
  // A clump particle against the matrix.
  const MaterialSettings& clump = e.mat_a == 1 ? ma : mb;
  const MaterialSettings& matrix = e.mat_a == 1 ? mb : ma;
  switch (clumps.interface_stiffness) {
    case InterfaceRule::Series:
      c.kn = series_stiffness(kn_a, kn_b);
      c.ks = series_stiffness(ks_a, ks_b);
      break;
    case InterfaceRule::Clump:
      c.kn = kThickness * clump.Ec;
      c.ks = c.kn / clump.kn_ks;
      break;
    case InterfaceRule::Matrix:
      c.kn = kThickness * matrix.Ec;
      c.ks = c.kn / matrix.kn_ks;
      break;
    case InterfaceRule::Weaker:
      c.kn = kThickness * std::min(clump.Ec, matrix.Ec);
      c.ks = std::min(kThickness * clump.Ec / clump.kn_ks, kThickness * matrix.Ec / matrix.kn_ks);
      break;
  }
  switch (clumps.interface_strength) {
    case InterfaceRule::Clump: c.mu = clump.mu; break;
    case InterfaceRule::Matrix: c.mu = matrix.mu; break;
    default: c.mu = std::min(clump.mu, matrix.mu); break;
  }
  return c;
}

ParallelBond PairRules::bond(const PairEnds& e, Random& rng) const {
  auto from = [&](const MaterialSettings& m, const MaterialSettings& ten, const MaterialSettings& sh) {
    const double sc = rng.truncated_normal(ten.pb_tensile.mean, ten.pb_tensile.std, ten.pb_tensile.min);
    const double tc = rng.truncated_normal(sh.pb_shear.mean, sh.pb_shear.std, sh.pb_shear.min);
    ParallelBond b = make_parallel_bond(e.ra, e.rb, m.pb_Ec, m.pb_kn_ks, m.pb_lambda, sc, tc);
    b.softening = ten.pb_softening;  // with the tensile strength it scales
    if (m.pb_kn > 0.0) {
      b.kn = m.pb_kn;
      b.ks = m.pb_kn / m.pb_kn_ks;
    }
    return b;
  };
  const ContactKind k = kind(e);
  if (k == ContactKind::Joint) return from(joint, joint, joint);
  const MaterialSettings& ma = materials[static_cast<std::size_t>(e.mat_a)];
  const MaterialSettings& mb = materials[static_cast<std::size_t>(e.mat_b)];
  if (e.mat_a == e.mat_b) return from(ma, ma, ma);
  const MaterialSettings& clump = e.mat_a == 1 ? ma : mb;
  const MaterialSettings& matrix = e.mat_a == 1 ? mb : ma;
  // Strengths (and the radius multiplier) by the strength rule.
  const MaterialSettings* ten = &matrix;
  const MaterialSettings* sh = &matrix;
  switch (clumps.interface_strength) {
    case InterfaceRule::Clump: ten = sh = &clump; break;
    case InterfaceRule::Matrix: ten = sh = &matrix; break;
    default:
      ten = &weaker_tensile(clump, matrix);
      sh = &weaker_shear(clump, matrix);
      break;
  }
  ParallelBond b = from(*ten, *ten, *sh);
  b.sigma_c *= clumps.interface_strength_scale;
  b.tau_c *= clumps.interface_strength_scale;
  // Stiffness by the stiffness rule.
  const double Ea = ma.pb_Ec, Eb = mb.pb_Ec;
  switch (clumps.interface_stiffness) {
    case InterfaceRule::Series:
      // Two half-beams in series, each of its own particle's modulus and radius as length:
      // kn_bar = 1 / (RA/EA + RB/EB), which is E / (RA + RB) when the moduli agree (eq. 3).
      b.kn = 1.0 / (e.ra / Ea + e.rb / Eb);
      b.ks = 1.0 / (e.ra * ma.pb_kn_ks / Ea + e.rb * mb.pb_kn_ks / Eb);
      break;
    case InterfaceRule::Clump:
      b.kn = clump.pb_Ec / (e.ra + e.rb);
      b.ks = b.kn / clump.pb_kn_ks;
      break;
    case InterfaceRule::Matrix:
      b.kn = matrix.pb_Ec / (e.ra + e.rb);
      b.ks = b.kn / matrix.pb_kn_ks;
      break;
    case InterfaceRule::Weaker:
      b.kn = std::min(clump.pb_Ec, matrix.pb_Ec) / (e.ra + e.rb);
      b.ks = std::min(clump.pb_Ec / clump.pb_kn_ks, matrix.pb_Ec / matrix.pb_kn_ks) / (e.ra + e.rb);
      break;
  }
  return b;
}

}  // namespace bpm2d
