#include "core/checkpoint.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

namespace bpm2d {

// Structs field by field (their padding is not state). Each size check fails the build when a
// field is added, so that the new field is added here too (and kWorldBytesVersion bumped). The
// sizes count padding: Vec2 is 16-byte aligned, so a struct holding one rounds up to 16.
template <class A>
void io(A& a, LinearContact& c) {
  static_assert(sizeof(LinearContact) == 4 * sizeof(double), "a field was added: serialise it here");
  io(a, c.kn), io(a, c.ks), io(a, c.mu), io(a, c.gap);
}
template <class A>
void io(A& a, ParallelBond& b) {
  static_assert(sizeof(ParallelBond) == 8 * sizeof(double), "a field was added: serialise it here");
  io(a, b.kn), io(a, b.ks), io(a, b.radius), io(a, b.area), io(a, b.inertia), io(a, b.sigma_c),
      io(a, b.tau_c);
  io(a, b.softening);
}
template <class A>
void io(A& a, ParallelBondState& s) {
  static_assert(sizeof(ParallelBondState) == 4 * sizeof(double), "a field was added: serialise it here");
  io(a, s.fn), io(a, s.fs), io(a, s.m), io(a, s.damage);
}
template <class A>
void io(A& a, FlatJoint& j) {
  static_assert(sizeof(FlatJoint) == 7 * sizeof(double), "a field was added: serialise it here");
  io(a, j.elements), io(a, j.half), io(a, j.kn), io(a, j.ks), io(a, j.sigma_c), io(a, j.tau_c), io(a, j.mu);
}
template <class A>
void io(A& a, FlatJointState& s) {
  static_assert(sizeof(FlatJointState) == (2 * kMaxFlatJointElements + 1) * sizeof(double),
                "a field was added: serialise it here");
  io(a, s.g), io(a, s.tau), io(a, s.bonded);
}
template <class A>
void io(A& a, FlatJointBreaks& b) {
  static_assert(sizeof(FlatJointBreaks) == 2 * sizeof(int), "a field was added: serialise it here");
  io(a, b.tension), io(a, b.shear);
}
template <class A>
void io(A& a, CrackEvent& c) {
  static_assert(sizeof(CrackEvent) == 10 * sizeof(double), "a field was added: serialise it here");
  io(a, c.step), io(a, c.time), io(a, c.a), io(a, c.b), io(a, c.position), io(a, c.normal), io(a, c.length);
  io(a, c.mode), io(a, c.kind);
}
template <class A>
void io(A& a, Wall& w) {
  // radius (the thirteenth) is the bytes' trailer (deserialize_world), so that bytes without it
  // read as flat walls.
  static_assert(sizeof(Wall) == 12 * sizeof(double) && offsetof(Wall, radius) == 11 * sizeof(double),
                "a field was added: serialise it here");
  io(a, w.point), io(a, w.normal), io(a, w.velocity), io(a, w.kn), io(a, w.active), io(a, w.force),
      io(a, w.ks);
  io(a, w.mu);
}
template <class A>
void io(A& a, JointPlane& j) {
  static_assert(sizeof(JointPlane) == 4 * sizeof(double), "a field was added: serialise it here");
  io(a, j.normal), io(a, j.offset);
}
template <class A>
void io(A& a, SolverSettings& s) {
  static_assert(sizeof(SolverSettings) == 6 * sizeof(double), "a field was added: serialise it here");
  io(a, s.damping), io(a, s.dt_safety), io(a, s.dt), io(a, s.mass_scale), io(a, s.body_scaling);
  io(a, s.fix_rotation), io(a, s.threads), io(a, s.adapt_threads), io(a, s.parallel_min_particles);
}
template <class A>
void io(A& a, WallSettings& s) {
  static_assert(sizeof(WallSettings) == sizeof(double), "a field was added: serialise it here");
  io(a, s.kn_factor);
}
template <class A>
void io(A& a, BondRef& r) {
  io(a, r.law), io(a, r.k);
}
template <class A>
void io(A& a, Adjacency& j) {
  io(a, j.offset), io(a, j.entry);
}

namespace {

/// Throws unless every index of `idx` is in [0, n).
void check_indices(const std::vector<std::int32_t>& idx, std::size_t n, const char* what) {
  for (std::int32_t i : idx)
    if (i < 0 || static_cast<std::size_t>(i) >= n)
      throw CheckpointError(std::string("the World's bytes hold ") + what + " index " + std::to_string(i) +
                            " outside [0, " + std::to_string(n) + ")");
}

void check_size(std::size_t got, std::size_t want, const char* what) {
  if (got != want)
    throw CheckpointError(std::string("the World's bytes hold ") + std::to_string(got) + " " + what +
                          " where " + std::to_string(want) + " belong");
}

/// An adjacency the step will use as it is: n + 1 offsets from 0, in order, up to its entries,
/// and every entry 2 k + side with k one of `count` interactions.
void check_adjacency(const Adjacency& adj, std::size_t n, std::size_t count, const char* what) {
  check_size(adj.offset.size(), n + 1, what);
  bool ordered = adj.offset.front() == 0 && static_cast<std::size_t>(adj.offset.back()) == adj.entry.size();
  for (std::size_t i = 0; ordered && i < n; ++i) ordered = adj.offset[i] <= adj.offset[i + 1];
  if (!ordered) throw CheckpointError(std::string("the World's bytes hold ") + what + " out of order");
  for (std::int32_t e : adj.entry)
    if (e < 0 || static_cast<std::size_t>(e >> 1) >= count)
      throw CheckpointError(std::string("the World's bytes hold ") + what + " naming interaction " +
                            std::to_string(e >> 1) + " of " + std::to_string(count));
}

}  // namespace

/// The one list of what a World's bytes hold, in order, for writing and reading alike.
struct WorldArchive {
  template <class A>
  static void io_all(A& a, World& w) {
    Particles& p = w.p;
    io(a, p.x), io(a, p.v), io(a, p.f), io(a, p.w), io(a, p.moment), io(a, p.rot), io(a, p.r), io(a, p.mass);
    io(a, p.inertia), io(a, p.scale_t), io(a, p.scale_r), io(a, p.kn), io(a, p.ks), io(a, p.mu),
        io(a, p.material);
    io(a, p.fixed), io(a, p.x_ref), io(a, p.clump), io(a, p.layer);
    Contacts& c = w.contacts;
    io(a, c.a), io(a, c.b), io(a, c.law), io(a, c.fs), io(a, c.fn);
    Bonds& b = w.bonds;
    io(a, b.a), io(a, b.b), io(a, b.law), io(a, b.state), io(a, b.contact), io(a, b.contact_fs),
        io(a, b.contact_fn);
    io(a, b.intact), io(a, b.kind), io(a, b.broke);
    SmoothJoints& s = w.smooth_joints;
    io(a, s.a), io(a, s.b), io(a, s.law), io(a, s.contact), io(a, s.state), io(a, s.contact_fn),
        io(a, s.intact);
    io(a, s.side), io(a, s.broke);
    FlatJoints& f = w.flat_joints;
    io(a, f.a), io(a, f.b), io(a, f.joint), io(a, f.state), io(a, f.broke), io(a, f.intact), io(a, f.kind),
        io(a, f.net);
    io(a, f.contact_fn), io(a, f.bond), io(a, f.contact);
    io(a, w.walls);
    Clumps& k = w.clumps;
    io(a, k.x), io(a, k.v), io(a, k.w), io(a, k.q), io(a, k.mass), io(a, k.inertia), io(a, k.scale_t),
        io(a, k.scale_r);
    io(a, k.offset), io(a, k.members), io(a, k.rel0);
    io(a, w.cracks), io(a, w.joint_planes);
    io(a, w.step_), io(a, w.wall_settings_);
    io(a, w.dt_), io(a, w.time_), io(a, w.step_count_), io(a, w.skin_), io(a, w.rmax_), io(a, w.rmin_);
    io(a, w.blowup_guard_), io(a, w.friction_override_), io(a, w.need_rebuild_), io(a, w.breaks_pending_);
    io(a, w.max_disp2_), io(a, w.x_build_), io(a, w.wall_build_), io(a, w.bond_order_), io(a, w.contact_adj_);
    io(a, w.bond_adj_);
    std::vector<Vec2> slot_f;
    std::vector<double> slot_m;
    if (!A::reading)
      for (const World::Slot& sl : w.slots_) slot_f.push_back(sl.f), slot_m.push_back(sl.m);
    io(a, slot_f), io(a, slot_m);
    if (A::reading) {
      check_size(slot_m.size(), slot_f.size(), "slot moments");
      w.slots_.resize(slot_f.size());
      for (std::size_t i = 0; i < slot_f.size(); ++i) w.slots_[i] = World::Slot{slot_f[i], slot_m[i]};
      w.contact_skip_ = World::ContactSkip::Unknown;
    }
    io(a, w.slot_offset_), io(a, w.contact_slot_), io(a, w.bond_slot_), io(a, w.smooth_slot_),
        io(a, w.flat_slot_);
    io(a, w.bodies_), io(a, w.free_bodies_), io(a, w.bodies_dirty_), io(a, w.bond_adj_dirty_),
        io(a, w.wall_candidates_);
    io(a, w.wall_mask_), io(a, w.wall_fn_), io(a, w.wall_fs_);
  }

