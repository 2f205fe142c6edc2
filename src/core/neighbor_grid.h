// Cell-grid neighbour search: all pairs (i < j) whose surfaces are closer than `skin`.
#pragma once

#include <cstdint>
#include <vector>

#include "core/vec2.h"

namespace bpm2d {

class NeighborGrid {
 public:
  /// Fills a, b with every pair i < j with |xi - xj| < ri + rj + skin, sorted by (i, j).
  /// Storage is kept between calls, so rebuilding allocates only when the assembly grows. With
  /// threads > 1 every pass runs in that many contiguous ranges at once: the same lists, bit for
  /// bit, for any thread count.
  void find_pairs(const std::vector<Vec2>& x, const std::vector<double>& r, double rmax, double skin,
                  std::vector<std::int32_t>& a, std::vector<std::int32_t>& b, int threads = 1);

  /// With false, the distance tests run one candidate at a time even where the CPU has AVX2 (the
  /// same pairs: tests compare the two).
  void set_vector_search(bool on) { vector_search_ = on; }

 private:
  /// The passes of one search, run by thread t of nt (in a parallel region, or alone).
  void bin(const std::vector<Vec2>& x, const std::vector<double>& r, int t, int nt);
  void search(double skin, int t, int nt);
  void join(std::vector<std::int32_t>& a, std::vector<std::int32_t>& b, int t, int nt);

  /// The particles as the search reads them, copied in cell order so each row of the 3 x 3 block
  /// is one contiguous run of each array (no load waits on an index); three spare entries at the
  /// end let a row be read four at a time.
  std::vector<double> item_x_, item_y_, item_r_;
  std::vector<std::int32_t> item_id_;
  /// One thread's part of the passes: a cache line of its own, so two threads appending to
  /// their parts never write the same line (side by side, two threads searched slower than one).
  struct alignas(64) Part {
    std::vector<std::int32_t> partners;  ///< each searched particle's partners, in search order
    std::vector<std::int32_t> found;     ///< one particle's candidates (the search pass)
    std::vector<std::int32_t> count;     ///< its particles per cell (the binning pass)
    std::int64_t pairs = 0;              ///< pairs of its id range (the joining pass)
  };
  bool vector_search_ = true;
  double xmin_ = 0.0, ymin_ = 0.0, cell_ = 0.0;
  std::int32_t nx_ = 0, ny_ = 0;
  std::vector<std::int32_t> cell_start_, cell_of_;
  std::vector<std::int32_t> item_of_;  ///< particle i's place in the cell-ordered arrays
  /// The partners of the particle at place s: found_count_[s] of them at found_at_[s] in
  /// parts_[found_in_[s]] (by place, so each thread writes a contiguous run of these).
  std::vector<std::int32_t> found_count_, found_at_, found_in_;
  std::vector<Part> parts_;
};

}  // namespace bpm2d
