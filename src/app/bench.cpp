#include "app/bench.h"

#include <malloc.h>
#include <omp.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <utility>

#include "app/run.h"
#include "core/pair_lanes.h"
#include "core/state_hash.h"
#include "lab/specimen_block.h"

namespace bpm2d {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Counted traffic and work per particle-step of one specimen, and its measured ns per thread count.
struct Limit {
  double bytes = 0.0, flops = 0.0;
  double particles = 0.0;
  std::map<int, double> ns;
};
std::vector<std::pair<std::string, Limit>> limits_;

/// A competing busy process (the equivalent of `yes > /dev/null`): a forked child that only spins
/// until it is killed. Returns its pid.
pid_t start_busy_process() {
  const pid_t pid = fork();
  if (pid == 0) {
    volatile std::uint64_t x = 0;
    for (;;) x = x + 1;
  }
  return pid;
}

void stop_process(pid_t pid) {
  if (pid <= 0) return;
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
}

/// The least memory traffic of one step, counted from the arrays the step reads or writes once
/// each: per interaction its pair, law, state and its two gather slots with their indices (each
/// bond law with its own sizes; the slots are the pair's only record of its force, so no result
/// array besides them); per particle its hot state, properties and slots' offsets. Particle data
/// read through the pairs is assumed cached.
double bytes_per_step(const World& w) {
  const double nb = static_cast<double>(w.bonds.size());
  const double nc = static_cast<double>(w.contacts.size());
  const double np = static_cast<double>(w.p.size());
  const double slot = sizeof(ForceSlot);  // (f, m) and its padding: one aligned 32-byte store
  // Every interaction, whatever its law: its two ends, and its two slots with their indices.
  const double pair = 2 * sizeof(std::int32_t) + 2 * (sizeof(std::int32_t) + slot);
  const double per_bond = pair + sizeof(ParallelBond) + sizeof(ParallelBondState) + sizeof(LinearContact) +
                          2 * sizeof(double) + 3 * sizeof(std::uint8_t);
  const double per_contact = pair + sizeof(LinearContact) + 2 * sizeof(double);
  // read x, v, w, r, mass, inertia, two scales, x_build, fixed, clump, slot offset, wall mask;
  // write x, v, w, rot, f, moment (read-modify-write counted twice)
  const double per_particle = 4 * sizeof(Vec2) + 7 * sizeof(double) + 2 * sizeof(std::int32_t) +
                              2 * sizeof(std::uint8_t) + 2 * (2 * sizeof(Vec2) + 3 * sizeof(double));
  const double per_smooth = pair + sizeof(ParallelBond) + sizeof(LinearContact) + sizeof(ParallelBondState) +
                            sizeof(double) + 3 * sizeof(std::uint8_t);
  const double per_flat = pair + sizeof(FlatJoint) + sizeof(FlatJointState) + sizeof(FlatJointBreaks) +
                          sizeof(ParallelBondState) + sizeof(double) + sizeof(std::uint8_t);
  return nb * per_bond + static_cast<double>(w.smooth_joints.size()) * per_smooth +
         static_cast<double>(w.flat_joints.size()) * per_flat + nc * per_contact + np * per_particle;
}

/// Floating-point operations of one step counted from the laws' formulas (sqrt and division as
/// one each): pair kinematics 30, linear contact 15, parallel bond 30, gather 3 per slot, particle
/// integration 25; contacts in the list that do not touch cost their 6-flop distance test.
double flops_per_step(const World& w) {
  std::size_t touching = 0;
  for (std::size_t k = 0; k < w.contacts.size(); ++k) touching += w.contacts.fn[k] > 0.0 ? 1 : 0;
  const double nb = static_cast<double>(w.bonds.count_intact());
  const double nbb = static_cast<double>(w.bonds.size()) - nb;
  const double nt = static_cast<double>(touching);
  const double nn = static_cast<double>(w.contacts.size()) - nt;
  const double np = static_cast<double>(w.p.size());
  const double slots = 2.0 * static_cast<double>(w.bonds.size() + w.contacts.size());
  return nb * (30 + 15 + 30) + nbb * (30 + 15) + nt * (6 + 30 + 15) + nn * 6 + 3 * slots + 25 * np;
}

/// Measured read bandwidth (GB/s): a sum over `bytes` of memory, repeated to about 256 MiB of
/// reads, best of three. 256 MiB measures main memory; the size of a step's data measures the
/// cache level that holds it.
double measure_bandwidth(int threads, std::size_t bytes) {
  const std::size_t n = std::max<std::size_t>(bytes / sizeof(double), 1024) / 8 * 8;
  const std::size_t reps = std::max<std::size_t>((std::size_t(256) << 20) / (n * sizeof(double)), 1);
  std::vector<double> a(n, 1.0);
  double best = 0.0;
  for (int trial = 0; trial < 3; ++trial) {
    double sum = 0.0;
    const auto t0 = std::chrono::steady_clock::now();
    for (std::size_t r = 0; r < reps; ++r) {
      // Eight independent sums so the loop waits on memory, not on the adder's latency.
#pragma omp parallel for num_threads(threads) reduction(+ : sum) schedule(static)
      for (std::size_t i = 0; i < n; i += 8) {
        double part[8];
        for (int j = 0; j < 8; ++j) part[j] = a[i + j];
        sum += ((part[0] + part[1]) + (part[2] + part[3])) + ((part[4] + part[5]) + (part[6] + part[7]));
      }
    }
    const double sec = seconds_since(t0);
    if (sum != static_cast<double>(n) * static_cast<double>(reps)) return 0.0;
    best = std::max(best, static_cast<double>(reps * n * sizeof(double)) / sec * 1e-9);
  }
  return best;
}

/// Measured double-precision rate (GFLOP/s): independent multiply-add chains, as the compiler
/// issues them here (no fused multiply-add: the build forbids contraction).
double measure_flops(int threads) {
  const std::int64_t iters = 25'000'000;
  double best = 0.0;
  for (int rep = 0; rep < 3; ++rep) {
    double total = 0.0;
    const auto t0 = std::chrono::steady_clock::now();
#pragma omp parallel num_threads(threads) reduction(+ : total)
    {
      double x[16] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16};
      const double m = 0.999999, c = 1e-7;
      for (std::int64_t i = 0; i < iters; ++i)
        for (double& v : x) v = v * m + c;
      for (double v : x) total += v;
    }
    const double sec = seconds_since(t0);
    if (!std::isfinite(total)) return 0.0;
    best = std::max(best, 32.0 * static_cast<double>(iters) * threads / sec * 1e-9);
  }
  return best;
}

