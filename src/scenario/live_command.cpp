// `bpm2d live`'s commands (timeline_schema.h parse_live_command): one line of stdin in the
// timeline's action grammar, checked with the timeline's own checks (output files, layer names).
#include <charconv>
#include <cmath>
#include <sstream>

#include "lab/format.h"
#include "scenario/timeline_schema.h"

namespace bpm2d {

std::string parse_live_command(const std::string& line, LiveCommand& out) {
  std::istringstream in(line);
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  out = LiveCommand{};
  if (words.empty()) return "empty command";
  const std::string& cmd = words[0];
  const auto args = [&](std::size_t lo, std::size_t hi, const char* usage) -> std::string {
    if (words.size() - 1 < lo || words.size() - 1 > hi) return "usage: " + std::string(usage);
    return {};
  };
  const auto action = [&](ActionKind a) {
    out.kind = LiveCommand::Kind::Action;
    out.event.action = a;
  };
  if (cmd == "pause") {
    if (auto e = args(0, 0, "pause"); !e.empty()) return e;
    action(ActionKind::Pause);
  } else if (cmd == "resume") {
    if (auto e = args(0, 0, "resume"); !e.empty()) return e;
    out.kind = LiveCommand::Kind::Resume;
  } else if (cmd == "quit" || cmd == "stop") {
    if (auto e = args(0, 0, "quit"); !e.empty()) return e;
    out.kind = LiveCommand::Kind::Quit;
  } else if (cmd == "step") {
    if (auto e = args(1, 1, "step N (N >= 1 steps, then pause)"); !e.empty()) return e;
    std::int64_t n = 0;
    const auto r = std::from_chars(words[1].data(), words[1].data() + words[1].size(), n);
    if (r.ec != std::errc() || r.ptr != words[1].data() + words[1].size() || n < 1)
      return "step: N must be a whole number >= 1, got '" + words[1] + "'";
    out.kind = LiveCommand::Kind::Step;
    out.steps = n;
  } else if (cmd == "layer") {
    if (auto e = args(2, 2, "layer NAME on|off"); !e.empty()) return e;
    if (auto e = check_layer_names({words[1]}); !e.empty()) return "layer: " + e;
    if (words[2] != "on" && words[2] != "off") return "layer: expected on or off, got '" + words[2] + "'";
    out.kind = LiveCommand::Kind::Layer;
    out.layer = words[1];
    out.on = words[2] == "on";
  } else if (cmd == "capture" || cmd == "vtk" || cmd == "video_start") {
    if (auto e = args(1, 1, (cmd + " FILE").c_str()); !e.empty()) return e;
    const ActionKind a = cmd == "capture" ? ActionKind::Capture
                         : cmd == "vtk"   ? ActionKind::Vtk
                                          : ActionKind::VideoStart;
    if (auto e = check_output_file(words[1], extension_of(a), false); !e.empty()) return cmd + ": FILE " + e;
    action(a);
    out.event.file = words[1];
  } else if (cmd == "video_stop") {
    if (auto e = args(0, 1, "video_stop [FILE]"); !e.empty()) return e;
    action(ActionKind::VideoStop);
    if (words.size() == 2) out.event.file = words[1];
  } else if (cmd == "set_velocity") {
    if (auto e = args(1, 1, "set_velocity V (m/s, each platen; 0 holds, negative unloads)"); !e.empty())
      return e;
    double v = 0;
    const auto r = std::from_chars(words[1].data(), words[1].data() + words[1].size(), v);
    if (r.ec != std::errc() || r.ptr != words[1].data() + words[1].size() || !std::isfinite(v) || v < -1 ||
        v > 1)
      return "set_velocity: V must be a number in [-1, 1] m/s, got '" + words[1] + "'";
    action(ActionKind::SetVelocity);
    out.event.platen_velocity = v;
  } else if (cmd == "print") {
    action(ActionKind::Print);
    const std::size_t at = line.find("print") + 5;
    out.event.text = at < line.size() ? line.substr(line.find_first_not_of(' ', at) == std::string::npos
                                                        ? line.size()
                                                        : line.find_first_not_of(' ', at))
                                      : "";
  } else if (cmd == "click") {
    if (auto e = args(1, 1, "click BUTTON (a layer name)"); !e.empty()) return e;
    if (auto e = check_layer_names({words[1]}); !e.empty()) return "click: " + e;
    action(ActionKind::Click);
    out.event.button = words[1];
  } else {
    const std::vector<std::string> cmds{"pause",        "resume", "step",        "layer",
                                        "capture",      "vtk",    "video_start", "video_stop",
                                        "set_velocity", "print",  "click",       "quit"};
    return "unknown command '" + cmd +
           "' (commands: pause, resume, step N, layer NAME on|off, capture FILE, "
           "vtk FILE, video_start FILE, video_stop, set_velocity V, print TEXT, click BUTTON, quit)" +
           did_you_mean(cmd, cmds, '\'');
  }
  return {};
}

}  // namespace bpm2d
