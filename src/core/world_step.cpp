// World: one time step (the interaction sweep, the body sweep, the breaks it collects).
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/smooth_joint.h"
#include "core/world.h"

namespace bpm2d {

void World::step() {
  if (need_rebuild_ || bond_adj_dirty_) rebuild_neighbours();
  if (bodies_dirty_) build_bodies();
  // One parallel region per step: the interaction sweep, a barrier (the bodies need every
  // result), the body sweep, and the region's end (the next step's interactions need every
  // position). Contiguous ranges, sized by each thread's measured speed (work_split.h): each
  // thread keeps nearly the same particles' data in its cache from sweep to sweep (dynamic chunks
  // measured slower here; a thread that loses its core to another process still holds the other
  // at the barrier: README, Speed). Every result is independent of which thread computed it, so
  // the split changes no bit.
  const bool par = parallel_worthwhile();
  const int most = most_threads();
  const bool adapt = par && step_.adapt_threads && most > 1;
  const int threads = adapt ? governor_.next(most) : most;
  const auto t0 = adapt ? std::chrono::steady_clock::now() : std::chrono::steady_clock::time_point{};
  std::int64_t breaks = 0;
  int nonfinite = 0;
  double maxd2 = max_disp2_;
  int ran = 1;
#pragma omp parallel num_threads(threads) if (par && threads > 1) reduction(+ : breaks) reduction(max : maxd2) reduction(| : nonfinite)
  {
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
    // With more than one thread, each times its part of both phases for the next step's split
    // (work_split.h).
    using clock = std::chrono::steady_clock;
    const bool timed = nt > 1;
    const auto s0 = timed ? clock::now() : clock::time_point{};
    sweep_interactions(breaks, t, nt);
    if (timed) split_.took(0, t, std::chrono::duration<double>(clock::now() - s0).count());
#pragma omp barrier
    const auto s1 = timed ? clock::now() : clock::time_point{};
    sweep_bodies(maxd2, nonfinite, t, nt);
    if (timed) split_.took(1, t, std::chrono::duration<double>(clock::now() - s1).count());
    if (t == 0) ran = nt;
  }
  split_.update(ran);
  if (adapt) {
    // Its work: the particles and every pair the sweeps visit.
    const double work = static_cast<double>(p.size() + contacts.size() + bonds.size() + smooth_joints.size() +
                                            flat_joints.size());
    governor_.took(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), work);
  }
  if (contact_skip_ == ContactSkip::Unknown) {  // every contact has now written its slots
    bool stiff = true;
    for (const LinearContact& law : contacts.law) stiff = stiff && law.kn >= 1.0;
    contact_skip_ = stiff ? ContactSkip::Yes : ContactSkip::No;
  }
  breaks_pending_ = breaks > 0;
  max_disp2_ = maxd2;
  for (std::size_t wi = 0; wi < walls.size(); ++wi) {
    double sum = 0.0;
    for (auto i : wall_candidates_[wi]) sum += wall_fn_[wi * p.size() + i];
    walls[wi].force = sum;
  }
  collect_breaks();
  for (auto& w : walls) w.point += w.velocity * dt_;
  // Verlet-list criterion: two particles approaching each other close the skin at twice the
  // largest displacement; a wall and a particle at the sum of the two displacements.
  const double dmax = std::sqrt(max_disp2_);
  // Every displacement was below skin / 2 when the step began (else it rebuilt): beyond that by
  // half the smallest radius, some particle moved that far in this one step.
  if (blowup_guard_ && (nonfinite != 0 || dmax > 0.5 * skin_ + 0.5 * rmin_))
    throw_blowup(nonfinite != 0, dmax);
  double wmax = 0.0;
  for (std::size_t w = 0; w < walls.size(); ++w)
    wmax = std::max(wmax, (walls[w].point - wall_build_[w]).norm());
  if (2.0 * dmax > skin_ || dmax + wmax > skin_) need_rebuild_ = true;
  ++step_count_;
  time_ += dt_;
}

