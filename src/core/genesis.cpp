#include "core/genesis.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "core/clump_growth.h"
#include "core/joint_planes.h"
#include "core/neighbor_grid.h"
#include "core/random.h"

namespace bpm2d {

namespace {
constexpr double kPi = std::numbers::pi;

double mean_r2(const SpecimenSettings& g) {
  const double a = g.rmin, b = g.rmin * g.rmax_over_rmin;
  return (a * a + a * b + b * b) / 3.0;
}

struct Box {
  double w = 0.0, h = 0.0;
};

Box box_of(const SpecimenSettings& g) {
  if (g.shape == SpecimenShape::Disk) return {g.diameter, g.diameter};
  return {g.width, g.height};
}

/// Mean stress on the box walls: (sxx + syy) / 2 with sxx = (F_left + F_right) / (2 H t).
double wall_stress(const World& w, const Box& box) {
  const double syy = (w.walls[0].force + w.walls[1].force) / (2.0 * box.w);
  const double sxx = (w.walls[2].force + w.walls[3].force) / (2.0 * box.h);
  return 0.5 * (sxx + syy);
}

Box box_now(const World& w) {
  return {w.walls[3].point.x() - w.walls[2].point.x(), w.walls[1].point.y() - w.walls[0].point.y()};
}

/// A static answer has no velocities: every particle's velocity and spin set to zero.
void come_to_rest(World& w) {
  for (auto& v : w.p.v) v.setZero();
  for (auto& spin : w.p.w) spin = 0.0;
}

void scale_radii(World& w, double factor) {
  for (std::size_t i = 0; i < w.p.size(); ++i) w.set_radius(static_cast<std::int32_t>(i), w.p.r[i] * factor);
}

/// Random non-overlapping placement at radius scale `s` with a bucket grid for the overlap test.
void place_particles(World& w, const std::vector<double>& radii, const Box& box, double s, Random& rng) {
  const double rmax = *std::max_element(radii.begin(), radii.end()) * s;
  const double cell = 2.0 * rmax;
  const int nx = std::max(1, static_cast<int>(box.w / cell) + 1);
  const int ny = std::max(1, static_cast<int>(box.h / cell) + 1);
  std::vector<std::vector<std::int32_t>> buckets(static_cast<std::size_t>(nx) * ny);
  std::vector<Vec2> placed;
  std::vector<double> placed_r;
  for (double r0 : radii) {
    const double r = r0 * s;
    bool ok = false;
    Vec2 x;
    for (int attempt = 0; attempt < 100000 && !ok; ++attempt) {
      x = Vec2(rng.uniform(r, box.w - r), rng.uniform(r, box.h - r));
      const int cx = std::min(nx - 1, static_cast<int>(x.x() / cell));
      const int cy = std::min(ny - 1, static_cast<int>(x.y() / cell));
      ok = true;
      for (int dy = -1; dy <= 1 && ok; ++dy)
        for (int dx = -1; dx <= 1 && ok; ++dx) {
          const int xx = cx + dx, yy = cy + dy;
          if (xx < 0 || yy < 0 || xx >= nx || yy >= ny) continue;
          for (auto j : buckets[static_cast<std::size_t>(yy) * nx + xx]) {
            const double reach = r + placed_r[j];
            if ((placed[j] - x).squaredNorm() < reach * reach) {
              ok = false;
              break;
            }
          }
        }
    }
    if (!ok) throw std::runtime_error("genesis: could not place particles at half size (box too small)");
    const int cx = std::min(nx - 1, static_cast<int>(x.x() / cell));
    const int cy = std::min(ny - 1, static_cast<int>(x.y() / cell));
    buckets[static_cast<std::size_t>(cy) * nx + cx].push_back(static_cast<std::int32_t>(placed.size()));
    placed.push_back(x);
    placed_r.push_back(r);
  }
  for (std::size_t i = 0; i < placed.size(); ++i) w.add_particle(placed[i], placed_r[i], 0);
}

/// The disk touching three given disks from outside (Apollonius): centre x = p + q r from the two
/// differences of |x - c_i| = r + r_i, then a quadratic in r. Returns false if there is no
/// positive solution.
bool tangent_disk(const Vec2 c[3], const double rr[3], Vec2& centre, double& radius) {
  Eigen::Matrix2d a;
  Eigen::Vector2d b0, b1;
  for (int k = 0; k < 2; ++k) {
    const Vec2& ci = c[k + 1];
    a.row(k) = 2.0 * (ci - c[0]).transpose();
    b0[k] = ci.squaredNorm() - c[0].squaredNorm() - (rr[k + 1] * rr[k + 1] - rr[0] * rr[0]);
    b1[k] = -2.0 * (rr[k + 1] - rr[0]);
  }
  if (std::fabs(a.determinant()) < 1e-30) return false;
  const Eigen::Matrix2d inv = a.inverse();
  const Vec2 p = inv * b0, q = inv * b1;
  const Vec2 d = p - c[0];
  const double qa = q.squaredNorm() - 1.0;
  const double qb = 2.0 * (q.dot(d) - rr[0]);
  const double qc = d.squaredNorm() - rr[0] * rr[0];
  double r = -1.0;
  if (std::fabs(qa) < 1e-14) {
    if (std::fabs(qb) > 0.0) r = -qc / qb;
  } else {
    const double disc = qb * qb - 4.0 * qa * qc;
    if (disc < 0.0) return false;
    const double s = std::sqrt(disc);
    const double r1 = (-qb - s) / (2.0 * qa), r2 = (-qb + s) / (2.0 * qa);
    // the smallest positive root is the disk in the pore between the three
    if (r1 > 0.0 && (r2 <= 0.0 || r1 < r2))
      r = r1;
    else if (r2 > 0.0)
      r = r2;
  }
  if (r <= 0.0) return false;
  centre = p + q * r;
  radius = r;
  return true;
}

/// Floater elimination: a particle with fewer than min_contacts contacts (particles and walls) is
/// replaced in its pore by the largest disk there that touches three neighbours, with a tiny
/// overlap, provided that disk is 0.8 to 2 times its radius and overlaps nothing else. This
/// adds contacts without pushing the neighbours (growing a rattler would load its cage far above
/// the installed isotropic stress). Returns the number of particles changed.
std::size_t eliminate_floaters(World& w, int min_contacts, double search) {
  const std::vector<int> counts = w.contact_counts();
  std::vector<std::int32_t> pa, pb;
  NeighborGrid grid;
  grid.find_pairs(w.p.x, w.p.r, w.rmax(), search, pa, pb);
  std::vector<std::vector<std::int32_t>> near(w.p.size());
  for (std::size_t k = 0; k < pa.size(); ++k) {
    if (counts[pa[k]] < min_contacts) near[pa[k]].push_back(pb[k]);
    if (counts[pb[k]] < min_contacts) near[pb[k]].push_back(pa[k]);
  }
  std::size_t changed = 0;
  for (std::size_t i = 0; i < w.p.size(); ++i) {
    if (counts[i] >= min_contacts || near[i].size() < 3) continue;
    const Vec2 xi = w.p.x[i];
    const double ri = w.p.r[i];
    auto& nb = near[i];
    // nearest surfaces first, at most 8 of them
    std::sort(nb.begin(), nb.end(), [&](std::int32_t a, std::int32_t b) {
      const double ga = (w.p.x[a] - xi).norm() - w.p.r[a], gb = (w.p.x[b] - xi).norm() - w.p.r[b];
      return ga < gb || (ga == gb && a < b);
    });
    const std::vector<std::int32_t> all = nb;  // every neighbour is checked for clearance
    if (nb.size() > 10) nb.resize(10);
    double best_r = 0.0;
    Vec2 best_x = xi;
    for (std::size_t a = 0; a < nb.size(); ++a)
      for (std::size_t b = a + 1; b < nb.size(); ++b)
        for (std::size_t c = b + 1; c < nb.size(); ++c) {
          const Vec2 cs[3] = {w.p.x[nb[a]], w.p.x[nb[b]], w.p.x[nb[c]]};
          const double rs[3] = {w.p.r[nb[a]], w.p.r[nb[b]], w.p.r[nb[c]]};
          Vec2 x;
          double r;
          if (!tangent_disk(cs, rs, x, r)) continue;
          if (r < 0.8 * ri || r > 2.0 * ri || r <= best_r) continue;
          if ((x - xi).norm() > ri) continue;  // stay in the particle's own pore
          bool clear = true;
          for (auto j : all)
            if ((w.p.x[j] - x).norm() < r + w.p.r[j] - 1e-9 * r) {
              clear = false;
              break;
            }
          for (const Wall& wall : w.walls)
            if (wall.active && (x - wall.point).dot(wall.normal) < r) clear = false;
          if (!clear) continue;
          best_r = r;
          best_x = x;
        }
    if (best_r <= 0.0) continue;
    w.p.x[i] = best_x;
    w.p.v[i].setZero();
    w.set_radius(static_cast<std::int32_t>(i), best_r * (1.0 + 1e-6));
    ++changed;
  }
  w.invalidate_neighbours();
  return changed;
}

/// Intact bonds at each particle.
std::vector<int> intact_bond_counts(const World& w) {
  std::vector<int> nb(w.p.size(), 0);
  w.for_each_bond([&nb](const BondedPair& q) {
    if (!q.intact) return;
    ++nb[q.a];
    ++nb[q.b];
  });
  return nb;
}
}  // namespace

std::size_t estimate_particle_count(const SpecimenSettings& g) {
  const Box box = box_of(g);
  return static_cast<std::size_t>(std::llround((1.0 - g.porosity) * box.w * box.h / (kPi * mean_r2(g))));
}

std::int64_t cycle_to_equilibrium(World& world, EquilibriumMeasure measure, double ratio,
                                  std::int64_t max_steps, std::int64_t every,
                                  const std::function<void()>& between) {
  std::int64_t done = 0;
  while (done < max_steps) {
    world.run(every);
    done += every;
    if (world.unbalanced_force_ratio(measure) < ratio) break;
    // The fictitious masses follow the contacts the packing gains (World::set_dynamic_relaxation).
    if (world.dynamic_relaxation()) world.update_dt();
    if (between) between();
  }
  return done;
}

/// A floater on the top or bottom face has no bond to hold it: when the walls go, its neighbours
/// push it out of the specimen. A platen placed on it (the platens start at the outermost grains)
/// would then close a gap before it loads the specimen, and the secant modulus would take the gap
/// for compliance (a 16 um gap on a 100 mm clumped specimen gave E 43.5 GPa, 66.2 without it). Such
/// grains (no intact bond, no clump) that stand above or below the bonded ones are removed. Grains
/// inside, or out at the sides, stay; a specimen without any is left exactly as it was.
std::size_t remove_protruding_loose_grains(World& world) {
  const std::size_t n = world.p.size();
  const std::vector<int> nb = intact_bond_counts(world);
  const auto bonded = [&](std::size_t i) { return nb[i] > 0 || world.p.clump[i] >= 0; };
  double ymin = std::numeric_limits<double>::max(), ymax = -ymin;
  for (std::size_t i = 0; i < n; ++i) {
    if (!bonded(i)) continue;
    ymin = std::min(ymin, world.p.x[i].y() - world.p.r[i]);
    ymax = std::max(ymax, world.p.x[i].y() + world.p.r[i]);
  }
  std::vector<std::uint8_t> keep(n, 1);
  std::size_t removed = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (bonded(i)) continue;
    if (world.p.x[i].y() - world.p.r[i] < ymin || world.p.x[i].y() + world.p.r[i] > ymax) {
      keep[i] = 0;
      ++removed;
    }
  }
  if (removed > 0) world.compact(keep);  // velocities are already zero (genesis's last step)
  return removed;
}

