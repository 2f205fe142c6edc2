// A World's bytes (core/checkpoint.h) and a platen test's (lab/platen_test.h): restored, with the
// rules from the scenario, they go on bit for bit as the World and test that wrote them, on any
// thread count; bytes that cannot be a World's are refused and change nothing. The checkpoint
// file (app/checkpoint_file.h) reads back what it wrote and names what is wrong with a damaged,
// truncated or foreign file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "app/checkpoint_file.h"
#include "app/run.h"
#include "core/checkpoint.h"
#include "core/state_hash.h"
#include "lab/platen_test.h"
#include "test_scenarios.h"

namespace bpm2d {
namespace {

/// Every law at once on a 10 x 20 mm cut of the calibrated DanBa model, on one thread on the
/// parallel path.
Scenario every_law() {
  Scenario s = test::small_danba_every_law();
  s.solver.threads = 1;
  s.solver.adapt_threads = false;
  s.solver.parallel_min_particles = 0;
  return s;
}

/// The specimen part way into a uniaxial test: the platen test stopped after `samples` samples,
/// its platens still moving.
World loaded_part_way(const Scenario& s, int samples) {
  World w;
  build_specimen(w, s);
  int seen = 0;
  run_platen_test(w, s.test, [&](const World&, const Sample&, PlatenControl& c) {
    if (++seen >= samples) c.stop = true;
  });
  return w;
}

World restored(const Scenario& s, const std::string& bytes, int threads) {
  World w;
  w.rules = pair_rules(s);
  deserialize_world(bytes, w);
  w.set_threads(threads, false);
  return w;
}

TEST(Checkpoint, ARestoredWorldGoesOnBitForBitOnOneAndTwoThreads) {
  const Scenario s = every_law();
  World original = loaded_part_way(s, 40);
  ASSERT_GT(original.smooth_joints.size(), 0u);
  ASSERT_GT(original.flat_joints.size(), 0u);
  ASSERT_GT(original.clumps.size(), 0u);
  const std::string bytes = serialize_world(original);
  const std::size_t cracks_then = original.cracks.size();
  const std::int64_t step_then = original.step_count();

  World one = restored(s, bytes, 1);
  EXPECT_EQ(state_hash(one), state_hash(original));
  EXPECT_EQ(serialize_world(one), bytes) << "the round trip keeps every byte";
  World two = restored(s, bytes, 2);

  // On into the peak: bonds break, contacts form, the neighbour list is rebuilt. Every byte
  // agrees at every 500th step, not only the physics: a field the step reads but the bytes
  // left out (the displacement since the neighbour build, say) moves the next rebuild, which
  // shows in the build positions even where it has not changed a force yet.
  const int more = 30000;
  int differ = 0;
  for (int done = 0; done < more; done += 500) {
    original.run(500);
    one.run(500);
    two.run(500);
    if (serialize_world(one) != serialize_world(original)) ++differ;
  }
  EXPECT_EQ(differ, 0) << "of " << more / 500 << " comparisons";
  ASSERT_GT(original.cracks.size(), cracks_then + 20) << "the continuation should break bonds";
  EXPECT_EQ(one.step_count(), step_then + more);
  EXPECT_EQ(state_hash(one), state_hash(original));
  EXPECT_EQ(state_hash(two), state_hash(original));
  EXPECT_EQ(serialize_world(one), serialize_world(original));
  EXPECT_EQ(one.walls[1].force, original.walls[1].force);
}

TEST(Checkpoint, AJawKeepsItsRadiusAndBytesWithoutTheTrailerHaveFlatWalls) {
  World w;
  w.add_material(MaterialSettings{});
  w.add_particle(Vec2(0, 0), 0.5e-3, 0);
  Wall jaw{Vec2(0, -0.5e-3), Vec2(0, 1), Vec2(0, 0), 1e9};
  jaw.radius = 0.03;
  w.add_wall(jaw);
  w.add_wall({Vec2(0, 0.5e-3), Vec2(0, -1), Vec2(0, 0), 1e9});
  w.set_dt(1e-9);
  w.step();  // the step's own arrays sized, as in any checkpoint
  const std::string bytes = serialize_world(w);
  World back;
  back.add_material(MaterialSettings{});
  deserialize_world(bytes, back);
  ASSERT_EQ(back.walls.size(), 2u);
  EXPECT_EQ(back.walls[0].radius, 0.03);
  EXPECT_EQ(back.walls[1].radius, 0.0);
  EXPECT_EQ(serialize_world(back), bytes);
  // The trailer is the walls' radii (a count and two doubles): without it, flat walls.
  const std::string older = bytes.substr(0, bytes.size() - 8 - 2 * 8);
  World flat;
  flat.add_material(MaterialSettings{});
  deserialize_world(older, flat);
  EXPECT_EQ(flat.walls[0].radius, 0.0);
  // A negative radius, or a count that is not the walls', is refused.
  std::string bad = bytes;
  const double minus = -1.0;
  std::memcpy(bad.data() + bad.size() - 16, &minus, sizeof minus);
  World refused;
  refused.add_material(MaterialSettings{});
  EXPECT_THROW(deserialize_world(bad, refused), CheckpointError);
  EXPECT_THROW(deserialize_world(bytes.substr(0, bytes.size() - 8), refused), CheckpointError);
}

TEST(Checkpoint, BytesThatCannotBeAWorldsAreRefusedAndChangeNothing) {
  Scenario s = builtin_scenario("small_ucs");
  s.solver.threads = 1;
  World w = loaded_part_way(s, 5);
  const std::string bytes = serialize_world(w);
  World target = restored(s, bytes, 1);
  const std::uint64_t before = state_hash(target);
  for (std::size_t cut : {std::size_t{0}, std::size_t{7}, bytes.size() / 2, bytes.size() - 1})
    EXPECT_THROW(deserialize_world(std::string_view(bytes).substr(0, cut), target), CheckpointError) << cut;
  EXPECT_THROW(deserialize_world(bytes + "x", target), CheckpointError);
  std::string huge = bytes;
  const std::uint64_t count = 1ULL << 60;  // the first array's count: far more than the bytes hold
  huge.replace(0, sizeof count, reinterpret_cast<const char*>(&count), sizeof count);
  EXPECT_THROW(deserialize_world(huge, target), CheckpointError);
  // Bytes of the right length whose indices point outside the arrays (a corrupt file that
  // passed its checksum, or another build's layout).
  World corrupt = loaded_part_way(s, 5);
  ASSERT_GT(corrupt.bonds.size(), 0u);
  corrupt.bonds.b[0] = static_cast<std::int32_t>(corrupt.p.size()) + 10;
  EXPECT_THROW(deserialize_world(serialize_world(corrupt), target), CheckpointError);
  EXPECT_EQ(state_hash(target), before) << "a refused load leaves the World as it was";
}

bool same_samples(const std::vector<Sample>& a, const std::vector<Sample>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].step != b[i].step || a[i].time != b[i].time || a[i].axial_strain != b[i].axial_strain ||
        a[i].lateral_strain != b[i].lateral_strain || a[i].axial_stress != b[i].axial_stress ||
        a[i].platen_force != b[i].platen_force || a[i].cracks_tension != b[i].cracks_tension ||
        a[i].cracks_shear != b[i].cracks_shear)
      return false;
  return true;
}

