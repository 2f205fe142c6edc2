// The World: particles, walls, contacts and bonded pairs as structures of arrays, and the time step.
//
// Layout (STYLE.md habits 1-3): what the force loop touches every step (positions, velocities,
// forces) is kept apart from properties (radius, mass, stiffness) and bookkeeping (ids). Contacts
// are one array; bonded pairs are one array per law (Bonds: the paper's parallel bond with its
// linear contact; SmoothJoints; FlatJoints), each swept by its own loop without a branch on the
// law. Each law is a pure function of its parameters, its stored state and the relative motion
// (linear_contact.h, parallel_bond.h, smooth_joint.h, flat_joint.h). The pair rule routes a pair
// to its array at genesis (install_bonds; install_flat_joints moves bonds to flat joints).
// bond_order() merges the three arrays by pair (a, b): the gather sums, the crack log lists and the
// reports visit bonded pairs in that order, so where a pair's law lives changes no bit.
// Adding a law: its pure function, its array, its loop in sweep_interactions and its case in the
// BondRef switches (bonded_pair, stiffness_sums, collect_breaks, strain_energy, permute).
//
// The step (World::step), in order:
//   1. if any particle or wall has moved more than half the skin since the last neighbour build,
//      rebuild the contact list from the cell grid (contacts keep their shear force across rebuilds)
//      and the gather slots;
//   2. one parallel region: the contact law over the contact array and each bond law over its
//      array, each interaction writing its two results into the slots of its particles (no race,
//      no order dependence; parallel bonds four at a time in AVX2 lanes where the CPU has them,
//      the scalar laws' bits exactly: pair_lanes.h); one barrier; then the body sweep: a
//      free particle sums its slots in order, adds wall forces, is damped and integrated; a clump
//      does that sum for each member, then moves as one rigid body and places its members;
//   3. serially, in index order: sum wall reactions, append broken bonds to the crack log.
// Rejected alternatives: atomics or per-thread force buffers for the scatter (either depends on the
// thread count or costs a reduction over N per thread); a merged contact+bond array (bonds are fixed
// at genesis while contacts change; one array each keeps the loops branch-free); a separate clump
// loop (a third barrier per step). Because every sum runs in a fixed order independent of the
// thread partition, results are bit-identical for any number of threads, not only for a fixed one
// (tests/test_determinism.cpp checks 1, 2 and 3 threads on the parallel path).
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/blowup.h"
#include "core/body_lanes.h"
#include "core/flat_joint.h"
#include "core/kinds.h"
#include "core/linear_contact.h"
#include "core/neighbor_grid.h"
#include "core/pair_lanes.h"
#include "core/pair_properties.h"
#include "core/parallel_bond.h"
#include "core/settings.h"
#include "core/thread_governor.h"
#include "core/vec2.h"
#include "core/work_split.h"