void World::throw_blowup(bool nonfinite, double dmax) const {
  char buf[320];
  if (nonfinite)
    std::snprintf(buf, sizeof buf, "the assembly blew up: a particle's position is no longer a number");
  else
    std::snprintf(buf, sizeof buf,
                  "the assembly blew up: a particle moved %.3g m in one step, %.2g times the smallest radius",
                  dmax - 0.5 * skin_, (dmax - 0.5 * skin_) / rmin_);
  throw AssemblyBlewUp(std::string(buf) +
                       "; the time step is above the stability limit of these laws (a smaller "
                       "solver.dt_safety, solver.body_scaling = false, or check solver.mass_scale, the "
                       "stiffnesses and solver.damping)");
}

void World::build_bodies() {
  // The free particles in particle order, then the clumps in the order of their first members:
  // two loops without a branch between the kinds (each body's update depends on no other's).
  bodies_.clear();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const std::int32_t c = p.clump[i];
    if (c < 0)
      bodies_.push_back(static_cast<std::int32_t>(i));
    else if (static_cast<std::size_t>(c) >= clumps.size())
      throw std::logic_error("particle " + std::to_string(i) + " is in clump " + std::to_string(c) +
                             ", which has no body: World::build_clumps first");
  }
  free_bodies_ = static_cast<std::int64_t>(bodies_.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    const std::int32_t c = p.clump[i];
    if (c >= 0 && clumps.members[clumps.offset[c]] == static_cast<std::int32_t>(i)) bodies_.push_back(~c);
  }
  bodies_dirty_ = false;
}

void World::scatter(const std::int32_t* slot_of, std::int64_t k, const PairForce& f) {
  Slot& sa = slots_[slot_of[2 * k]];
  sa.f = -f.force_b;
  sa.m = f.moment_a;
  Slot& sb = slots_[slot_of[2 * k + 1]];
  sb.f = f.force_b;
  sb.m = f.moment_b;
}

