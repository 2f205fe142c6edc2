// `bpm2d render-bench`: the cost of the rendering path on a real specimen (genesis, then loading
// to a fraction of the way to peak so that force chains and cracks exist): snapshot copy, render
// with every layer, PNG, and one H.264 frame, per frame at the given size. Prints; never asserts.
#pragma once

namespace bpm2d {

struct RenderBenchOptions {
  double rmin_mm = 0.25;  ///< biotite_ucs with Rmin 0.25 mm: about 12,000 particles
  int frames = 10;
  int width = 1920, height = 1080;
  int load_samples = 60;  ///< samples of loading (record_every steps each) before timing
};

int run_render_bench(const RenderBenchOptions& opt);

}  // namespace bpm2d
