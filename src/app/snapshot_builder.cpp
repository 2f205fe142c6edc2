#include "app/snapshot_builder.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace bpm2d {
namespace {

struct UnionFind {
  std::vector<std::int32_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) {
    for (std::size_t i = 0; i < n; ++i) parent[i] = static_cast<std::int32_t>(i);
  }
  std::int32_t find(std::int32_t i) {
    while (parent[i] != i) {
      parent[i] = parent[parent[i]];  // path halving
      i = parent[i];
    }
    return i;
  }
  void unite(std::int32_t a, std::int32_t b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    // The smaller index becomes the root, so a root is its cluster's lowest index.
    if (b < a) std::swap(a, b);
    parent[b] = a;
  }
};

/// The contact point of a pair from the current positions: the middle of the overlap (or gap),
/// as pair_kinematics.h places it for the laws.
Vec2 contact_point(const World& w, std::int32_t a, std::int32_t b) {
  const Vec2 d = w.p.x[b] - w.p.x[a];
  const double dist = d.norm();
  const Vec2 n = dist > 0.0 ? Vec2(d / dist) : Vec2(1.0, 0.0);
  const double overlap = w.p.r[a] + w.p.r[b] - dist;
  return w.p.x[a] + (w.p.r[a] - 0.5 * overlap) * n;
}

}  // namespace

std::vector<std::int32_t> bonded_fragments(const World& w) {
  const std::size_t n = w.p.size();
  UnionFind uf(n);
  w.for_each_bond([&uf](const BondedPair& q) {
    if (q.intact) uf.unite(q.a, q.b);
  });
  std::vector<std::int32_t> id(n, -1), root_id(n, -1);
  std::int32_t next = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::int32_t r = uf.find(static_cast<std::int32_t>(i));
    if (root_id[r] < 0) root_id[r] = next++;  // roots are met in increasing order of lowest index
    id[i] = root_id[r];
  }
  return id;
}

std::vector<double> particle_mean_stress(const World& w) {
  const std::size_t n = w.p.size();
  std::vector<double> trace(n, 0.0);  // sum over pairs of (x_c - x_p) . f_p
  const auto add_pair = [&](std::int32_t a, std::int32_t b, const PairForce& pf) {
    const Vec2 c = contact_point(w, a, b);
    trace[b] += (c - w.p.x[b]).dot(pf.force_b);
    trace[a] += (c - w.p.x[a]).dot(-pf.force_b);
  };
  for (std::size_t k = 0; k < w.contacts.size(); ++k)
    add_pair(w.contacts.a[k], w.contacts.b[k], w.contact_force(k));
  w.for_each_bond([&add_pair](const BondedPair& q) { add_pair(q.a, q.b, q.force); });
  // Platens: the wall law (world_step.cpp, wall_forces) from the current positions; its contact point is on
  // the wall.
  for (const Wall& wall : w.walls) {
    if (!wall.active) continue;
    for (std::size_t i = 0; i < n; ++i) {
      Vec2 dir = wall.normal;
      double dist = (w.p.x[i] - wall.point).dot(wall.normal);
      double pen = w.p.r[i] - dist;
      if (wall.radius > 0.0) {  // a jaw: along the line to its centre
        pen = wall.penetration(w.p.x[i], w.p.r[i], dir);
        dist = w.p.r[i] - pen;
      }
      if (pen <= 0.0) continue;
      const Vec2 f = wall.kn * pen * dir;
      trace[i] += (-dist * dir).dot(f);
    }
  }
  std::vector<double> mean(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const double area = std::numbers::pi * w.p.r[i] * w.p.r[i];
    mean[i] = -0.5 * trace[i] / area;  // sigma = -(1/A) sum (x_c - x_p) (x) f; mean = trace / 2
  }
  return mean;
}

namespace {
/// The active walls as segments a little beyond the specimen, as a platen is; a jaw as its arc.
void add_walls(const World& w, Snapshot& s) {
  const std::size_t n = w.p.size();
  for (const Wall& wall : w.walls) {
    if (!wall.active || n == 0) continue;
    const Vec2 t(-wall.normal.y(), wall.normal.x());
    double lo = std::numeric_limits<double>::max(), hi = -lo;
    for (std::size_t i = 0; i < n; ++i) {
      const double u = (w.p.x[i] - wall.point).dot(t);
      lo = std::min(lo, u - w.p.r[i]);
      hi = std::max(hi, u + w.p.r[i]);
    }
    const double pad = 0.04 * (hi - lo);  // a little beyond the specimen, as a platen is
    if (wall.radius > 0.0) {
      // A jaw: its arc over a third of the specimen's width each side of its deepest point, as
      // segments.
      const Vec2 c = wall.point + wall.radius * wall.normal;
      const double half = std::asin(std::min(1.0, (hi - lo) / (3.0 * wall.radius)));
      const int pieces = 16;
      auto at = [&](int k) {
        const double a = -half + 2.0 * half * k / pieces;
        return Vec2(c - wall.radius * (std::cos(a) * wall.normal - std::sin(a) * t));
      };
      for (int k = 0; k < pieces; ++k) {
        const Vec2 p0 = at(k), p1 = at(k + 1);
        s.walls.push_back({static_cast<float>(p0.x()), static_cast<float>(p0.y()), static_cast<float>(p1.x()),
                           static_cast<float>(p1.y())});
      }
      continue;
    }
    const Vec2 p0 = wall.point + (lo - pad) * t, p1 = wall.point + (hi + pad) * t;
    s.walls.push_back({static_cast<float>(p0.x()), static_cast<float>(p0.y()), static_cast<float>(p1.x()),
                       static_cast<float>(p1.y())});
  }
}
}  // namespace

