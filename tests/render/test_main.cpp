// Shared main of the render test executables: Mesa settings must be in the environment before
// the first OSMesa context exists, i.e. before any test runs.
#include <gtest/gtest.h>

#include "golden.h"

int main(int argc, char** argv) {
  bpm2d::testing::set_mesa_env();
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