namespace bpm2d {

/// A rigid line: the points p with (p - point).normal = 0; particles live on the side the normal
/// points to. Moves with a prescribed velocity. Frictionless unless mu > 0: then each particle
/// touching it carries an incremental shear force (stiffness ks, Coulomb limit mu fn) along the
/// wall, and the moment of that force about its centre.
struct Wall {
  Vec2 point{0.0, 0.0};
  Vec2 normal{0.0, 1.0};
  Vec2 velocity{0.0, 0.0};
  double kn = 0.0;  ///< N/m
  bool active = true;
  double force = 0.0;  ///< N, normal reaction summed over its contacts in the last step (>= 0)
  double ks = 0.0;     ///< N/m, shear stiffness (used only when mu > 0)
  double mu = 0.0;     ///< Coulomb friction coefficient against particles
  /// m; 0: a flat wall through `point`. > 0: a concave circular jaw (ISRM's Brazilian jaws) of this
  /// radius, its deepest point at `point` and its centre at point + radius normal: a particle
  /// inside the circle is pushed toward the centre where it reaches past the circle. The whole
  /// circle acts, so it suits a specimen the circle contains (a disk of a smaller radius).
  double radius = 0.0;
  /// Particle at x of radius r against this wall: its penetration (> 0: touching) and the unit
  /// direction the wall pushes it along.
  double penetration(const Vec2& x, double r, Vec2& n) const {
    if (radius <= 0.0) {
      n = normal;
      return r - (x - point).dot(normal);
    }
    const Vec2 d = point + radius * normal - x;
    const double dist = d.norm();
    n = dist > 0.0 ? Vec2(d / dist) : normal;
    return dist + r - radius;
  }
};

/// A joint plane (schistosity): the points p with normal.p = offset.
struct JointPlane {
  Vec2 normal{0.0, 1.0};
  double offset = 0.0;  ///< m
};

/// A fixed time step above the critical one: the run would blow up, so it is refused.
class UnstableTimeStep : public std::runtime_error {
 public:
  UnstableTimeStep(double dt, double critical)
      : std::runtime_error("fixed time step " + std::to_string(dt) + " s is above the critical step " +
                           std::to_string(critical) + " s of this assembly"),
        dt(dt),
        critical(critical) {}
  double dt, critical;
};

/// A broken bond, as appended to the crack log.
struct CrackEvent {
  std::int64_t step = 0;
  double time = 0.0;  ///< s
  std::int32_t a = 0, b = 0;
  Vec2 position{0.0, 0.0};  ///< contact point
  Vec2 normal{1.0, 0.0};    ///< bond normal (A to B)
  double length = 0.0;      ///< m, 2 R_bar
  CrackMode mode = CrackMode::Tension;
  ContactKind kind = ContactKind::Matrix;
};

struct Particles {
  // hot: touched by every step
  std::vector<Vec2> x, v, f;
  std::vector<double> w, moment, rot;
  // properties
  std::vector<double> r, mass, inertia;  ///< mass and inertia include mass scaling
  /// Per-body density scaling (SolverSettings::body_scaling) of the translational and rotational
  /// inertia in the equations of motion: 1 = none. Set by World::update_dt.
  std::vector<double> scale_t, scale_r;
  std::vector<double> kn, ks, mu;      ///< particle stiffnesses kn_p = 2 t Ec, ks_p, friction
  std::vector<std::int32_t> material;  ///< index into World::rules.materials
  /// Degrees of freedom whose velocity is prescribed (PFC's "fix"): bit 0 x, bit 1 y, bit 2 rotation.
  std::vector<std::uint8_t> fixed;
  // bookkeeping
  std::vector<Vec2> x_ref;          ///< reference position for displacement output
  std::vector<std::int32_t> clump;  ///< clump (rigid grain) id, -1 = unclumped
  std::vector<std::int32_t> layer;  ///< index of the band between joint planes, -1 = none
  std::size_t size() const { return x.size(); }
};

/// Unbonded contacts: pairs within the neighbour skin that have no entry in Bonds.
struct Contacts {
  std::vector<std::int32_t> a, b;  ///< a < b, sorted by (a, b)
  std::vector<LinearContact> law;
  std::vector<double> fs;  ///< stored shear force
  std::vector<double> fn;  ///< last normal force (output)
  std::size_t size() const { return a.size(); }
};

/// The three laws a bonded pair can have; each has its own array, swept by its own loop.
enum class BondLaw : std::uint8_t { Parallel = 0, Smooth = 1, Flat = 2 };

/// One bonded pair, named by its law's array and its index there.
struct BondRef {
  BondLaw law = BondLaw::Parallel;
  std::int32_t k = 0;
};

/// What every bonded pair reports, whatever its law (outputs, figures, counts).
struct BondedPair {
  std::int32_t a = 0, b = 0;
  ContactKind kind = ContactKind::Matrix;
  bool intact = false;       ///< bonded (a flat joint: any element bonded)
  double tension = 0.0;      ///< N, bond force along the normal, tension positive (0 when unbonded)
  double compression = 0.0;  ///< N, normal force of the pair's contact, compression positive
  PairForce force;           ///< the pair's total force in the last step
};

/// Bonded contacts, PFC's linear parallel-bond model: each entry is a pair that was bonded at
/// genesis, with its linear contact (active while the disks overlap) and its parallel bond (until
/// it breaks). The pair keeps its entry after the bond breaks, as a plain contact; the contact
/// list holds only pairs that were never bonded, so no pair is swept twice.
struct Bonds {
  std::vector<std::int32_t> a, b;  ///< a < b, sorted by (a, b)
  std::vector<ParallelBond> law;
  std::vector<ParallelBondState> state;
  std::vector<LinearContact> contact;  ///< the pair's linear contact
  std::vector<double> contact_fs;      ///< its stored shear force
  std::vector<double> contact_fn;      ///< its last normal force (output)
  std::vector<std::uint8_t> intact;
  std::vector<ContactKind> kind;
  std::vector<CrackMode> broke;  ///< set in the step in which the bond broke
  std::size_t size() const { return a.size(); }
  std::size_t count_intact() const;
};

/// Smooth joints (smooth_joint.h): the pairs across a joint plane when joint.smooth is on. The
/// pair rule routes them here at genesis (World::install_bonds); their kind is Joint.
struct SmoothJoints {
  std::vector<std::int32_t> a, b;  ///< a < b, sorted by (a, b)
  std::vector<ParallelBond> law;   ///< the joint set's bond stiffnesses, area and strengths
  /// The pair's linear contact: its mu is the joint's friction; its kn and ks enter only the
  /// critical-step estimate (the joint's own springs act in its place), its gap only the flaws.
  std::vector<LinearContact> contact;
  std::vector<ParallelBondState> state;  ///< fn, fs; m holds the normal overlap U_n
  std::vector<double> contact_fn;        ///< compression in the last step (output)
  std::vector<std::uint8_t> intact;
  /// +1 when B's band lies above A's along the planes' normal, -1 below: the joint's normal
  /// points from A's side to B's.
  std::vector<std::int8_t> side;
  std::vector<CrackMode> broke;
  std::size_t size() const { return a.size(); }
};

/// Flat joints (flat_joint.h; World::install_flat_joints): bonded pairs whose bond and contact
/// were replaced by one flat-joint interface. `intact` is set while any element is bonded.
struct FlatJoints {
  std::vector<std::int32_t> a, b;  ///< a < b, sorted by (a, b)
  std::vector<FlatJoint> joint;
  std::vector<FlatJointState> state;
  std::vector<FlatJointBreaks> broke;  ///< elements broken in the last step
  std::vector<std::uint8_t> intact;
  std::vector<ContactKind> kind;
  /// Net tension (fn >= 0), shear and moment, and net compression, of the last step (outputs).
  std::vector<ParallelBondState> net;
  std::vector<double> contact_fn;
  /// The bond and contact it replaced: their stiffnesses enter the critical-step estimate.
  std::vector<ParallelBond> bond;
  std::vector<LinearContact> contact;
  std::size_t size() const { return a.size(); }
};

/// Clumps: rigid bodies made of member particles (paper section 2.1; PHYSICS.md "Clumps").
/// M = sum m_j, c = centroid, I = sum (I_j + m_j |r_j|^2); overlap between members is ignored in
/// the mass. Members are placed from the body's pose each step: x_j = c + R(q) r_j0.
struct Clumps {
  std::vector<Vec2> x, v;  ///< centroid and its velocity
  std::vector<double> w;   ///< angular velocity
  std::vector<Vec2> q;     ///< orientation as (cos, sin), updated without library trig
  std::vector<double> mass, inertia;
  std::vector<double> scale_t, scale_r;  ///< per-body density scaling, as Particles::scale_t
  std::vector<std::int32_t> offset;      ///< members of clump c: members[offset[c] .. offset[c+1])
  std::vector<std::int32_t> members;
  std::vector<Vec2> rel0;  ///< member offsets from the centroid at creation
  std::size_t size() const { return x.size(); }
};

/// Per-particle list of interaction slots: entry = (index << 1) | (1 if the particle is side B).
struct Adjacency {
  std::vector<std::int32_t> offset;  ///< size N + 1
  std::vector<std::int32_t> entry;
  void build(std::size_t n, const std::vector<std::int32_t>& a, const std::vector<std::int32_t>& b);
};

class World {
 public:
  World() = default;
  /// checkpoint.cpp: the one list of what a World's bytes hold (every private field it reads).
  friend struct WorldArchive;

