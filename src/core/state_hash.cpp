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
  for (const ParallelBondState& s : w.bonds.state) {
    const double v[4] = {s.fn, s.fs, s.m, s.damage};
    h.bytes(v, sizeof v);
  }
  h.array(w.bonds.intact);
  h.array(w.bonds.contact_fs);
  h.array(w.contacts.a);
  h.array(w.contacts.fs);
  for (const FlatJointState& f : w.bonds.fj_state) {  // field by field: no padding bytes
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