void World::sweep_interactions(std::int64_t& breaks, int t, int nt) {
  const double dt = dt_;
  const auto nc = static_cast<std::int64_t>(contacts.size());
  const auto nb = static_cast<std::int64_t>(bonds.size());
  const Vec2* x = p.x.data();
  const Vec2* v = p.v.data();
  const double* w = p.w.data();
  const double* r = p.r.data();
  if (smooth_joints.size() > 0 && joint_planes.empty())
    throw std::logic_error("smooth joints without a joint plane: their normal is undefined");
  const Vec2 nj0 = joint_planes.empty() ? Vec2(0.0, 1.0) : joint_planes.front().normal;
  const PairParticles particles{
      x, v, w, r, dt, slots_.data(), slots_.size() * sizeof(Slot) >= stream_slots_bytes_};
  const ContactArrays contact_lanes{
      particles,          contacts.a.data(),  contacts.b.data(),    contacts.law.data(),
      contacts.fs.data(), contacts.fn.data(), contact_slot_.data(), contact_skip_ == ContactSkip::Yes};
  const LinearContactsX4 contacts_x4 = contacts_x4_;
  const std::int64_t contact_groups = contacts_x4 != nullptr ? nc / 4 : 0;
  const auto [g0, g1] = split_.range(0, t, nt, contact_groups);
  if (g1 > g0) contacts_x4(contact_lanes, g0, g1);
  const auto [r0, r1] = split_.range(0, t, nt, nc - 4 * contact_groups);
  for (std::int64_t k = 4 * contact_groups + r0; k < 4 * contact_groups + r1; ++k) {
    const std::int32_t a = contacts.a[k], b = contacts.b[k];
    // Most pairs of the list are within the skin but not touching: skip them before the sqrt.
    const double reach = r[a] + r[b];
    if ((x[b] - x[a]).squaredNorm() >= reach * reach) {
      contacts.fs[k] = 0.0;
      contacts.fn[k] = 0.0;
      scatter(contact_slot_.data(), k, PairForce{});
      continue;
    }
    const PairKinematics kin = pair_kinematics(x[a], x[b], r[a], r[b], v[a], v[b], w[a], w[b], dt);
    const PairForce f = linear_contact(contacts.law[k], contacts.fs[k], kin, contacts.fn[k]);
    scatter(contact_slot_.data(), k, f);
  }
  // Smooth joints: along the plane's normal, oriented from A's band to B's, instead of contact +
  // bond along the centre line.
  const auto ns = static_cast<std::int64_t>(smooth_joints.size());
  SmoothJoints& sj = smooth_joints;
  const auto [s0, s1] = split_.range(0, t, nt, ns);
  for (std::int64_t k = s0; k < s1; ++k) {
    const std::int32_t a = sj.a[k], b = sj.b[k];
    const PairKinematics kin = pair_kinematics(x[a], x[b], r[a], r[b], v[a], v[b], w[a], w[b], dt);
    const Vec2 nj = sj.side[k] > 0 ? nj0 : Vec2(-nj0);
    // The contact point's relative displacement, rotations included (pair_kinematics.h).
    const Vec2 du = kin.dun * kin.n + kin.dus * perp(kin.n);
    const PairForce f =
        smooth_joint(sj.law[k], sj.contact[k].mu, sj.state[k], sj.intact[k] != 0, nj, du, kin, sj.broke[k]);
    sj.contact_fn[k] = std::max(-sj.state[k].fn, 0.0);
    if (sj.broke[k] != CrackMode::None) ++breaks;
    scatter(smooth_slot_.data(), k, f);
  }
  const auto nf = static_cast<std::int64_t>(flat_joints.size());
  FlatJoints& fj = flat_joints;
  const auto [f0, f1] = split_.range(0, t, nt, nf);
  for (std::int64_t k = f0; k < f1; ++k) {
    const std::int32_t a = fj.a[k], b = fj.b[k];
    const PairKinematics kin = pair_kinematics(x[a], x[b], r[a], r[b], v[a], v[b], w[a], w[b], dt);
    double fn = 0.0, fs = 0.0, m = 0.0;
    const PairForce f = flat_joint(fj.joint[k], fj.state[k], kin, fj.broke[k], fn, fs, m);
    if (fj.broke[k].total() > 0) ++breaks;
    fj.net[k] = ParallelBondState{std::max(fn, 0.0), fs, m};
    fj.contact_fn[k] = std::max(-fn, 0.0);
    scatter(flat_slot_.data(), k, f);
  }
  // Bonded pairs four at a time: the lanes when they can (pair_lanes.h), else one by one.
  // A bond's broke flag is None between steps (collect_breaks clears it), so the lanes, which
  // never break one, leave it as it is.
  const ParallelBondArrays lanes{
      particles,           bonds.a.data(),       bonds.b.data(),          bonds.law.data(),
      bonds.state.data(),  bonds.contact.data(), bonds.contact_fs.data(), bonds.contact_fn.data(),
      bonds.intact.data(), bond_slot_.data()};
  const ParallelBondsX4 x4 = bonds_x4_;
  // Blocks of kPairBlock groups of four; a group the lanes hand back, and the last
  // pairs that do not fill a group, go through the scalar laws. Every pair writes only its own
  // state and slots, so the order within a block changes no bit.
  constexpr std::int64_t block = 4 * kPairBlock;
  const std::int64_t blocks = (nb + block - 1) / block;
  const auto [b0, b1] = split_.range(0, t, nt, blocks);
  for (std::int64_t bk = b0; bk < b1; ++bk) {
    const std::int64_t k0 = bk * block, k1 = std::min(k0 + block, nb);
    const int full = x4 != nullptr ? static_cast<int>((k1 - k0) / 4) : 0;
    const std::uint32_t handed = full > 0 ? x4(lanes, k0, full) : 0;
    for (int g = 0; g < full; ++g)
      if ((handed >> g) & 1u)
        for (std::int64_t k = k0 + 4 * g; k < k0 + 4 * g + 4; ++k) parallel_bond_pair(k, breaks);
    for (std::int64_t k = k0 + 4 * full; k < k1; ++k) parallel_bond_pair(k, breaks);
  }
}

void World::parallel_bond_pair(std::int64_t k, std::int64_t& breaks) {
  const std::int32_t a = bonds.a[k], b = bonds.b[k];
  const Vec2* x = p.x.data();
  const Vec2* v = p.v.data();
  const double* w = p.w.data();
  const double* r = p.r.data();
  const PairKinematics kin = pair_kinematics(x[a], x[b], r[a], r[b], v[a], v[b], w[a], w[b], dt_);
  // The linear contact and the parallel bond act in parallel on the same relative motion.
  PairForce f = linear_contact(bonds.contact[k], bonds.contact_fs[k], kin, bonds.contact_fn[k]);
  if (bonds.intact[k]) {
    const PairForce fb = parallel_bond(bonds.law[k], bonds.state[k], kin, bonds.broke[k]);
    if (bonds.broke[k] != CrackMode::None) ++breaks;
    f.force_b += fb.force_b;
    f.moment_a += fb.moment_a;
    f.moment_b += fb.moment_b;
  }
  scatter(bond_slot_.data(), k, f);
}