  // --- construction ---
  /// Add a particle of the given material; returns its index (its stable id).
  std::int32_t add_particle(const Vec2& x, double r, std::int32_t material);
  std::int32_t add_material(const MaterialSettings& m);
  /// Change a particle's material (clump growth): stiffnesses, friction and mass follow.
  void set_material(std::int32_t i, std::int32_t material);
  /// Make rigid bodies from the particles' clump ids (renumbered 0..n-1 in order of first member).
  void build_clumps();
  /// Fraction of the solid area in clumps.
  double clumped_fraction() const;
  std::int32_t add_wall(const Wall& w);
  /// Set a particle's radius (genesis), updating mass, inertia and neighbour bookkeeping.
  void set_radius(std::int32_t i, double r);
  /// Keep only particles with keep[i] != 0, remapping bonds and contacts (permute).
  void compact(const std::vector<std::uint8_t>& keep);
  /// Renumber: new particle k is old particle order[k] (a subset drops the others and their
  /// pairs). Every pair and each particle's wall shear forces keep their state, the neighbour list
  /// is rebuilt at the next step and the crack log cleared; for genesis only.
  void permute(const std::vector<std::int32_t>& order);
  /// Renumber particles along a Z-order curve so that neighbours in space are near in memory.
  void sort_spatially();
  /// Bond every pair whose gap is below gap_ratio * min(RA, RB), strengths drawn from the
  /// material's distributions with the given seed. Returns the number of bonds.
  std::size_t install_bonds(double gap_ratio, std::uint64_t seed);
  void remove_all_bonds();
  /// After adding or removing entries of the law arrays by hand (each kept sorted by (a, b)):
  /// rebuilds bond_order() and the gather's adjacency.
  void order_bonds();
  /// Replace the intact bonds whose kind `scope` takes by flat joints (flat_joint.h), each taking
  /// over its bond's and contact's current forces. Smooth-joint pairs keep their law. Returns
  /// the number installed.
  std::size_t install_flat_joints(const FlatJointSettings& s);

