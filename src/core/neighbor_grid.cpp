#include "core/neighbor_grid.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "core/avx2.h"
#include "core/blowup.h"
#include "core/work_split.h"

namespace bpm2d {

namespace {

/// The cell-ordered particles and the rows of one cell's 3 x 3 block, [begin, end) each.
struct Block {
  const double *x, *y, *r;
  const std::int32_t* id;
  std::int32_t begin[3], end[3];
  int rows;
};

/// Particle s of the cell-ordered arrays: writes to out every id j > id[s] within reach in its
/// block, in row order, and returns how many (out has room for the block's items and 3 more).
/// The distance as (x[j] - x[i]).squaredNorm() computes it, bit for bit.
using Candidates = std::size_t (*)(const Block& g, std::int32_t s, double skin, std::int32_t* out);

std::size_t candidates_scalar(const Block& g, std::int32_t s, double skin, std::int32_t* out) {
  const std::int32_t i = g.id[s];
  const double xi = g.x[s], yi = g.y[s], ri = g.r[s] + skin;
  std::size_t count = 0;
  for (int row = 0; row < g.rows; ++row)
    for (std::int32_t c = g.begin[row]; c < g.end[row]; ++c) {
      // Every candidate is written; only a partner within reach advances the count.
      const double dx = g.x[c] - xi, dy = g.y[c] - yi;
      const double reach = ri + g.r[c];
      out[count] = g.id[c];
      count += static_cast<std::size_t>((g.id[c] > i) & (dx * dx + dy * dy < reach * reach));
    }
  return count;
}

/// Byte shuffles that move the int32 lanes set in a 4-bit mask to the front, and the masks' counts.
struct Compress {
  alignas(16) std::uint8_t shuffle[16][16];
  std::uint8_t count[16];
  constexpr Compress() : shuffle{}, count{} {
    for (int m = 0; m < 16; ++m) {
      int k = 0;
      for (int lane = 0; lane < 4; ++lane)
        if (m & (1 << lane)) {
          for (int byte = 0; byte < 4; ++byte)
            shuffle[m][4 * k + byte] = static_cast<std::uint8_t>(4 * lane + byte);
          ++k;
        }
      for (int byte = 4 * k; byte < 16; ++byte) shuffle[m][byte] = 0x80;
      count[m] = static_cast<std::uint8_t>(k);
    }
  }
};
constexpr Compress kCompress;

/// candidates_scalar four candidates at a time, without a branch on the test: the same
/// operations in each lane; reads up to three items past a row's end (the arrays' spare entries)
/// and masks them off.
BPM2D_AVX2 std::size_t candidates_avx2(const Block& g, std::int32_t s, double skin, std::int32_t* out) {
  const __m256d xi = _mm256_set1_pd(g.x[s]), yi = _mm256_set1_pd(g.y[s]);
  const __m256d ri = _mm256_set1_pd(g.r[s] + skin), i = _mm256_set1_pd(static_cast<double>(g.id[s]));
  std::size_t count = 0;
  for (int row = 0; row < g.rows; ++row)
    for (std::int32_t c = g.begin[row]; c < g.end[row]; c += 4) {
      const __m256d dx = _mm256_sub_pd(_mm256_loadu_pd(g.x + c), xi);
      const __m256d dy = _mm256_sub_pd(_mm256_loadu_pd(g.y + c), yi);
      const __m256d reach = _mm256_add_pd(ri, _mm256_loadu_pd(g.r + c));
      const __m256d d2 = _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy));
      const __m128i id = _mm_loadu_si128(reinterpret_cast<const __m128i*>(g.id + c));
      const __m256d hit = _mm256_and_pd(_mm256_cmp_pd(d2, _mm256_mul_pd(reach, reach), _CMP_LT_OQ),
                                        _mm256_cmp_pd(_mm256_cvtepi32_pd(id), i, _CMP_GT_OQ));
      const std::int32_t left = g.end[row] - c;
      const auto m = static_cast<unsigned>(_mm256_movemask_pd(hit)) & (left >= 4 ? 15u : (1u << left) - 1u);
      const __m128i order = _mm_load_si128(reinterpret_cast<const __m128i*>(kCompress.shuffle[m]));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(out + count), _mm_shuffle_epi8(id, order));
      count += kCompress.count[m];
    }
  return count;
}

}  // namespace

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
  xmin_ = xmin;
  ymin_ = ymin;
  cell_ = cell;
  nx_ = static_cast<std::int32_t>(std::max(1.0, std::floor((xmax - xmin) / cell) + 1));
  ny_ = static_cast<std::int32_t>(std::max(1.0, std::floor((ymax - ymin) / cell) + 1));
  cell_start_.resize(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_) + 1);
  cell_of_.resize(static_cast<std::size_t>(n));
  for (auto* v : {&item_x_, &item_y_, &item_r_}) v->resize(static_cast<std::size_t>(n) + 3, 0.0);
  item_id_.resize(static_cast<std::size_t>(n) + 3, -1);
  item_of_.resize(static_cast<std::size_t>(n));
  found_count_.resize(static_cast<std::size_t>(n));
  found_at_.resize(static_cast<std::size_t>(n));
  found_in_.resize(static_cast<std::size_t>(n));
  const int nt = std::clamp(threads, 1, static_cast<int>(n));
  parts_.resize(static_cast<std::size_t>(nt));
  const auto passes = [&](int t, int count) {
    bin(x, r, t, count);
    search(skin, t, count);
    join(a, b, t, count);
  };
  if (nt == 1) {
    passes(0, 1);
    return;
  }