TEST(Checkpoint, APlatenTestResumedFromItsBytesEndsAsTheUninterruptedOne) {
  const Scenario s = every_law();
  World specimen;
  build_specimen(specimen, s);
  World whole = specimen;
  PlatenTestState st = begin_platen_test(whole, s.test);
  while (advance_platen_test(whole, st, s.test, ControlObserver{})) {
  }
  const PlatenTestResult full = finish_platen_test(whole, st);
  ASSERT_EQ(full.stop_reason, "post-peak");
  const std::size_t n = full.series.size(), peak = full.metrics.peak_index;
  ASSERT_GT(n, peak + 4);
  // Stopped after the first sample, a third of the way to the peak, and half way down from it.
  for (const std::size_t k : {std::size_t{1}, peak / 3, peak + (n - peak) / 2}) {
    World w = specimen;
    PlatenTestState part = begin_platen_test(w, s.test);
    for (std::size_t i = 0; i < k; ++i) ASSERT_TRUE(advance_platen_test(w, part, s.test, ControlObserver{}));
    const std::string world_bytes = serialize_world(w), test_bytes = serialize_platen_test(part);

    World resumed;
    resumed.rules = pair_rules(s);
    deserialize_world(world_bytes, resumed);
    resumed.set_threads(2, false);  // any thread count: the results do not depend on it
    PlatenTestState st2 = deserialize_platen_test(test_bytes);
    EXPECT_EQ(serialize_platen_test(st2), test_bytes) << "the round trip keeps every byte";
    while (advance_platen_test(resumed, st2, s.test, ControlObserver{})) {
    }
    const PlatenTestResult r = finish_platen_test(resumed, st2);
    EXPECT_EQ(r.stop_reason, full.stop_reason) << "stopped after sample " << k;
    EXPECT_TRUE(same_samples(r.series, full.series)) << "stopped after sample " << k;
    EXPECT_EQ(r.steps, full.steps);
    EXPECT_EQ(r.dt_over_critical_max, full.dt_over_critical_max);
    EXPECT_EQ(r.metrics.peak_stress, full.metrics.peak_stress);
    EXPECT_EQ(r.metrics.youngs_modulus, full.metrics.youngs_modulus);
    EXPECT_EQ(r.metrics.crack_damage, full.metrics.crack_damage);
    EXPECT_EQ(state_hash(resumed), state_hash(whole)) << "positions, bonds, contacts, the crack log";
  }
  EXPECT_THROW(deserialize_platen_test("\x01\x00\x00\x00"), CheckpointError);
}

