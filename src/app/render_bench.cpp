#include "app/render_bench.h"

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "app/run.h"
#include "app/snapshot_builder.h"
#include "render/renderer.h"

namespace bpm2d {
namespace {
double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

int run_render_bench(const RenderBenchOptions& opt) {
  Scenario s = builtin_scenario("biotite_ucs");
  s.specimen.rmin = opt.rmin_mm * 1e-3;
  s.solver.threads = 2;
  World w;
  auto t0 = std::chrono::steady_clock::now();
  build_specimen(w, s);
  const double genesis_s = since(t0);
  std::vector<Sample> series;
  run_platen_test(w, s.test, [&](const World&, const Sample& smp) {
    series.push_back(smp);
    return static_cast<int>(series.size()) < opt.load_samples;
  });

  RenderSettings rs;
  rs.width = opt.width;
  rs.height = opt.height;
  rs.layers = kAllLayers;
  t0 = std::chrono::steady_clock::now();
  Renderer r(rs);
  const double setup_s = since(t0);
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "bpm2d_render_bench";
  std::filesystem::create_directories(dir);
  VideoWriter video(dir / "bench.mp4", opt.width, opt.height, 25);

  double snap_s = 0, render_s = 0, png_s = 0, video_s = 0;
  std::size_t links = 0;
  Snapshot snap = make_snapshot(w, series, s.name, "UCS");
  r.render(snap);  // warm-up: first-frame ImGui pass, buffer growth
  for (int i = 0; i < opt.frames; ++i) {
    t0 = std::chrono::steady_clock::now();
    snap = make_snapshot(w, series, s.name, "UCS");
    snap_s += since(t0);
    links = snap.links.size();
    t0 = std::chrono::steady_clock::now();
    const auto& rgb = r.render(snap);
    render_s += since(t0);
    t0 = std::chrono::steady_clock::now();
    write_png(dir / "bench.png", rgb.data(), opt.width, opt.height);
    png_s += since(t0);
    t0 = std::chrono::steady_clock::now();
    video.add_frame(rgb.data());
    video_s += since(t0);
  }
  t0 = std::chrono::steady_clock::now();
  video.close();
  const double close_s = since(t0);
  const double n = opt.frames;
  std::printf(
      "render bench: %zu particles, %zu links, %zu cracks, %dx%d, all layers, %d frames "
      "(genesis %.1f s, renderer setup %.2f s, encoder %s)\n",
      snap.particles.size(), links, snap.cracks.size(), opt.width, opt.height, opt.frames, genesis_s, setup_s,
      video.encoder_name().c_str());
  std::printf("%-28s %10s\n", "per frame", "ms");
  std::printf("%-28s %10.1f\n", "make_snapshot", 1e3 * snap_s / n);
  std::printf("%-28s %10.1f\n", "render (all layers)", 1e3 * render_s / n);
  std::printf("%-28s %10.1f\n", "write_png", 1e3 * png_s / n);
  std::printf("%-28s %10.1f\n", "video add_frame (H.264)", 1e3 * video_s / n);
  std::printf("%-28s %10.1f\n", "video close (flush), total", 1e3 * close_s);
  std::filesystem::remove_all(dir);
  return 0;
}

}  // namespace bpm2d
