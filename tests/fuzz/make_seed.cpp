// Writes the seed for fuzz_checkpoint: a small World (a 3 x 3 bonded block of disks, two of them
// one clump, a wall under it) after a few steps, as serialize_world gives its bytes.
// Usage: fuzz_seed_world OUT.bin
#include <cstdio>
#include <string>

#include "core/checkpoint.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_seed_world OUT.bin\n");
    return 2;
  }
  using namespace bpm2d;
  World w;
  MaterialSettings m;
  w.add_material(m);
  const double r = 0.5e-3;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) w.add_particle(Vec2(2 * r * i, 2 * r * j), r, 0);
  w.install_bonds(0.01, 1);
  w.p.clump[0] = w.p.clump[1] = 0;
  w.build_clumps();
  Wall floor;
  floor.point = Vec2(0.0, -r);
  floor.kn = 1e9;
  w.add_wall(floor);
  w.p.v[8] = Vec2(1e-3, 0.0);
  w.run(5);
  const std::string bytes = serialize_world(w);
  FILE* f = std::fopen(argv[1], "wb");
  if (f == nullptr || std::fwrite(bytes.data(), 1, bytes.size(), f) != bytes.size()) return 1;
  std::fclose(f);
  return 0;
}
