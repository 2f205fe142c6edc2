#include "app/bench.h"

#include <omp.h>

#include <chrono>
#include <cstdio>
#include <cstring>

#include "app/run.h"

namespace bpm2d {

namespace {

/// FNV-1a over the bytes of the state the step advances: positions, velocities, rotations, bond
/// state and the crack log's length. Two runs with equal hashes took the same path bit for bit.
struct StateHash {
  std::uint64_t h = 1469598103934665603ULL;
  void bytes(const void* data, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ULL;
  }
  template <class T>
  void array(const std::vector<T>& v) {
    bytes(v.data(), v.size() * sizeof(T));
  }
};

std::uint64_t hash_state(const World& w) {
  StateHash s;
  s.array(w.p.x);
  s.array(w.p.v);
  s.array(w.p.w);
  s.array(w.bonds.state);
  s.array(w.bonds.intact);
  const std::size_t cracks = w.cracks.size();
  s.bytes(&cracks, sizeof cracks);
  return s.h;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// One specimen: genesis once, then the same loading steps timed on each thread count.
void bench_specimen(const std::string& label, Scenario s, const BenchOptions& opt) {
  s.step.threads = 2;
  World base;
  const auto g0 = std::chrono::steady_clock::now();
  build_specimen(base, s);
  const double genesis_s = seconds_since(g0);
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
    const double sec = seconds_since(t0);
    interactions = (interactions + w.contacts.size() + w.bonds.count_intact()) / 2;
    const std::uint64_t h = hash_state(w);
    if (t == opt.threads.front()) ref_hash = h;
    const double steps = static_cast<double>(opt.steps);
    std::printf("%-28s %9zu %9zu %8d %10.3f %14.1f %14.1f %10.1f %s (%016llx)\n", label.c_str(),
                w.p.size(), interactions, t, sec, 1e9 * sec / (steps * static_cast<double>(w.p.size())),
                1e9 * sec / (steps * static_cast<double>(interactions)), genesis_s,
                h == ref_hash ? "yes" : "NO", static_cast<unsigned long long>(h));
    std::fflush(stdout);
  }
}

}  // namespace

int run_bench(const BenchOptions& opt) {
  std::printf("bpm2d bench: uniaxial loading, %lld timed steps after %d warm-up samples; %d cores"
              " available\n",
              static_cast<long long>(opt.steps), 20, omp_get_num_procs());
  std::printf("%-28s %9s %9s %8s %10s %14s %14s %10s %s\n", "specimen", "particles", "contacts",
              "threads", "wall(s)", "ns/particle-st", "ns/contact-st", "genesis(s)", "same result");
  for (const std::string& name : opt.scenarios) bench_specimen(name, resolve_scenario(name), opt);
  for (double rmin : opt.rmin_mm) {
    Scenario s = builtin_scenario("biotite_ucs");
    s.genesis.rmin = rmin * 1e-3;
    char label[64];
    std::snprintf(label, sizeof label, "biotite_ucs Rmin %.2f mm", rmin);
    bench_specimen(label, s, opt);
  }
  std::printf("contacts = entries of the contact list (pairs within the neighbour skin) + intact bonds;"
              " same result = state hash equal to the first thread count's\n");
  return 0;
}

}  // namespace bpm2d
