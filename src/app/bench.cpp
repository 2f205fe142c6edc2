#include "app/bench.h"

#include <omp.h>

#include <chrono>
#include <cstdio>

#include "app/run.h"
#include "app/progress.h"

namespace bpm2d {

namespace {
std::uint64_t hash_positions(const World& w) {
  std::uint64_t h = 1469598103934665603ULL;
  const auto* b = reinterpret_cast<const unsigned char*>(w.p.x.data());
  for (std::size_t i = 0; i < w.p.x.size() * sizeof(Vec2); ++i) h = (h ^ b[i]) * 1099511628211ULL;
  return h;
}
}  // namespace

int run_bench(const BenchOptions& opt) {
  std::printf("bpm2d bench: uniaxial loading of the biotite specimen (paper Table 2), %lld timed steps"
              " after %d warm-up samples; %d cores available\n",
              static_cast<long long>(opt.steps), 20, omp_get_num_procs());
  std::printf("%-10s %9s %9s %8s %10s %14s %14s %10s %s\n", "Rmin(mm)", "particles", "contacts",
              "threads", "wall(s)", "ns/particle-st", "ns/contact-st", "genesis(s)", "same result");
  for (double rmin : opt.rmin_mm) {
    Scenario s = builtin_scenario("biotite_ucs");
    s.genesis.rmin = rmin * 1e-3;
    s.step.threads = 2;
    World base;
    const auto g0 = std::chrono::steady_clock::now();
    build_specimen(base, s);
    const double genesis_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - g0).count();
    std::uint64_t ref_hash = 0;
    for (int t : opt.threads) {
      World w = base;
      StepSettings st = w.step_settings();
      st.threads = t;
      w.set_step_settings(st);
      // Warm up into the loading regime (platens placed, contacts formed), then time plain steps.
      int samples = 0;
      run_platen_test(w, TestKind::Uniaxial, s.loading,
                      [&](const World&, const Sample&) { return ++samples < 20; });
      std::size_t interactions = w.contacts.size() + w.bonds.count_intact();
      const auto t0 = std::chrono::steady_clock::now();
      w.run(opt.steps);
      const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      interactions = (interactions + w.contacts.size() + w.bonds.count_intact()) / 2;
      const std::uint64_t h = hash_positions(w);
      if (t == opt.threads.front()) ref_hash = h;
      const double steps = static_cast<double>(opt.steps);
      std::printf("%-10.2f %9zu %9zu %8d %10.3f %14.1f %14.1f %10.1f %s\n", rmin, w.p.size(),
                  interactions, t, sec, 1e9 * sec / (steps * static_cast<double>(w.p.size())),
                  1e9 * sec / (steps * static_cast<double>(interactions)), genesis_s,
                  h == ref_hash ? "yes" : "NO");
      std::fflush(stdout);
    }
  }
  std::printf("contacts = entries of the contact list (pairs within the neighbour skin) + intact bonds\n");
  return 0;
}

}  // namespace bpm2d