  // --- settings ---
  void set_step_settings(const SolverSettings& s);
  const SolverSettings& step_settings() const { return step_; }
  /// Turn per-body density scaling on or off (SolverSettings::body_scaling); the next update_dt
  /// sets the scales, nothing else changes.
  void set_body_scaling(bool on) { step_.body_scaling = on; }
  /// Genesis's dynamic relaxation (SpecimenSettings::genesis_density_scaling): while on, update_dt
  /// scales every body's mass and inertia, lighter as well as heavier, to the one critical step of
  /// the stiffest particle (fictitious masses of a static solve, as in Underwood's dynamic
  /// relaxation), and a contact without friction counts no shear stiffness in the critical step
  /// (its shear spring carries no force). For the unbonded packing only; not saved in a
  /// checkpoint (genesis sets it again when it resumes). Off: SolverSettings::body_scaling's rule.
  void set_dynamic_relaxation(bool on) { dynamic_relaxation_ = on; }
  bool dynamic_relaxation() const { return dynamic_relaxation_; }
  /// How many threads the step uses, and whether it may switch (SolverSettings::threads,
  /// adapt_threads). Results do not depend on either, so a restored World (checkpoint.h) may take
  /// other values than the World that was saved; set_step_settings would also recompute masses
  /// and clump frames, which a restored World must keep as they were.
  void set_threads(int threads, bool adapt) {
    step_.threads = threads;
    step_.adapt_threads = adapt;
  }
  /// The force slots of a step are written past the caches (non-temporal stores) when they take
  /// at least this many bytes (default kStreamSlotsBytes); the same results either way.
  void set_stream_slots_bytes(std::size_t bytes) { stream_slots_bytes_ = bytes; }
  /// Slots of a million-particle block (about 160 MB) go to main memory before the body sweep
  /// reads them back, and streaming them saves the reads that ordinary stores make first; 100,000
  /// particles' slots (16 MB) are still in the cache when read, and streaming them is slower (the
  /// measurements and their command: src/core/README.md, Speed).
  static constexpr std::size_t kStreamSlotsBytes = std::size_t(64) << 20;
  /// Whether the contact, bonded-pair, free-particle and clump sweeps may use the CPU's vector lanes
  /// (pair_lanes.h, body_lanes.h; on by default where the CPU has them). Results are the same bit for bit
  /// either way.
  void set_vector_kernels(bool on) {
    bonds_x4_ = on ? parallel_bonds_x4() : nullptr;
    contacts_x4_ = on ? linear_contacts_x4() : nullptr;
    free_x4_ = on ? free_particles_x4() : nullptr;
    clumps_x4_ = on ? clumps_x4() : nullptr;
  }
  /// The pair sweeps' lanes at `width` doubles (4 or 8, pair_lanes.h; nullptr where the CPU lacks
  /// them), for the tests that compare the widths; the same bits at each.
  void set_pair_lane_width(int width) {
    bonds_x4_ = parallel_bonds_x4(width);
    contacts_x4_ = linear_contacts_x4(width);
  }
  bool vector_kernels() const { return bonds_x4_ != nullptr; }
  void set_wall_settings(const WallSettings& s) { wall_settings_ = s; }
  const WallSettings& wall_settings() const { return wall_settings_; }
  /// Critical time step estimate: min over bodies of sqrt(m / k_tran) and sqrt(I / k_rot), with
  /// k summed over all candidate contacts (within the skin) and intact bonds, and m and I those
  /// of the equations of motion (with any per-body scaling).
  double critical_dt();
  /// The same estimate for the present neighbour list, without rebuilding it (so it changes
  /// nothing): between rebuilds no pair outside the list can touch, so it bounds the stable step
  /// now. The platen test tracks it during loading (PlatenTestResult::dt_over_critical_max).
  double critical_dt_now() const;
  /// Set dt from the settings (fixed or safety * critical). With body_scaling, first sets each
  /// body's density scaling so that its critical step is at least the smallest translational one
  /// of an unclumped particle (with set_dynamic_relaxation, exactly that one). Throws
  /// UnstableTimeStep when a fixed step is above the critical one.
  void update_dt();
  double dt() const { return dt_; }
  void set_dt(double dt) { dt_ = dt; }
  /// Override the friction of all contacts (genesis packs frictionless); restore with -1.
  void set_friction_override(double mu);