namespace {
/// PFC's local non-viscous damping on one degree of freedom: the force reduced by alpha |F| against
/// the velocity (paper's PFC2D; PHYSICS.md "Time stepping"). Particles and clumps share it.
inline double damped(double force, double velocity, double alpha) {
  // Written as selects of one product (-(alpha |F|) is (-alpha) |F| bit for bit): the sign of a
  // quasi-static velocity flips from step to step, and a branch on it is mispredicted half the time.
  const double a = alpha * std::fabs(force);
  const double up = velocity > 0.0 ? -a : 0.0;
  const double down = velocity < 0.0 ? a : 0.0;
  return force + (up + down);
}

}  // namespace

void World::add_wall_forces(void* world, std::int32_t i, Vec2& f, double& m) {
  static_cast<World*>(world)->wall_forces(i, f, m);
}

void World::wall_forces(std::int64_t i, Vec2& f, double& m) {
  const std::size_t nw = walls.size();
  const double dt = dt_;
  for (std::size_t wi = 0; wi < nw; ++wi) {
    if (!(wall_mask_[i] & (1u << wi))) continue;
    const Wall& wall = walls[wi];
    Vec2 n;
    const double pen = wall.penetration(p.x[i], p.r[i], n);
    const double fn = pen > 0.0 ? wall.kn * pen : 0.0;
    // The wall's load along its own normal (a jaw's contacts push off its axis).
    wall_fn_[wi * p.size() + i] = wall.radius > 0.0 ? fn * n.dot(wall.normal) : fn;
    f += fn * n;
    if (wall.mu > 0.0) {
      // Incremental shear along t = perp(n); the contact point is r behind the centre,
      // so its slip velocity is (v - v_wall).t - w r and the force's moment is -r fs.
      double& fs = wall_fs_[wi * p.size() + i];
      if (pen > 0.0) {
        const Vec2 t = perp(n);
        const double slip = (p.v[i] - wall.velocity).dot(t) - p.w[i] * p.r[i];
        const double limit = wall.mu * fn;
        fs = std::clamp(fs - wall.ks * slip * dt, -limit, limit);
        f += fs * t;
        m -= p.r[i] * fs;
      } else {
        fs = 0.0;
      }
    }
  }
}

namespace {

/// What the body sweep reads and writes, as local pointers: a store through Eigen's vector types
/// (which the compiler must assume alias anything) would otherwise make it reload every array's
/// address from the World after each store (perf: a quarter of the sweep's instructions).
struct BodyArrays {
  Vec2 *x, *v, *f;
  double *w, *moment, *rot;
  const double *mass, *inertia, *scale_t, *scale_r;
  const std::uint8_t *fixed, *wall_mask;
  const Vec2* x_build;
  const std::int32_t* slot_offset;
  const ForceSlot* slots;
};

}  // namespace

namespace {
/// A clump's orientation q (a unit complex number) turned by h = w dt through the Cayley
/// transform, exactly unit length and without library trig: q <- q (1 + i h/2) / (1 - i h/2), a
/// rotation by 2 atan(h/2) = h (1 - h^2/12 ...).
inline Vec2 cayley_rotate(Vec2 q, double h) {
  const double den = 1.0 + 0.25 * h * h;
  const Vec2 cs = Vec2(1.0 - 0.25 * h * h, h) / den;  // one vector division
  // Rotations written as a q + b perp(q) (bit for bit the component formulas: x + (-y) is x - y,
  // and sums commute): the compiler keeps the pair in one register instead of assembling it
  // through the stack from two scalar stores, which stalls the load that follows (perf).
  q = cs.x() * q + cs.y() * perp(q);
  q /= std::sqrt(q.squaredNorm());  // rounding would otherwise let |q|, and the grain, drift
  return q;
}
}  // namespace

