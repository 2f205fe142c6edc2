// The assembly left the range where its laws hold (a time step above the stability limit, a
// stiffness or mass inconsistent with the others): a state that is no longer finite, a particle
// that moved more than half the smallest radius in one step, or particles spread so far that the
// neighbour grid would exhaust memory. Thrown by World::step (with its guard on) and the grid.
#pragma once

#include <stdexcept>

namespace bpm2d {

class AssemblyBlewUp : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace bpm2d