  // --- stepping ---
  void step();
  /// The blow-up guard (on by default): step() throws AssemblyBlewUp (core/blowup.h) in the step in
  /// which a particle's position stops being finite, or its displacement since the neighbour
  /// build passes half the skin by half the smallest radius: every displacement was within half
  /// the skin when the step began, so it moved at least half that radius in this one step, which
  /// no stable step does. It reads what the step computes anyway, so it costs nothing.
  void set_blowup_guard(bool on) { blowup_guard_ = on; }
  void run(std::int64_t steps) {
    for (std::int64_t i = 0; i < steps; ++i) step();
  }
  std::int64_t step_count() const { return step_count_; }
  /// The thread-count choice of SolverSettings::adapt_threads (its probes and the last choice).
  const ThreadGovernor& governor() const { return governor_; }
  double time() const { return time_; }

  // --- measures ---
  double kinetic_energy() const;
  /// Mean |unbalanced force| over bodies divided by mean |contact+bond force|: the usual
  /// equilibrium ratio, from the last step's forces. A body is a free particle or a whole clump
  /// (its members' forces summed, as they act on the rigid grain); with
  /// EquilibriumMeasure::Particles every particle counts alone, clump members included. Without
  /// clumps the two are the same number, bit for bit.
  double unbalanced_force_ratio(EquilibriumMeasure measure = EquilibriumMeasure::Bodies) const;
  /// Number of contacts with overlap > 0 per particle, with particles and active walls.
  std::vector<int> contact_counts() const;
  /// Strain energy stored in contacts and intact bonds (for the energy tests).
  double strain_energy() const;
  void reset_reference_positions() { p.x_ref = p.x; }
  /// Force the next step to rebuild the neighbour list (after radii or positions were edited).
  void invalidate_neighbours() { need_rebuild_ = true; }
  void rebuild_neighbours();

