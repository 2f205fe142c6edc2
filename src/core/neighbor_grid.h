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
  /// threads > 1 the particles are searched in that many contiguous ranges at once and the
  /// ranges' pairs joined in order: the same lists, bit for bit, for any thread count.
  void find_pairs(const std::vector<Vec2>& x, const std::vector<double>& r, double rmax, double skin,
                  std::vector<std::int32_t>& a, std::vector<std::int32_t>& b, int threads = 1);

 private:
  /// A particle as the search reads it, copied in cell order so each row of the 3 x 3 block is
  /// one contiguous run of memory (no load waits on an index).
  struct Item {
    double x, y, r;
    std::int32_t id;
  };
  std::vector<std::int32_t> cell_start_, cell_of_;
  std::vector<Item> cell_items_;
  std::vector<std::int32_t> scratch_;
  /// One range's pairs, when threaded: a cache line of its own, so two threads appending to
  /// their ranges never write the same line (side by side, two threads searched slower than one).
  struct alignas(64) Part {
    std::vector<std::int32_t> a, b;
  };
  std::vector<Part> parts_;
};

}  // namespace bpm2d
