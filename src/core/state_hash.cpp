#include "core/state_hash.h"

namespace bpm2d {

std::uint64_t state_hash(const World& w) {
  Fnv1a h;
  h.array(w.p.x);
  h.array(w.p.v);
  h.array(w.p.w);
  h.array(w.p.rot);
  h.array(w.clumps.x);
  h.array(w.clumps.q);
  const auto bond_states = [&h](const std::vector<ParallelBondState>& states) {
    for (const ParallelBondState& s : states) {
      const double v[4] = {s.fn, s.fs, s.m, s.damage};
      h.bytes(v, sizeof v);
    }
  };
  bond_states(w.bonds.state);
  h.array(w.bonds.intact);
  h.array(w.bonds.contact_fs);
  bond_states(w.smooth_joints.state);
  h.array(w.smooth_joints.intact);
  h.array(w.contacts.a);
  h.array(w.contacts.fs);
  h.array(w.flat_joints.intact);
  for (const FlatJointState& f : w.flat_joints.state) {  // field by field: no padding bytes
    h.bytes(f.g.data(), sizeof f.g);
    h.bytes(f.tau.data(), sizeof f.tau);
    h.bytes(&f.bonded, sizeof f.bonded);
  }
  for (const CrackEvent& c : w.cracks) {
    h.bytes(&c.step, sizeof c.step);
    h.bytes(&c.a, sizeof c.a);
    h.bytes(&c.b, sizeof c.b);
    h.bytes(&c.mode, sizeof c.mode);
  }
  return h.h;
}

}  // namespace bpm2d