/// Resident memory of this process (bytes), from /proc/self/statm.
double resident_bytes() {
  long pages = 0, resident = 0;
  if (FILE* f = std::fopen("/proc/self/statm", "r")) {
    if (std::fscanf(f, "%ld %ld", &pages, &resident) != 2) resident = 0;
    std::fclose(f);
  }
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE));
}

/// Bytes the allocator holds for the program (in use in every arena, and the huge-page blocks
/// mapped apart, with their rounding): unlike resident memory it does not hide a block that reuses
/// pages an earlier one freed.
double heap_bytes() {
  const struct mallinfo2 m = mallinfo2();
  return static_cast<double>(m.uordblks) + static_cast<double>(m.hblkhd);
}

/// Time per particle-step and memory per particle from about 1,000 to 1,000,000 particles: blocks
/// of the small biotite specimen, loaded by platens, on the largest thread count asked for.
void bench_scaling(const BenchOptions& opt) {
  Scenario s = builtin_scenario("small_ucs");
  World base;
  build_specimen(base, s);
  const int threads = opt.threads.back();
  std::printf("\nScaling: blocks of %zu-particle small_ucs tiles (no bonds across the seams), %d threads\n",
              base.p.size(), threads);
  // Main memory's read bandwidth on these threads: the floor a block whose data does not fit in
  // the caches cannot go below (its counted traffic read once, as in the limit table).
  const double dram = measure_bandwidth(threads, std::size_t(256) << 20);
  std::printf("%9s %7s %9s %8s %14s %10s %10s %8s %9s\n", "particles", "tiles", "steps", "wall(s)",
              "ns/particle-st", "B/p held", "B/p rss", "B/p-st", "x dram");
  // nx x ny tiles of 10 x 20 mm: nearly square blocks of about 1e3, 1e4, 1e5 and 1e6 particles.
  const std::pair<int, int> blocks[] = {{2, 1}, {7, 3}, {21, 10}, {65, 33}};
  for (const auto& [nx, ny] : blocks) {
    const double rss0 = resident_bytes(), heap0 = heap_bytes();
    World w = tiled(base, nx, ny);
    SolverSettings st = w.step_settings();
    st.threads = threads;
    st.adapt_threads = false;
    w.set_step_settings(st);
    TestSettings loading = s.test;
    loading.kind = TestKind::Uniaxial;
    loading.record_every = 20;
    int samples = 0;
    run_platen_test(w, loading, [&](const World&, const Sample&) { return ++samples < 2; });
    const double np = static_cast<double>(w.p.size());
    const auto steps =
        static_cast<std::int64_t>(std::clamp(2.0e7 / np, 20.0, static_cast<double>(opt.steps)));
    const auto t0 = std::chrono::steady_clock::now();
    w.run(steps);
    const double sec = seconds_since(t0);
    const double held = (heap_bytes() - heap0) / np, rss = (resident_bytes() - rss0) / np;
    const double ns = 1e9 * sec / (static_cast<double>(steps) * np), traffic = bytes_per_step(w) / np;
    std::printf("%9zu %7d %9lld %8.3f %14.1f %10.0f %10.0f %8.0f %9.2f\n", w.p.size(), nx * ny,
                static_cast<long long>(steps), sec, ns, held, rss, traffic,
                dram > 0.0 ? ns / (traffic / dram) : 0.0);
    std::fflush(stdout);
  }
  std::printf(
      "B/p held = growth of the allocator's bytes in use over the block's construction and its first"
      " steps (the block alive); B/p rss = growth of resident memory over the same (lower where the"
      " block reuses pages an earlier block freed);"
      " B/p-st = traffic per particle-step counted from the code; x dram = measured / the time that"
      " traffic takes at main memory's read bandwidth (%.1f GB/s here): a block whose data is in the"
      " caches may run below 1, one in main memory cannot\n",
      dram);
}

