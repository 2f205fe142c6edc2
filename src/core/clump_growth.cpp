#include "core/clump_growth.h"

#include <algorithm>
#include <limits>

namespace bpm2d {

double grow_clumps(World& w, const ClumpSettings& cs, std::int32_t clump_material, Random& rng) {
  const std::size_t n = w.p.size();
  if (cs.content <= 0.0 || n == 0) return 0.0;
  w.rebuild_neighbours();
  // Adjacency: touching pairs (bonded pairs do not exist yet at this point of genesis).
  std::vector<std::vector<std::int32_t>> adj(n);
  for (std::size_t k = 0; k < w.contacts.size(); ++k) {
    const auto a = w.contacts.a[k], b = w.contacts.b[k];
    const double reach = w.p.r[a] + w.p.r[b];
    if ((w.p.x[b] - w.p.x[a]).squaredNorm() < reach * reach * (1.0 + 1e-6)) {
      adj[a].push_back(b);
      adj[b].push_back(a);
    }
  }
  double total = 0.0;
  for (double r : w.p.r) total += r * r;
  const double target = cs.content * total;
  double clumped = 0.0;
  std::vector<std::int32_t> free_ids(n);
  for (std::size_t i = 0; i < n; ++i) free_ids[i] = static_cast<std::int32_t>(i);
  std::int32_t next_id = 0;
  std::vector<std::int32_t> members, frontier;
  while (clumped < target && !free_ids.empty()) {
    const std::size_t pick = static_cast<std::size_t>(rng.uniform() * free_ids.size());
    const std::int32_t seed = free_ids[std::min(pick, free_ids.size() - 1)];
    const double radius =
        std::max(0.0, rng.uniform(cs.radius - cs.radius_spread, cs.radius + cs.radius_spread));
    const std::int32_t id = next_id++;
    members.assign(1, seed);
    w.p.clump[seed] = id;
    clumped += w.p.r[seed] * w.p.r[seed];
    for (;;) {
      if (clumped >= target) break;
      // the touching unclumped particle nearest to the seed's centre
      std::int32_t best = -1;
      double best_d = std::numeric_limits<double>::max();
      for (auto m : members)
        for (auto j : adj[m]) {
          if (w.p.clump[j] >= 0) continue;
          const double d = (w.p.x[j] - w.p.x[seed]).norm();
          if (d < best_d || (d == best_d && j < best)) {
            best_d = d;
            best = j;
          }
        }
      if (best < 0 || best_d > radius) break;
      w.p.clump[best] = id;
      members.push_back(best);
      clumped += w.p.r[best] * w.p.r[best];
    }
    for (auto m : members) w.set_material(m, clump_material);
    free_ids.erase(
        std::remove_if(free_ids.begin(), free_ids.end(), [&](std::int32_t i) { return w.p.clump[i] >= 0; }),
        free_ids.end());
  }
  w.invalidate_neighbours();
  return total > 0.0 ? clumped / total : 0.0;
}

}  // namespace bpm2d
