// Throughput of the render path at 1920x1080 with every layer on: a synthetic 12,000-particle
// snapshot (~24,000 links, 300 cracks, 3 joint planes). Prints a table; asserts nothing about
// time. Usage: render_bench [frames=20] [output dir=/tmp]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "golden.h"
#include "render/renderer.h"
#include "synthetic.h"

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  bpm2d::testing::set_mesa_env();
  const int frames = argc > 1 ? std::max(1, std::atoi(argv[1])) : 20;
  const std::filesystem::path out = argc > 2 ? argv[2] : "/tmp";

  bpm2d::testing::SyntheticOptions o;
  o.cols = 80;
  o.rows = 150;
  o.radius = 0.25e-3f;
  o.clumps = 400;
  o.cracks = 300;
  o.planes = 3;
  o.curve_samples = 2000;
  o.link_keep = 0.67f;
  const bpm2d::Snapshot base = bpm2d::testing::make_synthetic(o);
  // A short loading sequence, so frames differ as in a real run (and video encoding is not the
  // trivial all-skip case): particles creep down and sideways, step and strain advance.
  constexpr int kSequence = 8;
  std::vector<bpm2d::Snapshot> sequence;
  for (int k = 0; k < kSequence; ++k) {
    bpm2d::Snapshot s = base;
    s.step += 100 * k;
    s.axial_strain *= 1.0 + 0.01 * k;
    for (bpm2d::SnapshotParticle& p : s.particles) {
      p.x += static_cast<float>(k) * 0.02f * p.dx * 40;
      p.y += static_cast<float>(k) * 0.02f * p.dy * 40;
    }
    sequence.push_back(std::move(s));
  }
  const bpm2d::Snapshot& snap = sequence[0];

  bpm2d::RenderSettings s;
  s.width = 1920;
  s.height = 1080;
  s.layers = bpm2d::kAllLayers;
  s.displacement_arrows = true;  // so displacement adds geometry instead of being hidden
  s.overlay_inset = true;
  s.overlay_panel = true;
  s.legend = true;

  try {
    auto t0 = Clock::now();
    bpm2d::Renderer r(s);
    const double create_ms = ms_since(t0);
    r.render(snap);  // warm-up: shader JIT, buffer allocation
    r.render(snap);
    t0 = Clock::now();
    for (int i = 0; i < frames; ++i) r.render(sequence[static_cast<std::size_t>(i % kSequence)]);
    const double render_ms = ms_since(t0) / frames;
    std::vector<std::vector<std::uint8_t>> rendered;
    for (const bpm2d::Snapshot& s : sequence) rendered.push_back(r.render(s));
    const std::vector<std::uint8_t>& rgb = rendered[0];

    const int png_reps = std::max(1, frames / 4);
    t0 = Clock::now();
    for (int i = 0; i < png_reps; ++i) {
      bpm2d::write_png(out / "render_bench.png", rgb.data(), 1920, 1080);
    }
    const double png_ms = ms_since(t0) / png_reps;
    const auto png_kb = std::filesystem::file_size(out / "render_bench.png") / 1024;

    std::printf("render_bench: %zu particles, %zu links, %zu cracks, %zu planes, 1920x1080\n",
                snap.particles.size(), snap.links.size(), snap.cracks.size(), snap.planes.size());
    std::printf("  %-34s %9.1f ms\n", "renderer creation", create_ms);
    std::printf("  %-34s %9.1f ms/frame (%d frames)\n", "render (all layers + overlays)", render_ms, frames);
    std::printf("  %-34s %9.1f ms (%ju KiB)\n", "PNG encode + write", png_ms,
                static_cast<std::uintmax_t>(png_kb));
    for (const char* preset : {"ultrafast", "veryfast"}) {
      bpm2d::VideoOptions vo;
      vo.preset = preset;
      const auto path = out / (std::string("render_bench_") + preset + ".mp4");
      t0 = Clock::now();
      bpm2d::VideoWriter v(path, 1920, 1080, 30, vo);
      for (int i = 0; i < frames; ++i) {
        v.add_frame(rendered[static_cast<std::size_t>(i % kSequence)].data());
      }
      v.close();
      const double video_ms = ms_since(t0) / frames;
      std::printf("  %-34s %9.1f ms/frame (%s, %s)\n", "video encode (incl. flush)", video_ms,
                  v.encoder_name().c_str(), preset);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "render_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
