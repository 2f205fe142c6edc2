// Off-screen renderer of Snapshots in the visual language of the paper's figures.
//
// A Renderer owns one OSMesa (llvmpipe) OpenGL 3.3 core context and draws into an FBO, always the
// same path, so output is byte-identical across runs and LP_NUM_THREADS values. The context is
// made current in the constructor's thread; render() and every other member must be called on
// that same thread (the app's render thread). Calls from another thread throw std::logic_error.
// Dear ImGui keeps its current context in one process-wide pointer, so all Renderers of a process
// belong on one thread (several on that thread are fine).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "render/png_io.h"
#include "render/snapshot.h"
#include "render/video_writer.h"

namespace bpm2d {

/// Switchable layers; combine them as a bitmask in RenderSettings::layers.
enum Layer : unsigned {
  kLayerClumps = 1u << 0,        ///< each clump its own categorical colour, unclumped blue
  kLayerForces = 1u << 1,        ///< force chains: compression black, tension red, width ~ |F|
  kLayerJoints = 1u << 2,        ///< joint planes as lines (and optionally particles by layer)
  kLayerCracks = 1u << 3,        ///< cracks as short segments, tension/shear (or by ContactKind)
  kLayerDisplacement = 1u << 4,  ///< particles by |displacement| (or arrows)
  kLayerFragments = 1u << 5,     ///< particles by fragment id
  kLayerStress = 1u << 6,        ///< particles by per-particle stress, with a colour bar
  kLayerWalls = 1u << 7,         ///< walls as thick dark lines
};
constexpr unsigned kAllLayers = 0xffu;
constexpr unsigned kDefaultLayers = kLayerClumps | kLayerCracks | kLayerWalls;

/// "clumps","forces","joints","cracks","displacement","fragments","stress","walls" -> bit.
/// Throws std::invalid_argument listing the valid names.
Layer parse_layer(std::string_view name);
/// Comma-separated list of layer names (or "all", or "none") -> bitmask. Throws like parse_layer.
unsigned parse_layers(std::string_view comma_list);
/// The name parse_layer accepts for a single layer bit.
std::string_view layer_name(Layer layer);
/// All layers in drawing/legend order.
const std::array<Layer, 8>& all_layers();

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb&, const Rgb&) = default;
};

/// 12 categorical colours (Tableau-like, without its blue, which marks unclumped particles).
std::vector<Rgb> default_clump_palette();

/// Every colour the figures use, so a caller (or a test) can restyle one entry.
struct Palette {
  Rgb background{255, 255, 255};
  Rgb particle_plain{205, 205, 205};  ///< particles when no colouring layer is on
  Rgb unclumped{31, 119, 180};        ///< blue, as the paper's Fig. 2
  /// Clump i gets clumps[i % size]; blue is left out so clumps never look unclumped.
  std::vector<Rgb> clumps = default_clump_palette();
  Rgb no_fragment{160, 160, 160};
  Rgb compression{0, 0, 0};
  Rgb tension{220, 0, 0};
  Rgb crack_tension{255, 120, 0};
  Rgb crack_shear{0, 150, 60};
  /// Indexed by ContactKind: Matrix, ClumpInterface, Joint, Wall.
  std::array<Rgb, 4> crack_kind{{{117, 70, 179}, {230, 85, 13}, {0, 140, 140}, {90, 90, 90}}};
  Rgb joint{20, 110, 40};
  Rgb wall{45, 45, 45};
  Rgb arrow{30, 30, 30};
  Rgb text{0, 0, 0};
};

struct RenderSettings {
  int width = 1280, height = 720;  ///< pixels, 16 .. 3840 x 2160
  unsigned layers = kDefaultLayers;
  bool overlay_inset = true;          ///< stress-strain and crack-count-strain plots, current point marked
  bool overlay_panel = false;         ///< parameter/state panel with one button per layer
  bool legend = true;                 ///< legend, colour bars, scale bar
  bool title = true;                  ///< title line: test, step, axial strain %, stress MPa
  bool crack_by_kind = false;         ///< colour cracks by ContactKind instead of tension/shear
  bool joints_colour_layers = false;  ///< with kLayerJoints: also colour particles by layer index
  bool displacement_arrows = false;   ///< with kLayerDisplacement: arrows instead of colouring
  bool particle_outline = true;       ///< thin darker rim so equal colours stay distinguishable
  /// A panel button click toggles its layer for the next frame (the interactive viewer's use).
  bool panel_toggles_layers = true;
  float force_width_max_px = 6;  ///< line width of the largest |force| (or of force_scale)
  float force_scale = 0;         ///< |F| (N/m) drawn at force_width_max_px; 0 = max in snapshot
  float stress_range = 0;        ///< colour bar spans [-range, range] Pa; 0 = max |stress|
  float displacement_range = 0;  ///< colour bar spans [0, range] m; 0 = max displacement
  float crack_width_px = 0;      ///< 0 = chosen from the image size
  float wall_width_px = 0;       ///< 0 = chosen from the image size
  float margin = 0.05f;          ///< view margin around the snapshot bounds, fraction of size
  float font_px = 0;             ///< 0 = chosen from the image height
  std::string title_prefix;      ///< prepended to the title line
  std::string font_path;         ///< TTF; empty = DejaVuSans if installed, else ImGui's built-in font
  Palette palette;
};

/// Where a named ImGui button was last drawn (pixels, top-left origin).
struct WidgetRect {
  float x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  float cx() const { return 0.5f * (x0 + x1); }
  float cy() const { return 0.5f * (y0 + y1); }
};

class Renderer {
 public:
  /// Creates the OSMesa context (current on this thread), loads the shaders (see shader_dir())
  /// and the font. Throws std::invalid_argument for bad sizes, std::runtime_error for GL,
  /// shader (message names the file and the GLSL log) or font failures.
  explicit Renderer(const RenderSettings& settings);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Renders one frame; returns RGB8 pixels, top row first, width()*height()*3 bytes. The
  /// buffer stays valid until the next render() or destruction. Same thread as the constructor.
  const std::vector<std::uint8_t>& render(const Snapshot& snapshot);
  /// Renders and writes a PNG (atomically, see write_png).
  void render_png(const Snapshot& snapshot, const std::filesystem::path& path);

  int width() const;
  int height() const;
  const RenderSettings& settings() const;
  /// Changes what is drawn from the next frame on. Size and font changes need a new Renderer
  /// (they are ignored here).
  void set_layers(unsigned layers);

  // --- Scripted ImGui input (headless interface tests, the viewer's mouse) ---
  /// Mouse state fed to ImGui for the next frame and every later one until changed.
  /// ImGui 1.86 sees a click only as down in one frame and up in a later one.
  void set_mouse(float x, float y, bool left_down);
  /// Was the button labelled `name` clicked in the last frame?
  bool clicked(std::string_view name) const;
  /// Where the button labelled `name` was drawn in the last frame, if it was.
  std::optional<WidgetRect> button_rect(std::string_view name) const;
  /// Labels of all buttons drawn in the last frame, in drawing order.
  std::vector<std::string> buttons() const;

  /// The directory shaders are read from: env BPM2D_SHADER_DIR if set and non-empty, else the
  /// build-time default (the source tree's shaders/).
  static std::filesystem::path shader_dir();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bpm2d