Snapshot make_snapshot(const World& w, const std::vector<Sample>& series, const std::string& title,
                       const std::string& test_name) {
  Snapshot s;
  s.title = title;
  s.test = test_name;
  if (!series.empty()) {
    const Sample& last = series.back();
    s.step = last.step;
    s.time = last.time;
    s.axial_strain = last.axial_strain;
    s.axial_stress = last.axial_stress;
  }
  const std::size_t n = w.p.size();
  const std::vector<std::int32_t> fragment = bonded_fragments(w);
  const std::vector<double> stress = particle_mean_stress(w);
  const bool have_clump = w.p.clump.size() == n, have_layer = w.p.layer.size() == n;
  double xmin = std::numeric_limits<double>::max(), xmax = -xmin, ymin = xmin, ymax = -xmin;
  s.particles.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    SnapshotParticle& q = s.particles[i];
    const Vec2& x = w.p.x[i];
    const double r = w.p.r[i];
    q.x = static_cast<float>(x.x());
    q.y = static_cast<float>(x.y());
    q.r = static_cast<float>(r);
    q.clump = have_clump ? w.p.clump[i] : -1;
    q.layer = have_layer ? w.p.layer[i] : -1;
    q.fragment = fragment[i];
    const Vec2 d = x - w.p.x_ref[i];
    q.dx = static_cast<float>(d.x());
    q.dy = static_cast<float>(d.y());
    q.disp = static_cast<float>(d.norm());
    q.stress = static_cast<float>(stress[i]);
    xmin = std::min(xmin, x.x() - r);
    xmax = std::max(xmax, x.x() + r);
    ymin = std::min(ymin, x.y() - r);
    ymax = std::max(ymax, x.y() + r);
  }
  if (n == 0) xmin = xmax = ymin = ymax = 0.0;
  s.xmin = static_cast<float>(xmin);
  s.xmax = static_cast<float>(xmax);
  s.ymin = static_cast<float>(ymin);
  s.ymax = static_cast<float>(ymax);

  s.links.reserve(w.bond_count() + w.contacts.size() / 4);
  w.for_each_bond([&s](const BondedPair& q) {
    SnapshotLink l;
    l.a = q.a;
    l.b = q.b;
    l.bonded = q.intact;
    l.force = static_cast<float>(q.tension - q.compression);
    l.kind = q.kind;
    s.links.push_back(l);
  });
  for (std::size_t k = 0; k < w.contacts.size(); ++k) {
    if (!(w.contacts.fn[k] > 0.0)) continue;
    SnapshotLink l;
    l.a = w.contacts.a[k];
    l.b = w.contacts.b[k];
    l.force = static_cast<float>(-w.contacts.fn[k]);
    l.bonded = false;
    l.kind = ContactKind::Matrix;
    s.links.push_back(l);
  }

  s.cracks.reserve(w.cracks.size());
  for (const CrackEvent& c : w.cracks) {
    SnapshotCrack q;
    q.x = static_cast<float>(c.position.x());
    q.y = static_cast<float>(c.position.y());
    q.nx = static_cast<float>(c.normal.x());
    q.ny = static_cast<float>(c.normal.y());
    q.length = static_cast<float>(c.length);
    q.mode = c.mode;
    q.kind = c.kind;
    q.step = c.step;
    s.cracks.push_back(q);
  }

  add_walls(w, s);
  for (const JointPlane& jp : w.joint_planes)
    s.planes.push_back({static_cast<float>(jp.normal.x()), static_cast<float>(jp.normal.y()),
                        static_cast<float>(jp.offset)});

  s.curve_strain.reserve(series.size());
  s.curve_stress.reserve(series.size());
  s.curve_cracks.reserve(series.size());
  for (const Sample& smp : series) {
    s.curve_strain.push_back(static_cast<float>(smp.axial_strain));
    s.curve_stress.push_back(static_cast<float>(smp.axial_stress));
    s.curve_cracks.push_back(static_cast<float>(smp.cracks()));
  }
  return s;
}

VtkFrame make_vtk_frame(const World& w, const Sample& sample) {
  VtkFrame f;
  f.step = sample.step;
  f.time = sample.time;
  f.axial_strain = sample.axial_strain;
  f.axial_stress = sample.axial_stress;
  const std::size_t n = w.p.size();
  const std::vector<std::int32_t> fragment = bonded_fragments(w);
  f.particles.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    f.particles[i] = {w.p.x[i].x(),
                      w.p.x[i].y(),
                      w.p.r[i],
                      w.p.v[i].x(),
                      w.p.v[i].y(),
                      w.p.clump.size() == n ? w.p.clump[i] : -1,
                      w.p.layer.size() == n ? w.p.layer[i] : -1,
                      fragment[i]};
  }
  w.for_each_bond([&f](const BondedPair& q) {
    f.links.push_back(
        {q.a, q.b, q.tension - q.compression, static_cast<std::uint8_t>(q.intact ? 1 : 2), q.kind});
  });
  for (std::size_t k = 0; k < w.contacts.size(); ++k)
    if (w.contacts.fn[k] > 0.0)
      f.links.push_back({w.contacts.a[k], w.contacts.b[k], -w.contacts.fn[k], 0, ContactKind::Matrix});
  for (const CrackEvent& c : w.cracks)
    f.cracks.push_back(
        {c.position.x(), c.position.y(), c.normal.x(), c.normal.y(), c.length, c.mode, c.kind, c.step});
  return f;
}

}  // namespace bpm2d
