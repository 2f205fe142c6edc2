// Visual regression tests: synthetic Snapshots rendered at 480x320 and compared with the golden
// PNGs in captures/golden/ (a pixel differs when a channel differs by more than kChannelTol; a
// test fails when more than kMaxFraction of the pixels differ). On failure the actual image and
// a diff image (differing pixels red) are written to this test's build directory.
//
// The tests never write goldens on their own. To regenerate them after an intended change:
//   BPM2D_UPDATE_GOLDENS=1 ctest --test-dir <build dir> -L visual
// (or run the render_visual_tests executable with BPM2D_UPDATE_GOLDENS=1), then look at every
// changed PNG before committing it.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "golden.h"
#include "render/renderer.h"
#include "synthetic.h"

namespace bpm2d::testing {
namespace {

namespace fs = std::filesystem;

constexpr int kWidth = 480, kHeight = 320;
constexpr int kChannelTol = 16;
constexpr double kMaxFraction = 0.001;

bool updating() {
  const char* v = std::getenv("BPM2D_UPDATE_GOLDENS");
  return v && std::string(v) == "1";
}

fs::path golden_path(const std::string& name) { return fs::path(BPM2D_GOLDEN_DIR) / (name + ".png"); }

RenderSettings small(unsigned layers) {
  RenderSettings s;
  s.width = kWidth;
  s.height = kHeight;
  s.layers = layers;
  return s;
}

RgbImage render(const RenderSettings& settings, const Snapshot& snap) {
  Renderer r(settings);
  RgbImage img;
  img.width = r.width();
  img.height = r.height();
  img.rgb = r.render(snap);
  return img;
}

ImageDiff compare_to_golden(const std::string& name, const RgbImage& actual) {
  const RgbImage golden = read_png(golden_path(name));
  return compare_images(golden, actual, kChannelTol, kMaxFraction);
}

void expect_golden(const std::string& name, const RgbImage& actual) {
  const fs::path golden = golden_path(name);
  if (updating()) {
    write_png(golden, actual);
    std::printf("updated golden %s\n", golden.c_str());
    return;
  }
  ASSERT_TRUE(fs::exists(golden)) << "missing golden " << golden
                                  << "; create it with BPM2D_UPDATE_GOLDENS=1 ctest -L visual and review it";
  const RgbImage expected = read_png(golden);
  const ImageDiff d = compare_images(expected, actual, kChannelTol, kMaxFraction);
  if (!d.match) {
    const fs::path out(BPM2D_TEST_OUTPUT_DIR);
    write_png(out / (name + ".actual.png"), actual);
    if (d.same_size) write_png(out / (name + ".diff.png"), diff_image(expected, actual, kChannelTol));
    ADD_FAILURE() << name << " differs from " << golden << ": " << d.describe()
                  << "; actual and diff images in " << out;
  }
}

TEST(Golden, ClumpsCracksWalls) {
  expect_golden("clumps_cracks_walls", render(small(kDefaultLayers), make_synthetic()));
}

TEST(Golden, ForcesJointsWalls) {
  RenderSettings s = small(kLayerForces | kLayerJoints | kLayerWalls);
  s.overlay_inset = false;
  s.force_width_max_px = 3;  // the default 6 px is meant for 1080p
  expect_golden("forces_joints_walls", render(s, make_synthetic()));
}

TEST(Golden, StressCracks) {
  expect_golden("stress_cracks", render(small(kLayerStress | kLayerCracks | kLayerWalls), make_synthetic()));
}

TEST(Golden, Displacement) {
  RenderSettings s = small(kLayerDisplacement | kLayerWalls);
  s.overlay_inset = false;
  expect_golden("displacement", render(s, make_synthetic()));
}

TEST(Golden, FragmentsArrowsPanel) {
  RenderSettings s = small(kLayerFragments | kLayerDisplacement | kLayerCracks);
  s.displacement_arrows = true;
  s.crack_by_kind = true;
  s.overlay_inset = false;
  s.overlay_panel = true;
  SyntheticOptions o;
  o.cracks = 12;
  expect_golden("fragments_arrows_panel", render(s, make_synthetic(o)));
}

TEST(Golden, JointLayersCracksByKind) {
  RenderSettings s = small(kLayerJoints | kLayerCracks | kLayerWalls);
  s.joints_colour_layers = true;
  s.crack_by_kind = true;
  s.title_prefix = "joints | ";
  SyntheticOptions o;
  o.cracks = 12;
  expect_golden("joint_layers_cracks_by_kind", render(s, make_synthetic(o)));
}

// The comparator must catch a changed layer colour, otherwise the goldens above prove nothing.
TEST(Golden, ChangedClumpColourIsReportedAsMismatch) {
  if (updating()) GTEST_SKIP() << "goldens are being regenerated";
  const Snapshot snap = make_synthetic();
  ASSERT_TRUE(compare_to_golden("clumps_cracks_walls", render(small(kDefaultLayers), snap)).match)
      << "the unaltered render must match (positive control)";
  RenderSettings s = small(kDefaultLayers);
  // A shift of the unclumped blue, which under the crack layer is drawn muted at a quarter of its
  // weight (renderer_impl.h categorical_shown): 120 in the blue channel is 30 on the screen.
  s.palette.unclumped = Rgb{31, 119, 60};
  const ImageDiff d = compare_to_golden("clumps_cracks_walls", render(s, snap));
  EXPECT_FALSE(d.match) << d.describe();
  EXPECT_GT(d.fraction, 0.05);
}

TEST(Golden, ChangedCompressionColourIsReportedAsMismatch) {
  if (updating()) GTEST_SKIP() << "goldens are being regenerated";
  RenderSettings s = small(kLayerForces | kLayerJoints | kLayerWalls);
  s.overlay_inset = false;
  s.force_width_max_px = 3;  // the default 6 px is meant for 1080p
  s.palette.compression = Rgb{60, 60, 60};
  const ImageDiff d = compare_to_golden("forces_joints_walls", render(s, make_synthetic()));
  EXPECT_FALSE(d.match) << d.describe();
}

}  // namespace
}  // namespace bpm2d::testing