GenesisReport generate_specimen(World& world, const SpecimenSettings& g, const MaterialSettings& material,
                                const SolverSettings& step, const WallSettings& wall, std::uint64_t seed,
                                const ProgressFn& progress) {
  PairRules rules;
  rules.materials = {material};
  return generate_specimen(world, g, rules, step, wall, seed, progress);
}

namespace {
/// Stage 1: the walls of the box, and radii uniform in [Rmin, Rmax] scaled so the solid area is
/// exactly (1 - n) of the box, placed at half size without overlap; frictionless for the expansion.
void place_packing(World& world, const SpecimenSettings& g, const PairRules& rules,
                   const SolverSettings& step, const WallSettings& wall, std::uint64_t seed, const Box& box,
                   const std::function<void(std::string_view, double)>& report_progress) {
  const MaterialSettings& material = rules.materials[0];
  world.rules = rules;
  world.set_step_settings(step);
  // Genesis packs and relaxes with the bodies' true inertia: the specimen is the same with and
  // without per-body density scaling, which applies from the test's World::update_dt on.
  world.set_body_scaling(false);
  world.set_wall_settings(wall);
  const double kw = wall_kn(wall, material);
  world.add_wall({Vec2(0, 0), Vec2(0, 1), Vec2(0, 0), kw});       // 0 bottom
  world.add_wall({Vec2(0, box.h), Vec2(0, -1), Vec2(0, 0), kw});  // 1 top
  world.add_wall({Vec2(0, 0), Vec2(1, 0), Vec2(0, 0), kw});       // 2 left
  world.add_wall({Vec2(box.w, 0), Vec2(-1, 0), Vec2(0, 0), kw});  // 3 right

  // 1. Radii uniform in [Rmin, Rmax], scaled so the solid area is exactly (1 - n) of the box.
  Random rng(seed);
  const std::size_t n = estimate_particle_count(g);
  std::vector<double> radii(n);
  double area = 0.0;
  for (auto& r : radii) {
    r = rng.uniform(g.rmin, g.rmin * g.rmax_over_rmin);
    area += kPi * r * r;
  }
  const double fit = std::sqrt((1.0 - g.porosity) * box.w * box.h / area);
  for (auto& r : radii) r *= fit;
  report_progress("placing particles", 0.0);
  place_particles(world, radii, box, 0.5, rng);
  world.sort_spatially();
  // 2. (below) frictionless, so the packing gets dense and isotropic.
  world.set_friction_override(0.0);
}

/// Stage 4: floaters re-seated, then the packing's wall stress, floater count and porosity.
void eliminate_floaters_and_measure(World& world, const SpecimenSettings& g, GenesisReport& rep,
                                    const std::function<void(std::string_view, double)>& report_progress) {
  // 4. Floater elimination. No cycling afterwards: at the installed stress the packing is so lightly
  // loaded that any settling makes new floaters, and the re-seated disks carry almost no force.
  for (int pass = 0; pass < 3; ++pass) {
    world.rebuild_neighbours();
    if (eliminate_floaters(world, g.min_contacts, 3.0 * world.rmax()) == 0) break;
    report_progress("floater elimination", 0.7 + 0.03 * pass);
  }
  world.rebuild_neighbours();
  world.run(1);  // wall forces of the final packing
  rep.isotropic_stress = wall_stress(world, box_now(world));
  {
    const auto counts = world.contact_counts();
    rep.floaters = static_cast<std::size_t>(
        std::count_if(counts.begin(), counts.end(), [&](int c) { return c < g.min_contacts; }));
  }
  double solid = 0.0;
  for (double r : world.p.r) solid += kPi * r * r;
  const Box final_box = box_now(world);
  rep.porosity = 1.0 - solid / (final_box.w * final_box.h);
}

/// Stage 6 for a disk: the specimen cut to the disk, and rim disks held by one bond removed.
void carve_disk(World& world, const SpecimenSettings& g) {
  const Vec2 c(0.5 * (world.walls[2].point.x() + world.walls[3].point.x()),
               0.5 * (world.walls[0].point.y() + world.walls[1].point.y()));
  std::vector<std::uint8_t> keep(world.p.size());
  for (std::size_t i = 0; i < world.p.size(); ++i)
    keep[i] = (world.p.x[i] - c).norm() + world.p.r[i] <= 0.5 * g.diameter ? 1 : 0;
  world.compact(keep);
  // Cutting leaves disks on the rim held by one bond: a platen would push them aside before it
  // loads the specimen. Remove them (repeatedly: a removal can leave a neighbour with one bond).
  for (int pass = 0; pass < 10; ++pass) {
    const std::vector<int> nb = intact_bond_counts(world);  // all intact: just installed
    std::vector<std::uint8_t> keep2(world.p.size());
    bool any = false;
    for (std::size_t i = 0; i < world.p.size(); ++i) {
      keep2[i] = nb[i] >= 2 ? 1 : 0;
      any = any || !keep2[i];
    }
    if (!any) break;
    world.compact(keep2);
  }
}

GenesisReport genesis_from(World& world, const SpecimenSettings& g, const PairRules& rules,
                           const SolverSettings& step, const WallSettings& wall, std::uint64_t seed,
                           const GenesisCursor* from, const ProgressFn& progress,
                           const GenesisCheckpoint& checkpoint);
}  // namespace

