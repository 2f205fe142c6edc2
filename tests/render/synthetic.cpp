#include "synthetic.h"

#include <cmath>
#include <cstdint>

namespace bpm2d::testing {
namespace {

// SplitMix64 finaliser: a good, portable integer hash.
std::uint64_t hash(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}
float unit(std::uint64_t x) { return static_cast<float>(hash(x) >> 40) / 16777216.0f; }

}  // namespace

Snapshot make_synthetic(const SyntheticOptions& o) {
  Snapshot s;
  s.title = "synthetic";
  s.test = "UCS";
  s.step = 12000;
  s.time = 0.012;
  const float r = o.radius;
  const float dy_row = std::sqrt(3.0f) * r;
  const float width = static_cast<float>(o.cols) * 2 * r + r;
  const float height = static_cast<float>(o.rows - 1) * dy_row + 2 * r;
  s.xmin = 0;
  s.xmax = width;
  s.ymin = 0;
  s.ymax = height;
  const float xc = 0.5f * width;

  // Joint planes, inclined 60 degrees, evenly spaced through the specimen.
  for (int k = 0; k < o.planes; ++k) {
    SnapshotPlane p;
    p.nx = -0.5f;
    p.ny = 0.8660254f;
    const float t = static_cast<float>(k + 1) / static_cast<float>(o.planes + 1);
    p.offset = p.nx * xc + p.ny * (t * height);
    s.planes.push_back(p);
  }

  const double strain = 0.0015;  // current axial strain
  s.particles.reserve(static_cast<std::size_t>(o.cols) * o.rows);
  for (int j = 0; j < o.rows; ++j) {
    for (int i = 0; i < o.cols; ++i) {
      const auto id = static_cast<std::uint64_t>(j * o.cols + i);
      SnapshotParticle p;
      p.x = r + 2 * r * static_cast<float>(i) + ((j % 2) ? r : 0.0f);
      p.y = r + dy_row * static_cast<float>(j);
      p.r = r * (0.85f + 0.15f * unit(id));
      p.layer = 0;
      for (const SnapshotPlane& pl : s.planes) p.layer += (pl.nx * p.x + pl.ny * p.y > pl.offset);
      // Fragments: a main body, a wedge split off along a diagonal, a corner chip.
      p.fragment = (p.x + 0.6f * p.y < 0.45f * width) ? 1 : 0;
      if (p.x > 0.8f * width && p.y > 0.85f * height) p.fragment = 2;
      // UCS-like field: top platen moves down, lateral bulging.
      p.dy = static_cast<float>(-strain * p.y);
      p.dx = static_cast<float>(0.3 * strain * (p.x - xc));
      p.disp = std::hypot(p.dx, p.dy);
      const float lateral = std::abs(p.x - xc) / width;
      p.stress = 60e6f * (0.7f - 1.6f * lateral) + 8e6f * std::sin(9.0f * p.y / height) +
                 4e6f * (unit(id + 777) - 0.5f);
      s.particles.push_back(p);
    }
  }
  // Clumps: a seed particle and its six lattice neighbours.
  for (int c = 0; c < o.clumps; ++c) {
    const auto seed = static_cast<std::size_t>(hash(1000 + c) % s.particles.size());
    const SnapshotParticle& sp = s.particles[seed];
    const float sx = sp.x, sy = sp.y;
    for (SnapshotParticle& p : s.particles) {
      if (p.clump < 0 && std::hypot(p.x - sx, p.y - sy) < 2.2f * r) p.clump = c;
    }
  }

  // Links between lattice neighbours: right, and the two above.
  auto index = [&](int i, int j) { return j * o.cols + i; };
  auto add_link = [&](int a, int b) {
    const auto key = static_cast<std::uint64_t>(a) * 1000003u + static_cast<std::uint64_t>(b);
    if (unit(key) >= o.link_keep) return;
    const SnapshotParticle& pa = s.particles[static_cast<std::size_t>(a)];
    const SnapshotParticle& pb = s.particles[static_cast<std::size_t>(b)];
    SnapshotLink l;
    l.a = a;
    l.b = b;
    const float my = 0.5f * (pa.y + pb.y);
    // Mostly compression with chain-like modulation, ~15% tension.
    const float mag = 2e4f * (0.15f + 0.85f * std::abs(std::sin(7.0f * my / height + 3.0f * pa.x / width)));
    l.force = unit(key + 1) < 0.15f ? 0.4f * mag : -mag;
    l.bonded = unit(key + 2) < 0.9f;
    if (pa.layer != pb.layer) {
      l.kind = ContactKind::Joint;
    } else if (pa.clump != pb.clump && (pa.clump >= 0 || pb.clump >= 0)) {
      l.kind = ContactKind::ClumpInterface;
    }
    s.links.push_back(l);
  };
  for (int j = 0; j < o.rows; ++j) {
    for (int i = 0; i < o.cols; ++i) {
      if (i + 1 < o.cols) add_link(index(i, j), index(i + 1, j));
      if (j + 1 < o.rows) {
        // Odd rows are shifted right by r: their upper neighbours are i and i+1, even rows' i-1
        // and i.
        const int left = (j % 2) ? i : i - 1;
        if (left >= 0) add_link(index(i, j), index(left, j + 1));
        if (left + 1 < o.cols) add_link(index(i, j), index(left + 1, j + 1));
      }
    }
  }

  // Cracks at the contact points of chosen links.
  for (int k = 0; k < o.cracks && !s.links.empty(); ++k) {
    const SnapshotLink& l = s.links[static_cast<std::size_t>(hash(5000 + k) % s.links.size())];
    const SnapshotParticle& pa = s.particles[static_cast<std::size_t>(l.a)];
    const SnapshotParticle& pb = s.particles[static_cast<std::size_t>(l.b)];
    SnapshotCrack c;
    const float d = std::hypot(pb.x - pa.x, pb.y - pa.y);
    c.nx = (pb.x - pa.x) / d;
    c.ny = (pb.y - pa.y) / d;
    c.x = pa.x + c.nx * pa.r;
    c.y = pa.y + c.ny * pa.r;
    c.length = 2 * r;
    c.mode = (k % 2) ? CrackMode::Shear : CrackMode::Tension;
    c.kind = l.kind;
    c.step = 10000 + 100 * k;
    s.cracks.push_back(c);
  }

  // Platens a little wider than the specimen.
  s.walls.push_back(SnapshotWall{-0.1f * width, 0, 1.1f * width, 0});
  s.walls.push_back(SnapshotWall{-0.1f * width, height, 1.1f * width, height});

  // Loading curve up to the current strain, pre-peak (peak at 1.2x the current strain).
  const double peak_strain = 1.2 * strain, peak_stress = 95e6;
  for (int k = 0; k < o.curve_samples; ++k) {
    const double e = strain * (k + 1) / o.curve_samples;
    const double q = 1 - e / peak_strain;
    s.curve_strain.push_back(static_cast<float>(e));
    s.curve_stress.push_back(static_cast<float>(peak_stress * (1 - q * q)));
    const double t = static_cast<double>(k + 1) / o.curve_samples;
    s.curve_cracks.push_back(static_cast<float>(std::floor(o.cracks * t * t * t)));
  }
  s.axial_strain = strain;
  s.axial_stress = s.curve_stress.empty() ? 0 : s.curve_stress.back();
  return s;
}

}  // namespace bpm2d::testing
