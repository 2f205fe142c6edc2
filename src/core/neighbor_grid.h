// Cell-grid neighbour search: all pairs (i < j) whose surfaces are closer than `skin`.
#pragma once

#include <cstdint>
#include <vector>

#include "core/vec2.h"

namespace bpm2d {

class NeighborGrid {
 public:
  /// Fills a, b with every pair i < j with |xi - xj| < ri + rj + skin, sorted by (i, j).
  /// Storage is kept between calls, so rebuilding allocates only when the assembly grows.
  void find_pairs(const std::vector<Vec2>& x, const std::vector<double>& r, double rmax,
                  double skin, std::vector<std::int32_t>& a, std::vector<std::int32_t>& b);

 private:
  std::vector<std::int32_t> cell_start_, cell_items_, cell_of_;
  std::vector<std::int32_t> scratch_;
};

}  // namespace bpm2d