std::string slurp_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void write_bytes(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary) << bytes;
}

/// The message of the CheckpointError that reading `p` throws ("" if none).
std::string refusal(const std::filesystem::path& p) {
  try {
    read_checkpoint_file(p);
  } catch (const CheckpointError& e) {
    return e.what();
  }
  return "";
}

TEST(CheckpointFile, ReadsBackWhatItWroteAndRefusesADamagedOrForeignFile) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("bpm2d_ckpt_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  CheckpointContents c;
  c.build_id = "0123456789abcdef";
  c.scenario = "seed = 3\n";
  c.world = std::string("\0\1\2 world", 10);
  c.test = "test bytes";
  c.run = "{\"genesis_seconds\": 1.5}";
  const fs::path file = dir / "checkpoint.bpm2d";
  write_checkpoint_file(file, c);
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) entries += e.is_regular_file() ? 1 : 0;
  EXPECT_EQ(entries, 1u) << "no temporary file left beside it";
  const CheckpointContents back = read_checkpoint_file(file);
  EXPECT_EQ(back.build_id, c.build_id);
  EXPECT_EQ(back.scenario, c.scenario);
  EXPECT_EQ(back.world, c.world);
  EXPECT_EQ(back.test, c.test);
  EXPECT_EQ(back.run, c.run);

  const std::string good = slurp_bytes(file);
  const fs::path bad = dir / "bad.bpm2d";
  write_bytes(bad, good.substr(0, good.size() - 1));
  EXPECT_NE(refusal(bad).find("cut short or grown"), std::string::npos) << refusal(bad);
  std::string flipped = good;
  flipped[flipped.size() - 3] ^= 0x20;
  write_bytes(bad, flipped);
  EXPECT_NE(refusal(bad).find("checksum does not match: the file is damaged"), std::string::npos)
      << refusal(bad);
  std::string version = good;
  version[8] = 9;  // the file version follows the 8-byte magic
  write_bytes(bad, version);
  EXPECT_NE(refusal(bad).find("file version 9"), std::string::npos) << refusal(bad);
  write_bytes(bad, "seed = 3\n");
  EXPECT_NE(refusal(bad).find("'" + bad.string() + "': it is not a bpm2d checkpoint"), std::string::npos)
      << refusal(bad);
  write_bytes(bad, "");
  EXPECT_NE(refusal(bad).find("end early"), std::string::npos) << refusal(bad);
  EXPECT_NE(refusal(dir / "missing.bpm2d").find("cannot open checkpoint"), std::string::npos);
  fs::remove_all(dir);
}

TEST(Checkpoint, BytesTheFuzzerFoundAreRefused) {
  // Each crashed the step (tests/fuzz/run.sh, fuzz_checkpoint: a bond adjacency naming a bond
  // that does not exist, a slot one past the last, a clump with no member, a particle whose
  // material the rules lack, read with no rules, a largest radius of zero that skipped the
  // neighbour rebuild and left unchecked slots to the step, a bonded pair's old slot out of range
  // that the rebuild carries the force over from) until the consistency check refused it.
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(BPM2D_SOURCE_DIR) / "tests/fuzz/regressions/checkpoint";
  // With the rules: refused (the adjacency, the slot, the clump, the radius), or, for the last, whole and
  // stepping.
  const std::pair<const char*, bool> cases[] = {
      {"crash-05b095acb56d81cdb9add1783a71ee6f96144f95.bin", true},
      {"crash-b4ad5b84b054db661c8644189710e65f116f971c.bin", true},
      {"crash-ad669b9ac0fe21e2865e7eb89682f6f96db2aac8.bin", true},
      {"crash-14f447ed919b7c60bf1f531842efbe8998b1c67e.bin", true},
      {"crash-a59132a0349e12a4f0d661ca3f45342c4bd016d5.bin", true},
      {"crash-8c8238885dc848a9c6b324e483be3f544edc5855.bin", false}};
  for (const auto& [name, refused] : cases) {
    const std::string bytes = slurp_bytes(dir / name);
    ASSERT_FALSE(bytes.empty()) << name;
    World none;
    EXPECT_THROW(deserialize_world(bytes, none), CheckpointError) << name << " (no rules)";
    World w;
    w.add_material(MaterialSettings{});
    if (refused) {
      EXPECT_THROW(deserialize_world(bytes, w), CheckpointError) << name;
    } else {
      deserialize_world(bytes, w);
      w.set_threads(1, false);
      EXPECT_NO_THROW(w.run(2)) << name;
    }
  }
}

}  // namespace
}  // namespace bpm2d
