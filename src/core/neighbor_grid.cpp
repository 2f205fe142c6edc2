#include "core/neighbor_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/blowup.h"

namespace bpm2d {

void NeighborGrid::find_pairs(const std::vector<Vec2>& x, const std::vector<double>& r, double rmax,
                              double skin, std::vector<std::int32_t>& a, std::vector<std::int32_t>& b,
                              int threads) {
  a.clear();
  b.clear();
  const std::int32_t n = static_cast<std::int32_t>(x.size());
  if (n < 2) return;
  double xmin = std::numeric_limits<double>::max(), ymin = xmin;
  double xmax = -xmin, ymax = -xmin;
  bool finite = true;
  for (const auto& p : x) {
    finite = finite && std::isfinite(p.x()) && std::isfinite(p.y());
    xmin = std::min(xmin, p.x());
    xmax = std::max(xmax, p.x());
    ymin = std::min(ymin, p.y());
    ymax = std::max(ymax, p.y());
  }
  // A cell at least one largest interaction range wide: neighbours lie in the 3 x 3 block.
  const double cell = 2.0 * rmax + skin;
  // An assembly whose extent is not finite, or that would need over 1e8 cells, has blown up (a
  // time step above the stability limit of its laws): say so instead of exhausting memory.
  const double cells_x = (xmax - xmin) / cell, cells_y = (ymax - ymin) / cell;
  if (!finite || !std::isfinite(cells_x) || !std::isfinite(cells_y) ||
      (cells_x + 1.0) * (cells_y + 1.0) > 1e8)
    throw AssemblyBlewUp("the assembly blew up: its " + std::to_string(n) + " particles spread over " +
                         std::to_string(xmax - xmin) + " x " + std::to_string(ymax - ymin) +
                         " m; the time step is above the stability limit of these laws "
                         "(try a smaller solver.dt_safety, or solver.body_scaling = false)");
  const auto nx = static_cast<std::int32_t>(std::max(1.0, std::floor((xmax - xmin) / cell) + 1));
  const auto ny = static_cast<std::int32_t>(std::max(1.0, std::floor((ymax - ymin) / cell) + 1));
  const std::size_t ncell = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
  cell_start_.assign(ncell + 1, 0);
  cell_of_.resize(n);
  for (std::int32_t i = 0; i < n; ++i) {
    auto cx = static_cast<std::int32_t>((x[i].x() - xmin) / cell);
    auto cy = static_cast<std::int32_t>((x[i].y() - ymin) / cell);
    cx = std::clamp(cx, 0, nx - 1);
    cy = std::clamp(cy, 0, ny - 1);
    cell_of_[i] = cy * nx + cx;
    ++cell_start_[cell_of_[i] + 1];
  }
  for (std::size_t c = 0; c < ncell; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_items_.resize(n);
  scratch_.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (std::int32_t i = 0; i < n; ++i)  // ascending ids within each cell
    cell_items_[scratch_[cell_of_[i]]++] = Item{x[i].x(), x[i].y(), r[i], i};

  // Particle i's partners j > i, ascending, appended to (pa, pb): particles in order give the
  // list sorted by (i, j). The three cells of a row of the 3 x 3 block are consecutive, and so
  // are their items: one run per row.
  auto search = [&](std::int32_t i0, std::int32_t i1, std::vector<std::int32_t>& pa,
                    std::vector<std::int32_t>& pb) {
    std::vector<std::int32_t> found;
    for (std::int32_t i = i0; i < i1; ++i) {
      const std::int32_t cx = cell_of_[i] % nx, cy = cell_of_[i] / nx;
      const std::int32_t x0 = std::max(cx - 1, 0), x1 = std::min(cx + 1, nx - 1);
      const std::int32_t y0 = std::max(cy - 1, 0), y1 = std::min(cy + 1, ny - 1);
      std::size_t most = 0;
      for (std::int32_t yy = y0; yy <= y1; ++yy)
        most += static_cast<std::size_t>(cell_start_[yy * nx + x1 + 1] - cell_start_[yy * nx + x0]);
      if (found.size() < most) found.resize(most);
      std::int32_t* out = found.data();
      std::size_t count = 0;
      const double xi = x[i].x(), yi = x[i].y();
      const double ri = r[i] + skin;
      for (std::int32_t yy = y0; yy <= y1; ++yy) {
        const Item* item = cell_items_.data();
        const std::int32_t end = cell_start_[yy * nx + x1 + 1];
        for (std::int32_t s = cell_start_[yy * nx + x0]; s < end; ++s) {
          // Every candidate is written; only a partner j > i within reach advances the count.
          // The distance as (x[j] - x[i]).squaredNorm() computes it, bit for bit.
          const Item& c = item[s];
          const double dx = c.x - xi, dy = c.y - yi;
          const double reach = ri + c.r;
          out[count] = c.id;
          count += static_cast<std::size_t>((c.id > i) & (dx * dx + dy * dy < reach * reach));
        }
      }
      // A handful of partners, each cell's ascending: insertion sort.
      for (std::size_t u = 1; u < count; ++u) {
        const std::int32_t j = out[u];
        std::size_t v = u;
        for (; v > 0 && out[v - 1] > j; --v) out[v] = out[v - 1];
        out[v] = j;
      }
      for (std::size_t u = 0; u < count; ++u) {
        pa.push_back(i);
        pb.push_back(out[u]);
      }
    }
  };
  if (threads <= 1) {
    search(0, n, a, b);
    return;
  }
  parts_.resize(static_cast<std::size_t>(threads));
#pragma omp parallel for num_threads(threads) schedule(static, 1)
  for (int t = 0; t < threads; ++t) {
    Part& part = parts_[static_cast<std::size_t>(t)];
    part.a.clear();
    part.b.clear();
    const auto i0 = static_cast<std::int32_t>(static_cast<std::int64_t>(n) * t / threads);
    const auto i1 = static_cast<std::int32_t>(static_cast<std::int64_t>(n) * (t + 1) / threads);
    search(i0, i1, part.a, part.b);
  }
  for (const Part& part : parts_) {
    a.insert(a.end(), part.a.begin(), part.a.end());
    b.insert(b.end(), part.b.begin(), part.b.end());
  }
}

}  // namespace bpm2d