GenesisReport generate_specimen(World& world, const SpecimenSettings& g, const PairRules& rules,
                                const SolverSettings& step, const WallSettings& wall, std::uint64_t seed,
                                const ProgressFn& progress, const GenesisCheckpoint& checkpoint) {
  return genesis_from(world, g, rules, step, wall, seed, nullptr, progress, checkpoint);
}

GenesisReport resume_specimen(World& world, const SpecimenSettings& g, const PairRules& rules,
                              const SolverSettings& step, std::uint64_t seed, const GenesisCursor& from,
                              const ProgressFn& progress, const GenesisCheckpoint& checkpoint) {
  if (from.stage < 1 || from.stage > 2) throw std::invalid_argument("genesis: no such stage to go on from");
  return genesis_from(world, g, rules, step, WallSettings{}, seed, &from, progress, checkpoint);
}

namespace {
GenesisReport genesis_from(World& world, const SpecimenSettings& g, const PairRules& rules,
                           const SolverSettings& step, const WallSettings& wall, std::uint64_t seed,
                           const GenesisCursor* from, const ProgressFn& progress,
                           const GenesisCheckpoint& checkpoint) {
  if (rules.materials.empty() || (rules.clumps.content > 0.0 && rules.materials.size() < 2))
    throw std::invalid_argument("genesis: the pair rules need a matrix (and a clump) material");
  const MaterialSettings& material = rules.materials[0];
  // The last stage reported is reported again at each equilibrium check: a progress line that
  // moves, and a caller's stop request (thrown from `progress`) answered within 200 steps.
  std::string_view last_stage = "placing particles";
  double last_fraction = 0.0;
  auto report_progress = [&](std::string_view stage, double f) {
    last_stage = stage;
    last_fraction = f;
    if (progress) progress(stage, f);
  };
  const std::function<void()> tick = [&] {
    if (progress) progress(last_stage, last_fraction);
  };
  GenesisReport rep = from ? from->rep : GenesisReport{};
  const Box box = box_of(g);
  // Until bonding genesis solves a static problem: with the key, by dynamic relaxation.
  world.set_dynamic_relaxation(g.genesis_density_scaling);
  const int stages = 5;
  // Resumed: the World's bytes hold everything up to the cursor (walls, settings, packing).
  const int first_stage = !from ? 1 : from->stage == 1 ? from->index + 1 : stages + 1;
  if (!from) {
    place_packing(world, g, rules, step, wall, seed, box, report_progress);
  }

  // 2. Expansion in stages; each but the last ends at specimen.expansion_rest_ratio.
  const std::int64_t stage_steps = 20000;
  for (int s = first_stage; s <= stages; ++s) {
    const double target = 0.5 + 0.5 * s / stages;
    const double prev = 0.5 + 0.5 * (s - 1) / stages;
    scale_radii(world, target / prev);
    world.update_dt();
    const double ratio = s < stages ? g.expansion_rest_ratio : 1e-2;
    rep.steps_expansion += cycle_to_equilibrium(world, g.equilibrium, ratio, stage_steps, 200, tick);
    report_progress("radius expansion", 0.5 * s / stages);
    if (checkpoint) checkpoint(world, GenesisCursor{1, s, 0.0, 0.0, rep});
  }

  // 3. Isotropic stress: scale radii with a secant estimate of the packing stiffness.
  const bool in_isotropic = from && from->stage == 2;
  double modulus = in_isotropic ? from->modulus : material.Ec;  // first guess of d(stress)/d(strain)
  double sigma = in_isotropic ? from->sigma : wall_stress(world, box);
  for (int it = in_isotropic ? from->index + 1 : 0; it < 30; ++it) {
    if (std::fabs(sigma - g.isotropic_stress) <= g.isotropic_tolerance * g.isotropic_stress) break;
    double strain = (g.isotropic_stress - sigma) / modulus;
    strain = std::clamp(strain, -2e-3, 2e-3);
    scale_radii(world, 1.0 + strain);
    world.update_dt();
    rep.steps_isotropic += cycle_to_equilibrium(world, g.equilibrium, 1e-2, 10000, 200, tick);
    const double next = wall_stress(world, box);
    if (std::fabs(next - sigma) > 1e-9 * material.Ec && std::fabs(strain) > 0.0) {
      const double secant = (next - sigma) / strain;
      if (secant > 1e-4 * material.Ec && secant < 10.0 * material.Ec) modulus = secant;
    }
    sigma = next;
    report_progress("isotropic stress", 0.5 + 0.02 * it);
    if (checkpoint) checkpoint(world, GenesisCursor{2, it, modulus, sigma, rep});
  }

  // The dynamic relaxation's packing is its static answer: its residual velocities, larger than the
  // true masses' (lighter bodies, the same forces), go before the floaters are re-seated, which
  // otherwise lose their tangent contacts in the next step (DanBa: 215 floaters, 12 without them).
  if (world.dynamic_relaxation()) come_to_rest(world);
  eliminate_floaters_and_measure(world, g, rep, report_progress);
  report_progress("bonding", 0.85);

  // Renumber along a space-filling curve before bonding: the step then walks memory in order.
  world.sort_spatially();

  // 5a. Clumps grown from random seeds (stiff grains); 5b. joint planes placed (schistosity).
  if (rules.clumps.content > 0.0) {
    Random crng(seed ^ 0xc1a3b5ULL);
    rep.clumped_fraction = grow_clumps(world, rules.clumps, 1, crng);
    report_progress("clump growth", 0.8);
  }
  if (rules.joints.enabled) {
    Random jrng(seed ^ 0x701e7ULL);
    rep.joint_planes = assign_joint_layers(world, rules.joints, jrng);
  }

  // 5. Bonds, installed with zero force, each with the properties of what it joins.
  world.set_dynamic_relaxation(false);
  world.set_friction_override(-1.0);
  rep.bonds = world.install_bonds(g.bond_gap_ratio, seed);

  // 6. Carve the disk, remove the walls, relax.
  if (g.shape == SpecimenShape::Disk) {
    carve_disk(world, g);
  }
  // 7. Clumps become rigid bodies; the walls go; the specimen relaxes.
  if (rules.clumps.content > 0.0) {
    world.build_clumps();
    rep.clumps = world.clumps.size();
    rep.clumped_fraction = world.clumped_fraction();
  }
  for (auto& w : world.walls) w.active = false;
  world.invalidate_neighbours();
  world.set_body_scaling(g.relax_with_body_scaling);
  world.update_dt();
  rep.steps_relaxation += cycle_to_equilibrium(world, g.equilibrium, 1e-3, 20000, 200, tick);
  come_to_rest(world);
  // Relaxation may break a few bonds: counted in the report (before a removal, which clears the
  // log with the particles it renumbers), while the test starts with an empty log.
  rep.relaxation_breaks = world.cracks.size();
  if (g.remove_loose_grains) rep.loose_removed = remove_protruding_loose_grains(world);
  rep.particles = world.p.size();
  rep.bonds = world.intact_bond_count();
  world.cracks.clear();
  world.set_body_scaling(step.body_scaling);
  report_progress("genesis done", 1.0);
  return rep;
}
}  // namespace

void finish_specimen(World& world, const SpecimenSettings& g, const FlawSettings& flaws,
                     const FlatJointSettings& flat_joint, std::uint64_t seed, const ProgressFn& progress,
                     GenesisReport& rep) {
  if (flaws.any()) {
    const FlawReport f = apply_flaws(world, flaws, seed);
    rep.open_flaws = f.open;
    rep.damaged_flaws = f.damaged;
    rep.mean_aperture = f.mean_aperture;
    // The bonds that went carried the small genesis stresses: let the specimen settle again.
    rep.steps_relaxation += cycle_to_equilibrium(world, g.equilibrium, 1e-3, 20000, 200, [&] {
      if (progress) progress("settling after the flaws", 1.0);
    });
    come_to_rest(world);
    rep.bonds = world.intact_bond_count();
    world.cracks.clear();
  }
  // Flat joints take over the settled bonds and contacts with their forces: no new equilibrium.
  rep.flat_joints = world.install_flat_joints(flat_joint);
}

}  // namespace bpm2d