void World::sweep_bodies(double& maxd2, int& nonfinite, int t, int nt) {
  const BodyArrays a{p.x.data(),       p.v.data(),          p.f.data(),     p.w.data(),
                     p.moment.data(),  p.rot.data(),        p.mass.data(),  p.inertia.data(),
                     p.scale_t.data(), p.scale_r.data(),    p.fixed.data(), wall_mask_.data(),
                     x_build_.data(),  slot_offset_.data(), slots_.data()};
  const double dt = dt_, alpha = step_.damping;
  const bool fix_rotation = step_.fix_rotation;
  Displacement disp{maxd2, nonfinite};
  // A particle's force and moment: its slots in order (fixed, whatever the threads), contacts'
  // then bonds', and the walls it is near.
  auto gather = [&](std::int64_t i) {
    Vec2 f(0.0, 0.0);
    double m = 0.0;
    for (std::int32_t s = a.slot_offset[i]; s < a.slot_offset[i + 1]; ++s) {
      f += a.slots[s].f;
      m += a.slots[s].m;
    }
    if (a.wall_mask[i]) wall_forces(i, f, m);
    a.f[i] = f;
    a.moment[i] = m;
  };
  const std::int64_t nfree = free_bodies_;
  const auto nbody = static_cast<std::int64_t>(bodies_.size());
  auto free_particle = [&](std::int32_t i) {
    gather(i);
    // Local non-viscous damping (PFC): each component's force reduced by alpha |F| against the
    // velocity; the central-difference update then advances v by half-steps and x by full steps.
    const Vec2 f = a.f[i];
    const double m = a.moment[i];
    // The velocity is updated in a register and stored once: writing its two components one by
    // one and reading them back as a pair stalls the store buffer (perf).
    double vx = a.v[i].x(), vy = a.v[i].y();
    const double inv_m = 1.0 / (a.mass[i] * a.scale_t[i]);
    const std::uint8_t fixed = a.fixed[i];
    if (!(fixed & 1u)) vx += damped(f.x(), vx, alpha) * inv_m * dt;
    if (!(fixed & 2u)) vy += damped(f.y(), vy, alpha) * inv_m * dt;
    const Vec2 vi(vx, vy);
    a.v[i] = vi;
    const Vec2 xi = a.x[i] + vi * dt;
    a.x[i] = xi;
    double w = a.w[i];
    if (fixed & 4u) {
      a.rot[i] += w * dt;
    } else if (!fix_rotation) {
      w += damped(m, w, alpha) / (a.inertia[i] * a.scale_r[i]) * dt;
      a.w[i] = w;
      a.rot[i] += w * dt;
    } else {
      a.w[i] = 0.0;
    }
    disp.add((xi - a.x_build[i]).squaredNorm());
  };
  // Four at a time: the lanes when they can (body_lanes.h) up to a group with a fixed degree of
  // freedom, which (as a last group of fewer than four) goes one by one.
  const FreeParticleArrays lanes{
      a.x,       a.v,           a.f,       a.w,       a.moment, a.rot,
      a.mass,    a.inertia,     a.scale_t, a.scale_r, a.fixed,  a.wall_mask,
      a.x_build, a.slot_offset, a.slots,   dt,        alpha,    &World::add_wall_forces,
      this};
  const FreeParticlesX4 x4 = fix_rotation ? nullptr : free_x4_;
  const std::int64_t groups = (nfree + 3) / 4;
  const auto [p0, p1] = split_.range(1, t, nt, groups);
  const std::int64_t full = std::min(p1, nfree / 4);
  for (std::int64_t g = p0; g < p1; ++g) {
    if (x4 != nullptr && g < full) g = x4(lanes, bodies_.data(), g, full, disp);
    if (g >= p1) break;
    const std::int64_t k0 = 4 * g, k1 = std::min(k0 + 4, nfree);
    for (std::int64_t k = k0; k < k1; ++k) free_particle(bodies_[k]);
  }
  const ClumpArrays grains{lanes,
                           clumps.x.data(),
                           clumps.v.data(),
                           clumps.w.data(),
                           clumps.q.data(),
                           clumps.mass.data(),
                           clumps.inertia.data(),
                           clumps.scale_t.data(),
                           clumps.scale_r.data(),
                           clumps.offset.data(),
                           clumps.members.data(),
                           clumps.rel0.data()};
  auto clump = [&](std::int32_t c) {
    for (std::int32_t s = grains.offset[c]; s < grains.offset[c + 1]; ++s) gather(grains.members[s]);
    // Sum of the members' forces and moments about the centroid, in member order.
    const Vec2 xc = grains.x[c];
    Vec2 f;
    double m;
    clump_sum(grains, c, xc, f, m);
    const double mc = grains.mass[c] * grains.scale_t[c];
    // Both components in one vector division (each is its scalar formula bit for bit).
    const Vec2 v0 = grains.v[c];
    const Vec2 v = v0 + Vec2(damped(f.x(), v0.x(), alpha), damped(f.y(), v0.y(), alpha)) / mc * dt;
    grains.v[c] = v;
    const Vec2 xnew = xc + v * dt;
    grains.x[c] = xnew;
    double w = grains.w[c];
    if (!fix_rotation) {
      w += damped(m, w, alpha) / (grains.inertia[c] * grains.scale_r[c]) * dt;
    } else {
      w = 0.0;
    }
    grains.w[c] = w;
    const Vec2 q = cayley_rotate(grains.q[c], w * dt);
    grains.q[c] = q;
    place_members(grains, c, xnew, q, v, w, disp);
  };
  const ClumpsX4 clumps_x4 = fix_rotation ? nullptr : clumps_x4_;
  const std::int64_t clump_groups = (nbody - nfree + 3) / 4;
  const auto [c0, c1] = split_.range(1, t, nt, clump_groups);
  for (std::int64_t g = c0; g < c1; ++g) {
    const std::int64_t k0 = nfree + 4 * g, k1 = std::min(k0 + 4, nbody);
    if (clumps_x4 != nullptr && k1 - k0 == 4)
      clumps_x4(grains, &bodies_[k0], disp);
    else
      for (std::int64_t k = k0; k < k1; ++k) clump(~bodies_[k]);
  }
  maxd2 = disp.max2;
  nonfinite = disp.nonfinite;
}

