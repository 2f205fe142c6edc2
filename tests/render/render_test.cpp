// Non-visual tests of bpm2d_render: layer names, PNG round trip, MP4 output read back with
// libavformat, shader error messages, scripted ImGui clicks, determinism, orientation, errors.
#include <gtest/gtest.h>

extern "C" {
#include <libavformat/avformat.h>
}

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <thread>

#include "golden.h"
#include "render/renderer.h"
#include "synthetic.h"

namespace bpm2d::testing {
namespace {

namespace fs = std::filesystem;

fs::path out_dir() {
  fs::path p = fs::path(BPM2D_TEST_OUTPUT_DIR) / "render_test_out";
  fs::create_directories(p);
  return p;
}

std::string error_of(auto&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

RenderSettings bare(int w, int h, unsigned layers) {
  RenderSettings s;
  s.width = w;
  s.height = h;
  s.layers = layers;
  s.overlay_inset = false;
  s.legend = false;
  s.title = false;
  return s;
}

TEST(Layers, ParseEveryName) {
  for (Layer l : all_layers()) EXPECT_EQ(parse_layer(layer_name(l)), l);
  EXPECT_EQ(parse_layer("forces"), kLayerForces);
  EXPECT_EQ(parse_layers("clumps, forces,walls"), kLayerClumps | kLayerForces | kLayerWalls);
  EXPECT_EQ(parse_layers("all"), kAllLayers);
  EXPECT_EQ(parse_layers("none"), 0u);
}

TEST(Layers, UnknownNameErrorListsValidNames) {
  EXPECT_THROW(parse_layer("bogus"), std::invalid_argument);
  const std::string msg = error_of([] { parse_layer("bogus"); });
  EXPECT_NE(msg.find("'bogus'"), std::string::npos) << msg;
  for (const char* n :
       {"clumps", "forces", "joints", "cracks", "displacement", "fragments", "stress", "walls"}) {
    EXPECT_NE(msg.find(n), std::string::npos) << msg;
  }
  EXPECT_THROW(parse_layers("clumps,Forces"), std::invalid_argument);
}

TEST(Png, RoundTrip) {
  RgbImage img;
  img.width = 37;  // odd sizes catch stride mistakes
  img.height = 23;
  for (int i = 0; i < img.width * img.height * 3; ++i) {
    img.rgb.push_back(static_cast<std::uint8_t>((i * 37 + i / 7) & 0xff));
  }
  const fs::path p = out_dir() / "roundtrip.png";
  write_png(p, img);
  EXPECT_FALSE(fs::exists(fs::path(p.string() + ".tmp"))) << "temporary file left behind";
  const RgbImage back = read_png(p);
  EXPECT_EQ(back.width, img.width);
  EXPECT_EQ(back.height, img.height);
  EXPECT_EQ(back.rgb, img.rgb);
}

TEST(Png, ErrorsNameThePath) {
  const std::vector<std::uint8_t> px(4 * 4 * 3, 0);
  const std::string w = error_of([&] { write_png("/nonexistent_dir/x.png", px.data(), 4, 4); });
  EXPECT_NE(w.find("/nonexistent_dir/x.png"), std::string::npos) << w;
  const fs::path bad = out_dir() / "not_a.png";
  std::ofstream(bad) << "not a png";
  const std::string r = error_of([&] { read_png(bad); });
  EXPECT_NE(r.find(bad.string()), std::string::npos) << r;
}

TEST(Video, FrameCountAndDurationReadBack) {
  constexpr int kW = 160, kH = 96, kFps = 30, kFrames = 15;
  const fs::path p = out_dir() / "clip.mp4";
  fs::remove(p);
  std::string encoder;
  {
    VideoWriter v(p, kW, kH, kFps);
    encoder = v.encoder_name();
    std::vector<std::uint8_t> frame(kW * kH * 3);
    for (int f = 0; f < kFrames; ++f) {
      for (int i = 0; i < kW * kH; ++i) {  // a moving gradient, so frames differ
        frame[3 * i] = static_cast<std::uint8_t>((i % kW + 8 * f) & 0xff);
        frame[3 * i + 1] = static_cast<std::uint8_t>(i / kW * 2);
        frame[3 * i + 2] = 128;
      }
      v.add_frame(frame.data());
    }
    EXPECT_FALSE(fs::exists(p)) << "the final name appears only on close()";
    EXPECT_TRUE(fs::exists(fs::path(p.string() + ".tmp")));
    v.close();
    EXPECT_EQ(v.frames(), kFrames);
  }
  ASSERT_TRUE(fs::exists(p));
  EXPECT_FALSE(fs::exists(fs::path(p.string() + ".tmp")));

  AVFormatContext* fmt = nullptr;
  ASSERT_EQ(avformat_open_input(&fmt, p.c_str(), nullptr, nullptr), 0);
  ASSERT_GE(avformat_find_stream_info(fmt, nullptr), 0);
  ASSERT_EQ(fmt->nb_streams, 1u);
  const AVStream* st = fmt->streams[0];
  EXPECT_EQ(st->codecpar->codec_id, AV_CODEC_ID_H264) << encoder;
  EXPECT_EQ(st->codecpar->width, kW);
  EXPECT_EQ(st->codecpar->height, kH);
  EXPECT_EQ(st->codecpar->format, AV_PIX_FMT_YUV420P);
  EXPECT_EQ(st->codecpar->color_space, AVCOL_SPC_BT709);
  EXPECT_EQ(st->nb_frames, kFrames);
  const double stream_s = static_cast<double>(st->duration) * av_q2d(st->time_base);
  EXPECT_NEAR(stream_s, static_cast<double>(kFrames) / kFps, 1e-3);
  EXPECT_NEAR(static_cast<double>(fmt->duration) / AV_TIME_BASE, static_cast<double>(kFrames) / kFps, 2e-3);
  avformat_close_input(&fmt);
}

TEST(Video, Errors) {
  EXPECT_THROW(VideoWriter(out_dir() / "odd.mp4", 161, 96, 30), std::invalid_argument);
  const std::string msg = error_of([] { VideoWriter v("/nonexistent_dir/clip.mp4", 64, 64, 30); });
  EXPECT_NE(msg.find("/nonexistent_dir/clip.mp4"), std::string::npos) << msg;
}

// Points BPM2D_SHADER_DIR somewhere for one scope.
class ShaderDirGuard {
 public:
  explicit ShaderDirGuard(const fs::path& dir) { setenv("BPM2D_SHADER_DIR", dir.c_str(), 1); }
  ~ShaderDirGuard() { unsetenv("BPM2D_SHADER_DIR"); }
};

TEST(Shaders, CompileErrorNamesFileAndGlslLog) {
  const fs::path good = Renderer::shader_dir();
  const fs::path dir = out_dir() / "broken_shaders";
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const auto& e : fs::directory_iterator(good)) fs::copy_file(e.path(), dir / e.path().filename());
  std::ofstream(dir / "disk.frag", std::ios::trunc)
      << "#version 330 core\nout vec4 o_color;\nvoid main() {\n  o_color = "
         "vec4(undefined_name);\n}\n";
  ShaderDirGuard guard(dir);
  const std::string msg = error_of([] { Renderer r(bare(64, 64, kDefaultLayers)); });
  EXPECT_NE(msg.find((dir / "disk.frag").string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("undefined_name"), std::string::npos) << msg;
  EXPECT_NE(msg.find("0:4("), std::string::npos) << "the GLSL log line is missing: " << msg;
}

TEST(Shaders, MissingShaderNamesFile) {
  ShaderDirGuard guard(out_dir() / "no_such_dir");
  const std::string msg = error_of([] { Renderer r(bare(64, 64, kDefaultLayers)); });
  EXPECT_NE(msg.find("no_such_dir/disk.vert"), std::string::npos) << msg;
}

TEST(Interface, ScriptedClickOnNamedButtonIsReported) {
  RenderSettings s = bare(480, 320, kLayerClumps);
  s.overlay_panel = true;
  Renderer r(s);
  const Snapshot snap = make_synthetic();
  r.render(snap);
  const auto rect = r.button_rect("forces");
  ASSERT_TRUE(rect.has_value()) << "no button named 'forces' was drawn";
  EXPECT_EQ(r.buttons().size(), all_layers().size());
  EXPECT_FALSE(r.clicked("forces"));
  // ImGui 1.86 sees a click as press in one frame and release in a later one.
  r.set_mouse(rect->cx(), rect->cy(), false);
  r.render(snap);
  r.set_mouse(rect->cx(), rect->cy(), true);
  r.render(snap);
  EXPECT_FALSE(r.clicked("forces")) << "a button fires on release, not on press";
  r.set_mouse(rect->cx(), rect->cy(), false);
  r.render(snap);
  EXPECT_TRUE(r.clicked("forces"));
  EXPECT_FALSE(r.clicked("clumps"));
  EXPECT_FALSE(r.clicked("no such button"));
  EXPECT_TRUE(r.settings().layers & kLayerForces) << "the click toggles its layer";
  r.render(snap);
  EXPECT_FALSE(r.clicked("forces")) << "a click is reported for one frame only";
}

TEST(Interface, ClickOutsideTheButtonIsNotReported) {
  RenderSettings s = bare(480, 320, kLayerClumps);
  s.overlay_panel = true;
  Renderer r(s);
  const Snapshot snap = make_synthetic();
  r.render(snap);
  const auto rect = r.button_rect("forces");
  ASSERT_TRUE(rect.has_value());
  for (bool down : {false, true, false}) {
    r.set_mouse(rect->x1 + 200, rect->y1 + 200, down);
    r.render(snap);
  }
  EXPECT_FALSE(r.clicked("forces"));
  EXPECT_FALSE(r.settings().layers & kLayerForces);
}

TEST(Renderer, DeterministicWithinProcess) {
  const Snapshot snap = make_synthetic();
  RenderSettings s;
  s.width = 320;
  s.height = 200;
  s.layers = kAllLayers;
  Renderer a(s);
  const std::vector<std::uint8_t> first = a.render(snap);
  EXPECT_EQ(a.render(snap), first);
  Renderer b(s);
  EXPECT_EQ(b.render(snap), first);
}

// Child mode of the next test: renders one frame into $BPM2D_DUMP_FRAME. Disabled, so it only
// runs when the parent asks for it explicitly.
TEST(Determinism, DISABLED_DumpFrameHelper) {
  const char* path = std::getenv("BPM2D_DUMP_FRAME");
  ASSERT_NE(path, nullptr);
  RenderSettings s;
  s.width = 320;
  s.height = 200;
  s.layers = kAllLayers;
  s.overlay_panel = true;
  Renderer r(s);
  const std::vector<std::uint8_t>& px = r.render(make_synthetic());
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(px.data()), static_cast<std::streamsize>(px.size()));
}

TEST(Determinism, SameBytesForAnyLpNumThreads) {
  // llvmpipe reads LP_NUM_THREADS once per process, so each count needs its own process.
  const fs::path exe = fs::read_symlink("/proc/self/exe");
  std::string reference;
  for (int threads : {1, 2, 3}) {
    const fs::path dump = out_dir() / ("frame_lp" + std::to_string(threads) + ".rgb");
    fs::remove(dump);
    const std::string cmd = "LP_NUM_THREADS=" + std::to_string(threads) + " BPM2D_DUMP_FRAME='" +
                            dump.string() + "' '" + exe.string() +
                            "' --gtest_also_run_disabled_tests "
                            "--gtest_filter=Determinism.DISABLED_DumpFrameHelper >/dev/null";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    std::ifstream in(dump, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ASSERT_EQ(bytes.size(), 320u * 200u * 3u);
    if (reference.empty()) {
      reference = bytes;
    } else {
      EXPECT_TRUE(bytes == reference) << "LP_NUM_THREADS=" << threads << " changed the image";
    }
  }
}

TEST(Renderer, TopRowFirstAndSize) {
  // One red disk in the upper-left quarter of the bounds must land in the upper-left quarter of
  // the image (world y points up, image rows down).
  Snapshot snap;
  snap.xmin = 0, snap.xmax = 1, snap.ymin = 0, snap.ymax = 1;
  SnapshotParticle p;
  p.x = 0.25f, p.y = 0.75f, p.r = 0.1f;
  snap.particles.push_back(p);
  RenderSettings s = bare(200, 200, 0);
  s.palette.particle_plain = Rgb{255, 0, 0};
  s.particle_outline = false;
  Renderer r(s);
  const std::vector<std::uint8_t>& px = r.render(snap);
  ASSERT_EQ(px.size(), 200u * 200u * 3u);
  long sx = 0, sy = 0, n = 0;
  for (int y = 0; y < 200; ++y) {
    for (int x = 0; x < 200; ++x) {
      const std::uint8_t* c = &px[(static_cast<std::size_t>(y) * 200 + x) * 3];
      if (c[0] == 255 && c[1] == 0 && c[2] == 0) sx += x, sy += y, ++n;
    }
  }
  ASSERT_GT(n, 100);
  EXPECT_LT(sx / n, 100);
  EXPECT_LT(sy / n, 100);
}

TEST(Renderer, EveryLayerChangesTheImage) {
  const Snapshot snap = make_synthetic();
  Renderer r(bare(240, 160, 0));
  const std::vector<std::uint8_t> none = r.render(snap);
  for (Layer l : all_layers()) {
    r.set_layers(l);
    EXPECT_NE(r.render(snap), none) << layer_name(l) << " draws nothing";
  }
}

TEST(Renderer, EmptySnapshotRendersBackground) {
  Renderer r(bare(64, 48, kAllLayers));
  const std::vector<std::uint8_t>& px = r.render(Snapshot{});
  ASSERT_EQ(px.size(), 64u * 48u * 3u);
  for (std::uint8_t v : px) ASSERT_EQ(v, 255);
}

TEST(Renderer, BadSizesAndThreadsAreErrors) {
  EXPECT_THROW(Renderer(bare(0, 100, 0)), std::invalid_argument);
  EXPECT_THROW(Renderer(bare(5000, 100, 0)), std::invalid_argument);
  Renderer r(bare(64, 64, 0));
  std::string msg;
  std::thread t([&] { msg = error_of([&] { r.render(Snapshot{}); }); });
  t.join();
  EXPECT_NE(msg.find("thread"), std::string::npos) << msg;
}

TEST(Renderer, MissingFontIsAnError) {
  RenderSettings s = bare(64, 64, 0);
  s.font_path = "/nonexistent/font.ttf";
  const std::string msg = error_of([&] { Renderer r(s); });
  EXPECT_NE(msg.find("/nonexistent/font.ttf"), std::string::npos) << msg;
}

}  // namespace
}  // namespace bpm2d::testing