  /// Sizes and indices that must fit together before a step may touch them.
  static void check(const World& w) {
    const std::size_t n = w.p.x.size();
    const Particles& p = w.p;
    for (std::size_t m : {p.v.size(), p.f.size(), p.w.size(), p.moment.size(), p.rot.size(), p.r.size(),
                          p.mass.size(), p.inertia.size(), p.scale_t.size(), p.scale_r.size(), p.kn.size(),
                          p.ks.size(), p.mu.size(), p.material.size(), p.fixed.size(), p.x_ref.size(),
                          p.clump.size(), p.layer.size(), w.x_build_.size()})
      check_size(m, n, "particle values");
    // Radii positive and the largest of them covered by rmax_: the neighbour search's cell and
    // skin come from it, and a World with particles but no positive rmax_ would skip the rebuild
    // and step on slot arrays the checks below leave to that rebuild (a fuzzed input did).
    for (double r : p.r)
      if (!(r > 0.0 && std::isfinite(r)))
        throw CheckpointError("the World's bytes hold a particle of radius " + std::to_string(r));
    if (n > 0 && !(std::isfinite(w.rmax_) && w.rmax_ >= *std::max_element(p.r.begin(), p.r.end())))
      throw CheckpointError("the World's bytes hold a largest radius " + std::to_string(w.rmax_) +
                            " below a particle's");
    // The rules come from the scenario, set before the bytes are read (checkpoint.h).
    check_indices(p.material, w.rules.materials.size(), "a particle's material (are the World's rules set?)");
    check_indices(w.contacts.a, n, "a contact's particle");
    check_indices(w.contacts.b, n, "a contact's particle");
    for (std::size_t m :
         {w.contacts.b.size(), w.contacts.law.size(), w.contacts.fs.size(), w.contacts.fn.size()})
      check_size(m, w.contacts.a.size(), "contact values");
    const Bonds& b = w.bonds;
    check_indices(b.a, n, "a bond's particle"), check_indices(b.b, n, "a bond's particle");
    for (std::size_t m : {b.b.size(), b.law.size(), b.state.size(), b.contact.size(), b.contact_fs.size(),
                          b.contact_fn.size(), b.intact.size(), b.kind.size(), b.broke.size()})
      check_size(m, b.a.size(), "bond values");
    const SmoothJoints& s = w.smooth_joints;
    check_indices(s.a, n, "a smooth joint's particle"), check_indices(s.b, n, "a smooth joint's particle");
    for (std::size_t m : {s.b.size(), s.law.size(), s.contact.size(), s.state.size(), s.contact_fn.size(),
                          s.intact.size(), s.side.size(), s.broke.size()})
      check_size(m, s.a.size(), "smooth-joint values");
    const FlatJoints& f = w.flat_joints;
    check_indices(f.a, n, "a flat joint's particle"), check_indices(f.b, n, "a flat joint's particle");
    for (std::size_t m : {f.b.size(), f.joint.size(), f.state.size(), f.broke.size(), f.intact.size(),
                          f.kind.size(), f.net.size(), f.contact_fn.size(), f.bond.size(), f.contact.size()})
      check_size(m, f.a.size(), "flat-joint values");
    const Clumps& k = w.clumps;
    for (std::size_t m : {k.v.size(), k.w.size(), k.q.size(), k.mass.size(), k.inertia.size(),
                          k.scale_t.size(), k.scale_r.size()})
      check_size(m, k.x.size(), "clump values");
    if (!k.x.empty() || !k.offset.empty()) check_size(k.offset.size(), k.x.size() + 1, "clump offsets");
    check_size(k.rel0.size(), k.members.size(), "clump member offsets");
    check_indices(k.members, n, "a clump member");
    for (std::size_t c = 0; c < k.x.size(); ++c)
      if (k.offset[c] < 0 || k.offset[c] > k.offset[c + 1] ||
          static_cast<std::size_t>(k.offset[c + 1]) > k.members.size())
        throw CheckpointError("the World's bytes hold clump offsets out of order");
    for (std::int32_t c : p.clump)
      if (c >= static_cast<std::int32_t>(k.x.size()))
        throw CheckpointError("the World's bytes hold a particle in a clump that does not exist");
    // Every clump has members, each of them its own (the body list is built from the first).
    for (std::size_t c = 0; c < k.x.size(); ++c) {
      if (k.offset[c] == k.offset[c + 1])
        throw CheckpointError("the World's bytes hold a clump with no member");
      for (std::int32_t m = k.offset[c]; m < k.offset[c + 1]; ++m)
        if (p.clump[static_cast<std::size_t>(k.members[static_cast<std::size_t>(m)])] !=
            static_cast<std::int32_t>(c))
          throw CheckpointError("the World's bytes hold a clump member that belongs to another clump");
    }
    check_size(w.wall_build_.size(), w.walls.size(), "wall build positions");
    for (const auto& cand : w.wall_candidates_) check_indices(cand, n, "a wall candidate");
    if (!w.need_rebuild_) {
      check_size(w.wall_candidates_.size(), w.walls.size(), "wall candidate lists");
      check_size(w.wall_mask_.size(), n, "wall masks");
      check_size(w.wall_fn_.size(), w.walls.size() * n, "wall forces");
      check_size(w.wall_fs_.size(), w.walls.size() * n, "wall shear forces");
    }
    for (const BondRef& r : w.bond_order_) {
      const std::size_t size = r.law == BondLaw::Parallel ? b.size()
                               : r.law == BondLaw::Smooth ? s.size()
                                                          : f.size();
      if (r.k < 0 || static_cast<std::size_t>(r.k) >= size)
        throw CheckpointError("the World's bytes hold a bond reference outside its array");
    }
    // The bonded pairs' slots are read even by a rebuild (build_slots carries each pair's force
    // over from its old slot): in range whatever the flags say.
    for (const auto* slots : {&w.bond_slot_, &w.smooth_slot_, &w.flat_slot_})
      check_indices(*slots, w.slots_.size(), "a bonded pair's slot");
    if (!w.need_rebuild_ && !w.bond_adj_dirty_) {
      check_size(w.slot_offset_.size(), n + 1, "slot offsets");
      check_size(w.contact_slot_.size(), 2 * w.contacts.size(), "contact slots");
      check_size(w.bond_slot_.size(), 2 * b.size(), "bond slots");
      check_size(w.smooth_slot_.size(), 2 * s.size(), "smooth-joint slots");
      check_size(w.flat_slot_.size(), 2 * f.size(), "flat-joint slots");
      check_indices(w.slot_offset_, w.slots_.size() + 1, "a slot offset");  // may be one past the last
      for (const auto* slots : {&w.contact_slot_, &w.bond_slot_, &w.smooth_slot_, &w.flat_slot_})
        check_indices(*slots, w.slots_.size(), "a slot");
    }
    // The adjacencies the next step uses without rebuilding them: the contacts' until the next
    // neighbour build, the bonded pairs' until the bonds change.
    if (!w.need_rebuild_) check_adjacency(w.contact_adj_, n, w.contacts.size(), "contact adjacency offsets");
    if (!w.bond_adj_dirty_) check_adjacency(w.bond_adj_, n, w.bond_order_.size(), "bond adjacency offsets");
    if (!w.bodies_dirty_) {
      if (w.free_bodies_ < 0 || static_cast<std::size_t>(w.free_bodies_) > w.bodies_.size())
        throw CheckpointError("the World's bytes hold more free bodies than bodies");
      for (std::size_t j = 0; j < w.bodies_.size(); ++j) {
        const std::int32_t body = w.bodies_[j];
        if ((body >= 0) != (j < static_cast<std::size_t>(w.free_bodies_)))
          throw CheckpointError("the World's bytes hold a body list out of order");
        if (body >= 0 ? static_cast<std::size_t>(body) >= n : static_cast<std::size_t>(~body) >= k.x.size())
          throw CheckpointError("the World's bytes hold a body that does not exist");
      }
    }
  }
};

std::string serialize_world(const World& w) {
  ByteWriter out;
  WorldArchive::io_all(out, const_cast<World&>(w));  // the writer only reads
  // The trailer: the walls' radii (version 3; bytes of version 2 end before it, all walls flat).
  std::vector<double> radii;
  for (const Wall& wall : w.walls) radii.push_back(wall.radius);
  io(out, radii);
  return std::move(out.out);
}

void deserialize_world(std::string_view bytes, World& w) {
  World next;
  next.rules = w.rules;
  ByteReader in{bytes};
  WorldArchive::io_all(in, next);
  if (in.pos != bytes.size()) {
    std::vector<double> radii;
    io(in, radii);
    check_size(radii.size(), next.walls.size(), "wall radii");
    for (std::size_t k = 0; k < radii.size(); ++k) {
      if (!(radii[k] >= 0.0) || !std::isfinite(radii[k]))
        throw CheckpointError("the World's bytes hold a wall of radius " + std::to_string(radii[k]));
      next.walls[k].radius = radii[k];
    }
  }
  if (in.pos != bytes.size())
    throw CheckpointError("the World's bytes have " + std::to_string(bytes.size() - in.pos) +
                          " bytes left over: another format or another version");
  WorldArchive::check(next);
  w = std::move(next);
}

}  // namespace bpm2d
