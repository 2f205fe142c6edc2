// What a scenario asks to be drawn and when: the [render] section (defaults of every picture) and
// the [[timeline]] events (a trigger and an action each). Read by timeline_schema.cpp, driven at
// run time by timeline_runner.cpp. Plain data, SI and fractions, no TOML and no GL here.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace bpm2d {

/// [render]: defaults for every capture, video and live frame of the scenario.
struct RenderScenario {
  int width = 1280, height = 720;  ///< pixels (even, for video)
  /// Layer names as renderer.h's parse_layer accepts them.
  std::vector<std::string> layers{"clumps", "forces", "cracks", "walls"};
  int fps = 25;                      ///< video frame rate
  bool crack_by_kind = false;        ///< colour cracks by contact kind instead of tension/shear
  bool inset = true;                 ///< stress-strain and crack-count inset
  bool panel = false;                ///< the ImGui state panel in captures and videos (live: always)
  double video_every_strain = 1e-4;  ///< default frame spacing of a video, axial strain (0.01 %)
};

/// When an event fires. Live triggers are decided from the samples so far; the retrospective
/// ones (StressFraction, At) need the whole test and make `bpm2d run` a two-pass run (see
/// timeline_runner.h).
enum class TriggerKind : std::uint8_t {
  Step,            ///< first sample at or after step N of the test
  Strain,          ///< first sample at or beyond axial strain x
  StressFraction,  ///< retrospective: first pre-peak sample at or above f x peak strength
  At,              ///< retrospective: the sample of crack initiation, crack damage or peak
  PostPeak,        ///< live: past the running peak's strain, stress below f x running peak
  Cracks,          ///< live: first sample with at least N cracks
  EveryStrain,     ///< live, repeating: at strain 0, x, 2x, ... (the first sample beyond each)
};

enum class AtPoint : std::uint8_t { CrackInitiation, CrackDamage, Peak };

enum class ActionKind : std::uint8_t {
  Capture,     ///< PNG
  VideoStart,  ///< MP4: frames every `every_strain` until video_stop or the end of the test
  VideoStop,
  SetVelocity,  ///< platen velocity (0 holds, negative unloads)
  Print,        ///< a line on stdout
  Vtk,          ///< VTK PolyData (.vtp) for ParaView
  Pause,        ///< `bpm2d live` only: stop stepping until `resume`
  Stop,         ///< end the test (outputs are written as for any other stop)
  Click,        ///< `bpm2d live` only: a scripted click on a panel button
};

struct TimelineEvent {
  TriggerKind trigger = TriggerKind::Step;
  double value = 0.0;      ///< strain, fraction (Strain, StressFraction, PostPeak, EveryStrain)
  std::int64_t count = 0;  ///< Step, Cracks
  AtPoint at = AtPoint::Peak;
  ActionKind action = ActionKind::Capture;
  std::string file;  ///< relative to the output folder; {n} and {step} are replaced
  std::optional<std::vector<std::string>> layers;
  std::optional<int> width, height;
  std::optional<double> every_strain;  ///< VideoStart frame spacing (axial strain)
  double platen_velocity = 0.0;        ///< SetVelocity, m/s
  std::string text;                    ///< Print
  std::string button;                  ///< Click
  // Where the event was written (for run-time messages); not part of the event's meaning.
  std::uint32_t line = 0, column = 0;
};

/// The text names used by the scenario files and the live command grammar.
const char* trigger_key(TriggerKind k);
const char* action_name(ActionKind a);
const char* at_name(AtPoint a);
/// True for the triggers that need the finished test (StressFraction, At).
bool is_retrospective(TriggerKind k);
/// True for the actions that change the loading (the two passes must agree on them).
bool steers_loading(ActionKind a);

}  // namespace bpm2d