/// One specimen: genesis once, then the same loading steps timed on each thread count.
void bench_specimen(const std::string& label, Scenario s, const BenchOptions& opt) {
  s.solver.threads = 2;
  World base;
  const auto g0 = std::chrono::steady_clock::now();
  build_specimen(base, s);
  const double genesis_s = seconds_since(g0);
  std::uint64_t ref_hash = 0;
  struct Case {
    int threads;
    bool loaded;
    bool adapt;         ///< SolverSettings::adapt_threads: up to `threads`, one when that is faster
    bool lanes = true;  ///< World::set_vector_kernels: the pair sweeps' AVX2 lanes where the CPU has them
  };
  std::vector<Case> cases;
  const int most = *std::max_element(opt.threads.begin(), opt.threads.end());
  for (int t : opt.threads) cases.push_back({t, false, false});
  if (most > 1) cases.push_back({most, false, true});
  // The scalar laws alone, on each thread count: what the lanes save, in the same sitting.
  if (parallel_bonds_x4() != nullptr)
    for (int t : opt.threads) cases.push_back({t, false, false, false});
  if (opt.under_load) {
    for (int t : opt.threads) cases.push_back({t, true, false});
    if (most > 1) cases.push_back({most, true, true});
  }
  for (const Case& c : cases) {
    const int t = c.threads;
    World w = base;
    w.set_vector_kernels(c.lanes);
    SolverSettings st = w.step_settings();
    st.threads = t;
    st.adapt_threads = c.adapt;
    w.set_step_settings(st);
    // The competing process runs from the warm-up on, as it would beside a whole run.
    const pid_t busy = c.loaded ? start_busy_process() : 0;
    // Warm up into the loading regime (platens placed, contacts formed), then time plain steps.
    int samples = 0;
    TestSettings uniaxial = s.test;
    uniaxial.kind = TestKind::Uniaxial;
    run_platen_test(w, uniaxial, [&](const World&, const Sample&) { return ++samples < 20; });
    std::size_t interactions = w.contacts.size() + w.intact_bond_count();
    const auto t0 = std::chrono::steady_clock::now();
    w.run(opt.steps);
    const double sec = seconds_since(t0);
    stop_process(busy);
    interactions = (interactions + w.contacts.size() + w.intact_bond_count()) / 2;
    const std::uint64_t h = state_hash(w);
    if (&c == &cases.front()) ref_hash = h;
    const double steps = static_cast<double>(opt.steps);
    const double ns = 1e9 * sec / (steps * static_cast<double>(w.p.size()));
    std::string tag = c.adapt ? "a" : "";
    if (!c.lanes) tag += "s";
    if (c.loaded) tag += "+L";
    std::printf("%-28s %9zu %9zu %4d%-4s %10.3f %14.1f %14.1f %10.1f %s\n", label.c_str(), w.p.size(),
                interactions, t, tag.c_str(), sec, ns,
                1e9 * sec / (steps * static_cast<double>(interactions)), genesis_s,
                h == ref_hash ? "yes" : "NO");
    if (opt.limits && !c.loaded && !c.adapt && c.lanes) {
      const double np = static_cast<double>(w.p.size());
      if (limits_.empty() || limits_.back().first != label) limits_.push_back({label, Limit{}});
      Limit& l = limits_.back().second;
      l.bytes = bytes_per_step(w) / np;
      l.flops = flops_per_step(w) / np;
      l.particles = np;
      l.ns[t] = ns;
    }
    std::fflush(stdout);
  }
}

}  // namespace