CrackEvent World::crack_at(std::int32_t a, std::int32_t b, ContactKind kind) const {
  const Vec2 d = p.x[b] - p.x[a];
  const double len = d.norm();
  const Vec2 n = len > 0.0 ? Vec2(d / len) : Vec2(1.0, 0.0);
  const double overlap = p.r[a] + p.r[b] - len;
  CrackEvent ev;
  ev.step = step_count_;
  ev.time = time_;
  ev.a = a;
  ev.b = b;
  ev.position = p.x[a] + (p.r[a] - 0.5 * overlap) * n;
  ev.normal = n;
  ev.kind = kind;
  return ev;
}

void World::collect_breaks() {
  if (!breaks_pending_) return;  // most steps break nothing: skip the sweep over every bond
  breaks_pending_ = false;
  // In bond order, so the log lists a step's cracks by pair whatever the law.
  for (const BondRef& ref : bond_order_) {
    const std::int32_t k = ref.k;
    switch (ref.law) {
      case BondLaw::Parallel: {
        if (bonds.broke[k] == CrackMode::None) break;
        CrackEvent ev = crack_at(bonds.a[k], bonds.b[k], bonds.kind[k]);
        ev.length = 2.0 * bonds.law[k].radius;
        ev.mode = bonds.broke[k];
        cracks.push_back(ev);
        bonds.intact[k] = 0;
        bonds.broke[k] = CrackMode::None;
        break;
      }
      case BondLaw::Smooth: {
        SmoothJoints& sj = smooth_joints;
        if (sj.broke[k] == CrackMode::None) break;
        CrackEvent ev = crack_at(sj.a[k], sj.b[k], ContactKind::Joint);
        ev.length = 2.0 * sj.law[k].radius;
        ev.mode = sj.broke[k];
        cracks.push_back(ev);
        sj.intact[k] = 0;
        sj.broke[k] = CrackMode::None;
        break;
      }
      case BondLaw::Flat: {
        // One crack per broken element, of the element's length; tension ones first.
        FlatJoints& fj = flat_joints;
        FlatJointBreaks& br = fj.broke[k];
        if (br.total() == 0) break;
        CrackEvent ev = crack_at(fj.a[k], fj.b[k], fj.kind[k]);
        ev.length = fj.joint[k].element_length();
        for (int e = 0; e < br.total(); ++e) {
          ev.mode = e < br.tension ? CrackMode::Tension : CrackMode::Shear;
          cracks.push_back(ev);
        }
        br = FlatJointBreaks{};
        fj.intact[k] = fj.state[k].any_bonded() ? 1 : 0;
        break;
      }
    }
  }
}

}  // namespace bpm2d