  // --- bonded pairs, whatever their law ---
  /// All bonded pairs of the three law arrays, sorted by (a, b): the order in which the gather
  /// sums them, the crack log lists them and the reports visit them.
  const std::vector<BondRef>& bond_order() const { return bond_order_; }
  std::size_t bond_count() const { return bond_order_.size(); }
  std::size_t intact_bond_count() const;
  std::int32_t bond_a(BondRef r) const;
  std::int32_t bond_b(BondRef r) const;
  BondedPair bonded_pair(BondRef r) const;
  /// The force unbonded contact k put on its pair in the last step (force_b on B, the moments on
  /// A and B), read back from the gather's slots; zero after the lists changed (genesis' bonding,
  /// a renumbering) until the next step, and zero for a contact found at the last rebuild.
  PairForce contact_force(std::size_t k) const { return slot_force(contact_slot_, k); }
  /// The same for a bonded pair (bonded_pair(r).force).
  PairForce bond_force(BondRef r) const;
  /// Puts `f` in the slots of bonded pair r, as if the last step had computed it: for tests and
  /// tools that show a known force (a snapshot's force chains). Needs the slots of a rebuild.
  void set_bond_force(BondRef r, const PairForce& f);
  /// Calls f(const BondedPair&) for every bonded pair in bond_order().
  template <class F>
  void for_each_bond(F&& f) const {
    for (const BondRef& r : bond_order_) f(bonded_pair(r));
  }

  Particles p;
  Contacts contacts;
  Bonds bonds;                 ///< parallel bonds (the paper's)
  SmoothJoints smooth_joints;  ///< joint-plane pairs under the smooth-joint model
  FlatJoints flat_joints;      ///< pairs made flat joints
  std::vector<Wall> walls;
  PairRules rules;  ///< materials and the rules that give each pair its properties
  Clumps clumps;
  std::vector<CrackEvent> cracks;
  std::vector<JointPlane> joint_planes;
  double rmax() const { return rmax_; }

 private:
  // The step's sweeps, called inside its parallel region by thread t of nt: each loop runs that
  // thread's range of split_ (work_split.h), without a barrier.
  void sweep_interactions(std::int64_t& breaks, int t, int nt);
  /// Raises maxd2 to the largest squared displacement of a particle since the build, and sets
  /// nonfinite when one is not a number (a state gone to NaN).
  void sweep_bodies(double& maxd2, int& nonfinite, int t, int nt);
  /// Adds the forces of the walls particle i is near (wall_mask_) to f and m.
  void wall_forces(std::int64_t i, Vec2& f, double& m);
  /// wall_forces of the World at `world`, as the body lanes call it (FreeParticleArrays).
  static void add_wall_forces(void* world, std::int32_t i, Vec2& f, double& m);
  [[noreturn]] void throw_blowup(bool nonfinite, double dmax) const;
  void build_bodies();
  void update_clump_mass();
  PairEnds ends(std::int32_t a, std::int32_t b) const {
    return {p.r[a], p.r[b], p.material[a], p.material[b], p.clump[a], p.clump[b], p.layer[a], p.layer[b]};
  }
  void collect_breaks();
  /// One crack event of bonded pair (a, b) at the current positions (mode and length unset).
  CrackEvent crack_at(std::int32_t a, std::int32_t b, ContactKind kind) const;
  /// Per particle: translational and rotational stiffness summed over its candidate contacts,
  /// intact bonds and walls (the critical-step estimate's k).
  void stiffness_sums(std::vector<double>& ktran, std::vector<double>& krot) const;
  void compute_body_scaling();
  /// Below a few thousand particles the fork/join of a parallel loop costs more than it saves
  /// (and an oversubscribed core makes it far worse); results do not depend on this choice.
  bool parallel_worthwhile() const {
    return p.size() >= static_cast<std::size_t>(step_.parallel_min_particles);
  }
  /// The most threads the settings allow (solver.threads; 0: every core OpenMP offers).
  int most_threads() const;
  /// Threads for the neighbour rebuild's parallel parts: most_threads() where worthwhile, else 1.
  int rebuild_threads() const { return parallel_worthwhile() ? most_threads() : 1; }