int run_bench(const BenchOptions& opt) {
  std::printf(
      "bpm2d bench: uniaxial loading, %lld timed steps after %d warm-up samples; %d cores"
      " available; pair lanes %d doubles wide\n",
      static_cast<long long>(opt.steps), 20, omp_get_num_procs(), pair_lane_width());
  limits_.clear();
  std::printf("%-28s %9s %9s %8s %10s %14s %14s %10s %s\n", "specimen", "particles", "contacts", "threads",
              "wall(s)", "ns/particle-st", "ns/contact-st", "genesis(s)", "same result");
  for (const std::string& name : opt.scenarios) bench_specimen(name, resolve_scenario(name), opt);
  for (double rmin : opt.rmin_mm) {
    Scenario s = builtin_scenario("biotite_ucs");
    s.specimen.rmin = rmin * 1e-3;
    char label[64];
    std::snprintf(label, sizeof label, "biotite_ucs@Rmin=%.2fmm", rmin);
    bench_specimen(label, s, opt);
  }
  std::printf(
      "contacts = entries of the contact list (pairs within the neighbour skin) + intact bonds;"
      " a = adaptive (solver.adapt_threads: up to that many threads, one where it times faster);"
      " s = scalar laws only (the sweeps' vector lanes off; BPM2D_SIMD=0 does the same; BPM2D_SIMD=avx2"
      " keeps the pair lanes at 4 doubles where the CPU has 8);"
      " +L = beside one competing busy process from the warm-up on; same result = state hash equal"
      " to the first row's of the specimen\n");
  if (opt.scaling) bench_scaling(opt);
  if (opt.limits) {
    std::printf(
        "\nHow far from the limit: traffic and work per particle-step counted from the code, against"
        " this machine's measured streaming bandwidth and multiply-add rate\n");
    std::map<int, double> dram, fl;
    for (int t : opt.threads) {
      dram[t] = measure_bandwidth(t, std::size_t(256) << 20);
      fl[t] = measure_flops(t);
      std::printf("threads %d: %.1f GB/s reading main memory, %.2f GFLOP/s multiply-add\n", t, dram[t],
                  fl[t]);
    }
    std::printf("%-28s %8s %8s %8s %10s %10s %10s %10s %10s %8s\n", "specimen", "B/p-st", "flop/p-st",
                "threads", "GB/s(set)", "ns(set)", "ns(dram)", "ns(flops)", "measured", "x limit");
    for (const auto& [label, l] : limits_)
      for (const auto& [t, ns] : l.ns) {
        // The step's data once: read at the bandwidth of the cache level that holds it.
        const double set = measure_bandwidth(t, static_cast<std::size_t>(l.bytes * l.particles));
        const double ns_set = set > 0.0 ? l.bytes / set : 0.0;
        const double ns_dram = dram[t] > 0.0 ? l.bytes / dram[t] : 0.0;
        const double ns_flop = fl[t] > 0.0 ? l.flops / fl[t] : 0.0;
        std::printf("%-28s %8.0f %8.0f %8d %10.1f %10.2f %10.2f %10.2f %10.1f %8.1f\n", label.c_str(),
                    l.bytes, l.flops, t, set, ns_set, ns_dram, ns_flop, ns, ns / std::max(ns_set, ns_flop));
      }
    std::printf(
        "x limit = measured / the larger of ns(set) and ns(flops): the step's data read once"
        " from where it fits, or its counted flops at the multiply-add rate\n");
  }
  return 0;
}

}  // namespace bpm2d