#pragma omp parallel num_threads(nt)
  passes(omp_get_thread_num(), omp_get_num_threads());
}

void NeighborGrid::bin(const std::vector<Vec2>& x, const std::vector<double>& r, int t, int nt) {
  // Each thread counts its id range's particles per cell, the cells' starts follow from the
  // counts in thread order, and each thread places its range from its own start in each cell:
  // ascending ids within each cell, whatever the thread count.
  const auto n = static_cast<std::int32_t>(x.size());
  const std::size_t ncell = cell_start_.size() - 1;
  std::vector<std::int32_t>& count = parts_[static_cast<std::size_t>(t)].count;
  count.assign(ncell, 0);
  const auto [i0, i1] = even_range(n, t, nt);
  for (std::int32_t i = i0; i < i1; ++i) {
    const auto cx = std::clamp(static_cast<std::int32_t>((x[i].x() - xmin_) / cell_), 0, nx_ - 1);
    const auto cy = std::clamp(static_cast<std::int32_t>((x[i].y() - ymin_) / cell_), 0, ny_ - 1);
    cell_of_[i] = cy * nx_ + cx;
    ++count[static_cast<std::size_t>(cell_of_[i])];
  }
#pragma omp barrier
#pragma omp single
  {
    std::int32_t pos = 0;
    for (std::size_t c = 0; c < ncell; ++c) {
      cell_start_[c] = pos;
      for (Part& part : parts_) {
        const std::int32_t k = part.count[c];
        part.count[c] = pos;  // from here on: where the thread's next particle of cell c goes
        pos += k;
      }
    }
    cell_start_[ncell] = pos;
  }
  for (std::int32_t i = i0; i < i1; ++i) {
    const auto at = static_cast<std::size_t>(count[static_cast<std::size_t>(cell_of_[i])]++);
    item_x_[at] = x[i].x();
    item_y_[at] = x[i].y();
    item_r_[at] = r[i];
    item_id_[at] = i;
    item_of_[static_cast<std::size_t>(i)] = static_cast<std::int32_t>(at);
  }
#pragma omp barrier
}