  SolverSettings step_;
  ThreadGovernor governor_;
  WorkSplit split_;
  WallSettings wall_settings_;
  double dt_ = 1e-7;
  double time_ = 0.0;
  std::int64_t step_count_ = 0;
  double skin_ = 0.0;
  double rmax_ = 0.0;
  double rmin_ = 0.0;  ///< smallest radius at the last neighbour build
  bool blowup_guard_ = true;
  double friction_override_ = -1.0;
  bool dynamic_relaxation_ = false;  ///< set_dynamic_relaxation
  bool need_rebuild_ = true;
  bool breaks_pending_ = false;  ///< a bond broke in the last sweep
  double max_disp2_ = 0.0;       ///< largest squared particle displacement since the last build
  std::vector<Vec2> x_build_;
  std::vector<Vec2> wall_build_;
  NeighborGrid grid_;
  std::vector<std::int32_t> pair_a_, pair_b_;  ///< candidate pairs of the last build
  std::vector<BondRef> bond_order_;
  Adjacency contact_adj_, bond_adj_;  ///< bond_adj_ over bond_order_
  /// The gather's input, in the order it is summed: particle i's slots are
  /// slots_[slot_offset_[i] .. slot_offset_[i+1]), its contacts' then its bonds', each in
  /// adjacency order. Interaction k writes its A side to slots_[*_slot_[2k]] (-force_b, moment_a)
  /// and its B side to slots_[*_slot_[2k+1]] (force_b, moment_b), so the gather reads memory in
  /// order and without a branch. The slots are also the one record of each pair's last force:
  /// slot_force() reads it back exactly (bonded_pair, contact_force; no per-pair copy is kept).
  using Slot = ForceSlot;
  std::vector<Slot> slots_;
  std::vector<std::int32_t> slot_offset_, contact_slot_, bond_slot_, smooth_slot_, flat_slot_;
  void build_slots();
  /// Whether the contact lanes may skip four pairs that are apart and were apart at the last
  /// sweep (ContactArrays::skip_apart): Unknown after a build of the slots or a restore (that step
  /// writes every contact), then Yes or No by whether every contact's kn is at least 1 N/m.
  enum class ContactSkip : std::uint8_t { Unknown, No, Yes };
  ContactSkip contact_skip_ = ContactSkip::Unknown;
  /// Bonded pair k through the scalar laws (the contact, and the parallel bond while intact).
  void parallel_bond_pair(std::int64_t k, std::int64_t& breaks);
  /// The AVX2 lanes for four bonded pairs at once (pair_lanes.h), nullptr: scalar only.
  ParallelBondsX4 bonds_x4_ = parallel_bonds_x4();
  LinearContactsX4 contacts_x4_ = linear_contacts_x4();  ///< the same for the contact sweep
  FreeParticlesX4 free_x4_ = free_particles_x4();        ///< and for the free particles (body_lanes.h)
  ClumpsX4 clumps_x4_ = clumps_x4();                     ///< and for the clumps
  std::size_t stream_slots_bytes_ = kStreamSlotsBytes;
  /// Writes interaction k's result into its two slots (slot_of: the law's *_slot_).
  void scatter(const std::int32_t* slot_of, std::int64_t k, const PairForce& f);
  /// Interaction k's result read back from its slots (exactly what scatter wrote: force_b is the
  /// B slot's force, the moments the slots' moments); zero when slot_of has no entry for k.
  PairForce slot_force(const std::vector<std::int32_t>& slot_of, std::size_t k) const;
  const std::vector<std::int32_t>& slots_of(BondLaw law) const;
  /// The bodies the integration sweeps: the free particles i >= 0 in particle order, then the
  /// clumps ~c in the order of their first members; free_bodies_ counts the first.
  std::vector<std::int32_t> bodies_;
  std::int64_t free_bodies_ = 0;
  bool bodies_dirty_ = true;
  bool bond_adj_dirty_ = true;
  // per wall: candidate particles and the force each received in the last step
  std::vector<std::vector<std::int32_t>> wall_candidates_;
  std::vector<std::uint8_t> wall_mask_;  ///< per particle: bit w set if near wall w
  std::vector<double> wall_fn_;          ///< [w * N + i]
  std::vector<double> wall_fs_;  ///< [w * N + i], shear force along perp(normal); kept across rebuilds
};

}  // namespace bpm2d
