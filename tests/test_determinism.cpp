// Determinism across thread counts on the parallel path: the step's sweeps run in parallel even
// for these small specimens (parallel_min_particles = 0), and a loading run past the peak gives the
// same state bit for bit on 1, 2 and 3 threads, and with the thread count switching within the run
// (solver.adapt_threads). Each variant takes other laws: parallel bonds and
// contacts; clumps and joint planes with per-body density scaling; smooth joints, flat joints and
// flaws with platen friction. The same runs with the vector lanes switched off (the scalar laws
// alone: World::set_vector_kernels, pair_lanes.h, body_lanes.h) give the same state too, and so
// do the pair lanes four doubles wide where the CPU has eight (World::set_pair_lane_width), and
// the lanes writing the force slots with non-temporal stores (World::set_stream_slots_bytes).
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <vector>

#include "app/run.h"
#include "core/state_hash.h"
#include "test_scenarios.h"

namespace bpm2d {
namespace {

struct Outcome {
  std::uint64_t hash = 0;
  std::int64_t steps = 0;
  std::size_t cracks = 0;
  std::string stop;
  int probes = 0;  ///< thread-count probes the governor made
};

/// lane_width: the pair lanes' width in doubles (4 or 8, pair_lanes.h), 0 for the scalar laws alone
/// (the body sweep's lanes off too), -1 for the widest this CPU has.
Outcome run(Scenario s, int threads, bool adapt = false, int lane_width = -1, bool stream_slots = false) {
  s.solver.threads = threads;
  s.solver.adapt_threads = adapt;       // off: exactly `threads` on every step
  s.solver.parallel_min_particles = 0;  // the parallel path, whatever the size
  World w;
  w.set_vector_kernels(lane_width != 0);
  if (lane_width > 0) w.set_pair_lane_width(lane_width);
  if (stream_slots) w.set_stream_slots_bytes(0);  // the lanes' slots past the caches, whatever the size
  build_specimen(w, s);
  const PlatenTestResult r = run_platen_test(w, s.test, SampleObserver{});
  Fnv1a h;
  const std::uint64_t state = state_hash(w);
  h.bytes(&state, sizeof state);
  for (const Sample& smp : r.series) h.bytes(&smp.axial_stress, sizeof smp.axial_stress);
  return {h.h, r.steps, w.cracks.size(), r.stop_reason, w.governor().probes()};
}

void expect_same_on_1_2_3_threads(const Scenario& s) {
  const Outcome one = run(s, 1);
  ASSERT_EQ(one.stop, "post-peak") << "the run should pass its peak";
  ASSERT_GT(one.cracks, 10u);
  for (int t : {2, 3}) {
    const Outcome o = run(s, t);
    EXPECT_EQ(o.steps, one.steps) << t << " threads";
    EXPECT_EQ(o.cracks, one.cracks) << t << " threads";
    EXPECT_EQ(o.hash, one.hash) << t << " threads";
  }
  // Adaptive: the governor's probes switch between 1 and 2 threads within the run.
  const Outcome a = run(s, 2, true);
  EXPECT_GT(a.probes, 0);
  EXPECT_EQ(a.hash, one.hash) << "adaptive threads";
  // The scalar laws alone, and the pair lanes at four doubles where the runs above took eight.
  if (parallel_bonds_x4() == nullptr) std::printf("note: no AVX2 here, every run took the scalar laws\n");
  const Outcome scalar = run(s, 2, false, 0);
  EXPECT_EQ(scalar.hash, one.hash) << "scalar laws only";
  if (pair_lane_width() == 8) {
    const Outcome four = run(s, 2, false, 4);
    EXPECT_EQ(four.hash, one.hash) << "pair lanes four doubles wide";
  } else {
    std::printf("note: no AVX-512 here, the pair lanes took four doubles in every run\n");
  }
  const Outcome streamed = run(s, 2, false, -1, true);
  EXPECT_EQ(streamed.hash, one.hash) << "slots written with non-temporal stores";
}

TEST(Determinism, BondsAndContactsOn123Threads) {
  expect_same_on_1_2_3_threads(builtin_scenario("small_ucs"));
}

TEST(Determinism, SofteningBondsOn123Threads) {
  // Softening bonds take the scalar law inside the lanes' groups.
  Scenario s = builtin_scenario("small_ucs");
  s.material.pb_softening = 2.0;
  expect_same_on_1_2_3_threads(s);
}

TEST(Determinism, ClumpsJointPlanesAndBodyScalingOn123Threads) {
  Scenario s = test::small_danba();
  s.solver.body_scaling = true;
  expect_same_on_1_2_3_threads(s);
}

TEST(Determinism, SmoothAndFlatJointsFlawsAndPlatenFrictionOn123Threads) {
  // With body scaling, as the calibrated files run (this combination blew up under it while the
  // smooth joint took the centres' translation and gained energy).
  expect_same_on_1_2_3_threads(test::small_danba_every_law());
}

}  // namespace
}  // namespace bpm2d