void NeighborGrid::search(double skin, int t, int nt) {
  // Cell by cell, so that one cell's particles read the same rows of items; the thread's cells
  // are those whose first item falls in its share of the items. Particle i's partners j > i,
  // ascending, go to its thread's part; join() puts them in id order.
  Part& part = parts_[static_cast<std::size_t>(t)];
  part.partners.clear();
  const Candidates candidates = vector_search_ && avx2::wanted() ? &candidates_avx2 : &candidates_scalar;
  const std::size_t ncell = cell_start_.size() - 1;
  const auto [s0, s1] = even_range(cell_start_[ncell], t, nt);
  const auto first = [&](std::int64_t s) {
    return static_cast<std::int32_t>(std::lower_bound(cell_start_.begin(), cell_start_.end() - 1, s) -
                                     cell_start_.begin());
  };
  const std::int32_t c0 = first(s0), c1 = t + 1 == nt ? static_cast<std::int32_t>(ncell) : first(s1);
  Block g{item_x_.data(), item_y_.data(), item_r_.data(), item_id_.data(), {}, {}, 0};
  for (std::int32_t c = c0; c < c1; ++c) {
    if (cell_start_[c] == cell_start_[c + 1]) continue;
    const std::int32_t cx = c % nx_, cy = c / nx_;
    const std::int32_t x0 = std::max(cx - 1, 0), x1 = std::min(cx + 1, nx_ - 1);
    const std::int32_t y0 = std::max(cy - 1, 0), y1 = std::min(cy + 1, ny_ - 1);
    std::size_t most = 0;
    g.rows = 0;
    for (std::int32_t yy = y0; yy <= y1; ++yy, ++g.rows) {
      g.begin[g.rows] = cell_start_[yy * nx_ + x0];
      g.end[g.rows] = cell_start_[yy * nx_ + x1 + 1];
      most += static_cast<std::size_t>(g.end[g.rows] - g.begin[g.rows]);
    }
    if (part.found.size() < most + 3) part.found.resize(most + 3);
    std::int32_t* out = part.found.data();
    for (std::int32_t s = cell_start_[c]; s < cell_start_[c + 1]; ++s) {
      const std::size_t count = candidates(g, s, skin, out);
      // A handful of distinct partners, each placed at its rank (how many are smaller): sorted
      // ascending without a branch on the data.
      const std::size_t at = part.partners.size();
      part.partners.resize(at + count);
      std::int32_t* sorted = part.partners.data() + at;
      for (std::size_t u = 0; u < count; ++u) {
        std::size_t rank = 0;
        for (std::size_t v = 0; v < count; ++v) rank += static_cast<std::size_t>(out[v] < out[u]);
        sorted[rank] = out[u];
      }
      found_count_[s] = static_cast<std::int32_t>(count);
      found_at_[s] = static_cast<std::int32_t>(at);
      found_in_[s] = t;
    }
  }
#pragma omp barrier
}

void NeighborGrid::join(std::vector<std::int32_t>& a, std::vector<std::int32_t>& b, int t, int nt) {
  // Each thread's id range, in order: its pairs' place follows from the ranges before it.
  Part& part = parts_[static_cast<std::size_t>(t)];
  const auto [i0, i1] = even_range(static_cast<std::int32_t>(item_of_.size()), t, nt);
  part.pairs = 0;
  for (std::int32_t i = i0; i < i1; ++i) part.pairs += found_count_[item_of_[i]];
#pragma omp barrier
#pragma omp single
  {
    std::int64_t total = 0;
    for (const Part& p : parts_) total += p.pairs;
    a.resize(static_cast<std::size_t>(total));
    b.resize(static_cast<std::size_t>(total));
  }
  std::int64_t at = 0;
  for (int u = 0; u < t; ++u) at += parts_[static_cast<std::size_t>(u)].pairs;
  for (std::int32_t i = i0; i < i1; ++i) {
    const std::int32_t at_item = item_of_[i];
    const std::int32_t* from =
        parts_[static_cast<std::size_t>(found_in_[at_item])].partners.data() + found_at_[at_item];
    for (std::int32_t u = 0; u < found_count_[at_item]; ++u, ++at) {
      a[static_cast<std::size_t>(at)] = i;
      b[static_cast<std::size_t>(at)] = from[u];
    }
  }
}

}  // namespace bpm2d
