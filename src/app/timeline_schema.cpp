// The [render] and [[timeline]] key tables: the same philosophy as scenario_schema.cpp (one table
// per section drives parsing, validation messages, `bpm2d keys` and the saved scenario), kept in a
// file of its own because an event is a table of its own kind: exactly one trigger key, an
// `action`, and the parameters that action takes.
//
// Messages follow scenario_schema.cpp: "file:line:col: key 'timeline[3].fle' unknown ... — did you
// mean 'file'?". Events are named timeline[N], 1-based in file order.
#include "app/timeline_schema.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <functional>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <variant>

#include "app/scenario_schema.h"
#include "app/toml_file.h"
#include "lab/format.h"
#include "render/renderer.h"

namespace bpm2d {

const char* trigger_key(TriggerKind k) {
  switch (k) {
    case TriggerKind::Step: return "step";
    case TriggerKind::Strain: return "strain";
    case TriggerKind::StressFraction: return "stress_fraction";
    case TriggerKind::At: return "at";
    case TriggerKind::PostPeak: return "post_peak";
    case TriggerKind::Cracks: return "cracks";
    case TriggerKind::EveryStrain: return "every_strain";
  }
  return "?";
}

const char* action_name(ActionKind a) {
  switch (a) {
    case ActionKind::Capture: return "capture";
    case ActionKind::VideoStart: return "video_start";
    case ActionKind::VideoStop: return "video_stop";
    case ActionKind::SetVelocity: return "set_velocity";
    case ActionKind::Print: return "print";
    case ActionKind::Vtk: return "vtk";
    case ActionKind::Pause: return "pause";
    case ActionKind::Stop: return "stop";
    case ActionKind::Click: return "click";
  }
  return "?";
}

const char* at_name(AtPoint a) {
  switch (a) {
    case AtPoint::CrackInitiation: return "crack_initiation";
    case AtPoint::CrackDamage: return "crack_damage";
    case AtPoint::Peak: return "peak";
  }
  return "?";
}

bool is_retrospective(TriggerKind k) { return k == TriggerKind::StressFraction || k == TriggerKind::At; }

bool steers_loading(ActionKind a) {
  return a == ActionKind::SetVelocity || a == ActionKind::Stop || a == ActionKind::Pause;
}

namespace {

constexpr const char* kDash = " \xE2\x80\x94 ";  // " — "

const std::vector<ActionKind>& all_actions() {
  static const std::vector<ActionKind> v{
      ActionKind::Capture,     ActionKind::VideoStart, ActionKind::VideoStop,
      ActionKind::SetVelocity, ActionKind::Print,      ActionKind::Vtk,
      ActionKind::Pause,       ActionKind::Stop,       ActionKind::Click};
  return v;
}
const std::vector<TriggerKind>& all_triggers() {
  static const std::vector<TriggerKind> v{
      TriggerKind::Step,     TriggerKind::Strain, TriggerKind::StressFraction, TriggerKind::At,
      TriggerKind::PostPeak, TriggerKind::Cracks, TriggerKind::EveryStrain};
  return v;
}
const std::vector<AtPoint>& all_at_points() {
  static const std::vector<AtPoint> v{AtPoint::CrackInitiation, AtPoint::CrackDamage, AtPoint::Peak};
  return v;
}

// ---------------------------------------------------------------------------------------------
// Text helpers

std::string quoted(const std::string& s) { return "\"" + s + "\""; }

std::string did_you_mean(const std::string& bad, const std::vector<std::string>& names, bool quote_double) {
  const std::string n = nearest_name(bad, names);
  if (n.empty()) return {};
  return std::string(kDash) + "did you mean " + (quote_double ? quoted(n) : "'" + n + "'") + "?";
}

std::string one_of(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + quoted(n);
  return s;
}

SourcePlace place_of(const toml::source_region& r) {
  return {static_cast<std::uint32_t>(r.begin.line), static_cast<std::uint32_t>(r.begin.column)};
}

std::vector<std::string> layer_names() {
  std::vector<std::string> v;
  for (Layer l : all_layers()) v.emplace_back(layer_name(l));
  return v;
}

// ---------------------------------------------------------------------------------------------
// Values and ranges

enum class Kind { Integer, Real, Boolean, Text, Choice, LayerList };
using Value = std::variant<std::int64_t, double, bool, std::string, std::vector<std::string>>;

struct Range {
  double lo = -HUGE_VAL, hi = HUGE_VAL;
  bool lo_open = false, hi_open = false;
  bool even = false;  ///< integers: must be even (video frames are yuv420p)
  bool contains(double v) const {
    if (lo_open ? !(v > lo) : !(v >= lo)) return false;
    if (hi_open ? !(v < hi) : !(v <= hi)) return false;
    return true;
  }
  std::string text() const {
    const auto t = [](double x) {
      char buf[64];
      const auto r = std::to_chars(buf, buf + sizeof buf, x);
      return std::string(buf, r.ptr);
    };
    std::string s;
    if (std::isfinite(lo) && std::isfinite(hi))
      s = std::string(lo_open ? "(" : "[") + t(lo) + ", " + t(hi) + (hi_open ? ")" : "]");
    else if (std::isfinite(lo))
      s = std::string(lo_open ? "> " : ">= ") + t(lo);
    else if (std::isfinite(hi))
      s = std::string(hi_open ? "< " : "<= ") + t(hi);
    else
      s = "any";
    return even ? s + ", even" : s;
  }
};

Range closed(double lo, double hi) { return {lo, hi, false, false, false}; }
Range open_closed(double lo, double hi) { return {lo, hi, true, false, false}; }
Range open_open(double lo, double hi) { return {lo, hi, true, true, false}; }
Range at_least(double lo) { return {lo, HUGE_VAL, false, false, false}; }
Range even_in(double lo, double hi) { return {lo, hi, false, false, true}; }

/// Type and range check of one TOML value; returns the problem ("" when fine) and fills `out`.
/// `what` is "key 'render.width'".
std::string read_value(Kind kind, const Range& range, const std::vector<std::string>& choices,
                       const std::string& what, const toml::node& node, Value& out) {
  const std::string got = ", got " + toml_type_name(node);
  switch (kind) {
    case Kind::Integer: {
      const auto* i = node.as_integer();
      if (!i) return what + " must be an integer" + got;
      const std::int64_t v = i->get();
      if (!range.contains(static_cast<double>(v)) || (range.even && v % 2 != 0))
        return what + " must be " + (std::isfinite(range.lo) && std::isfinite(range.hi) ? "in " : "") +
               range.text() + ", got " + std::to_string(v);
      out = v;
      return {};
    }
    case Kind::Real: {
      double v = 0;
      if (const auto* f = node.as_floating_point())
        v = f->get();
      else if (const auto* i = node.as_integer())
        v = static_cast<double>(i->get());
      else
        return what + " must be a number" + got;
      if (!std::isfinite(v) || !range.contains(v))
        return what + " must be " + (std::isfinite(range.lo) && std::isfinite(range.hi) ? "in " : "") +
               range.text() + ", got " + toml_float_text(v);
      out = v;
      return {};
    }
    case Kind::Boolean: {
      const auto* b = node.as_boolean();
      if (!b) return what + " must be a boolean (true or false)" + got;
      out = b->get();
      return {};
    }
    case Kind::Text: {
      const auto* s = node.as_string();
      if (!s) return what + " must be a string" + got;
      out = s->get();
      return {};
    }
    case Kind::Choice: {
      const auto* s = node.as_string();
      if (!s) return what + " must be one of " + one_of(choices) + got;
      if (std::find(choices.begin(), choices.end(), s->get()) == choices.end())
        return what + " must be one of " + one_of(choices) + ", got " + quoted(s->get()) +
               did_you_mean(s->get(), choices, true);
      out = s->get();
      return {};
    }
    case Kind::LayerList: {
      const auto* a = node.as_array();
      if (!a) return what + " must be an array of layer names, e.g. [\"clumps\", \"cracks\"]" + got;
      std::vector<std::string> names;
      for (const toml::node& el : *a) {
        const auto* s = el.as_string();
        if (!s) return what + " must hold only strings (layer names), got " + toml_type_name(el);
        names.push_back(s->get());
      }
      if (const std::string problem = check_layer_names(names); !problem.empty()) return what + " " + problem;
      out = std::move(names);
      return {};
    }
  }
  return {};
}

std::string value_text(const Value& v) {
  if (const auto* i = std::get_if<std::int64_t>(&v)) return std::to_string(*i);
  if (const auto* d = std::get_if<double>(&v)) return toml_float_text(*d);
  if (const auto* b = std::get_if<bool>(&v)) return *b ? "true" : "false";
  if (const auto* s = std::get_if<std::string>(&v)) return toml_string(*s);
  std::string s = "[";
  for (const std::string& n : std::get<std::vector<std::string>>(v))
    s += (s.size() > 1 ? ", " : "") + toml_string(n);
  return s + "]";
}

const char* kind_name(Kind k) {
  switch (k) {
    case Kind::Integer: return "integer";
    case Kind::Real: return "float";
    case Kind::Boolean: return "boolean";
    case Kind::Text:
    case Kind::Choice: return "string";
    case Kind::LayerList: return "array of strings";
  }
  return "?";
}

// ---------------------------------------------------------------------------------------------
// [render]

struct RenderKey {
  std::string name;
  Kind kind;
  Range range;
  std::string doc;
  std::function<void(RenderScenario&, const Value&)> set;
  std::function<Value(const RenderScenario&)> get;
};

#define BPM2D_RENDER(member, T)                                                                          \
  [](RenderScenario& r, const Value& v) { r.member = static_cast<decltype(r.member)>(std::get<T>(v)); }, \
      [](const RenderScenario& r) { return Value{static_cast<T>(r.member)}; }

const std::vector<RenderKey>& render_keys() {
  static const std::vector<RenderKey> t{
      {"width", Kind::Integer, even_in(16, 3840), "image width (px), captures and videos",
       BPM2D_RENDER(width, std::int64_t)},
      {"height", Kind::Integer, even_in(16, 2160), "image height (px)", BPM2D_RENDER(height, std::int64_t)},
      {"layers",
       Kind::LayerList,
       {},
       "layers drawn unless an event names its own",
       BPM2D_RENDER(layers, std::vector<std::string>)},
      {"fps", Kind::Integer, closed(1, 240), "video frame rate", BPM2D_RENDER(fps, std::int64_t)},
      {"crack_by_kind",
       Kind::Boolean,
       {},
       "colour cracks by contact kind instead of tension/shear",
       BPM2D_RENDER(crack_by_kind, bool)},
      {"inset", Kind::Boolean, {}, "stress-strain and crack-count inset", BPM2D_RENDER(inset, bool)},
      {"panel",
       Kind::Boolean,
       {},
       "ImGui state panel in captures and videos (always on in live.png)",
       BPM2D_RENDER(panel, bool)},
      {"video_every_strain", Kind::Real, open_closed(0, 0.5),
       "default video frame spacing in axial strain (1e-4 = 0.01 %)",
       BPM2D_RENDER(video_every_strain, double)},
  };
  return t;
}
#undef BPM2D_RENDER

// ---------------------------------------------------------------------------------------------
// [[timeline]] events

enum class Role { Trigger, Action, Parameter };

struct EventKey {
  std::string name;
  Kind kind;
  Role role;
  Range range;
  std::vector<std::string> choices;
  std::string doc;
  std::vector<ActionKind> used_by;  ///< Parameter: the actions that take it
  std::vector<ActionKind> required_by;
  TriggerKind trigger = TriggerKind::Step;  ///< Role::Trigger
  std::function<void(TimelineEvent&, const Value&)> set;
  std::function<std::optional<Value>(const TimelineEvent&)> get;  ///< nullopt: not written
};

std::vector<std::string> action_names() {
  std::vector<std::string> v;
  for (ActionKind a : all_actions()) v.emplace_back(action_name(a));
  return v;
}
std::vector<std::string> at_names() {
  std::vector<std::string> v;
  for (AtPoint a : all_at_points()) v.emplace_back(at_name(a));
  return v;
}

EventKey trigger_int(TriggerKind k, Range r, std::string doc) {
  EventKey e{trigger_key(k), Kind::Integer, Role::Trigger, r, {}, std::move(doc), {}, {}, k, {}, {}};
  e.set = [k](TimelineEvent& ev, const Value& v) {
    ev.trigger = k;
    ev.count = std::get<std::int64_t>(v);
  };
  e.get = [k](const TimelineEvent& ev) -> std::optional<Value> {
    if (ev.trigger != k) return std::nullopt;
    return Value{ev.count};
  };
  return e;
}
EventKey trigger_real(TriggerKind k, Range r, std::string doc) {
  EventKey e{trigger_key(k), Kind::Real, Role::Trigger, r, {}, std::move(doc), {}, {}, k, {}, {}};
  e.set = [k](TimelineEvent& ev, const Value& v) {
    ev.trigger = k;
    ev.value = std::get<double>(v);
  };
  e.get = [k](const TimelineEvent& ev) -> std::optional<Value> {
    if (ev.trigger != k) return std::nullopt;
    return Value{ev.value};
  };
  return e;
}

const std::vector<EventKey>& event_keys() {
  using A = ActionKind;
  static const std::vector<EventKey> t = [] {
    std::vector<EventKey> t;
    t.push_back(
        trigger_int(TriggerKind::Step, at_least(0), "live: the first sample at or after step N of the test"));
    t.push_back(
        trigger_real(TriggerKind::Strain, closed(0, 0.5),
                     "live: the first sample at or beyond axial strain x (a fraction: 1e-3 = 0.1 %)"));
    t.push_back(trigger_real(TriggerKind::StressFraction, open_closed(0, 1),
                             "retrospective: the first pre-peak sample at or above f x the peak strength"));
    {
      EventKey e{"at",
                 Kind::Choice,
                 Role::Trigger,
                 {},
                 at_names(),
                 "retrospective: the sample of \"crack_initiation\" (2 % of the cracks at peak, as in "
                 "summary.json), \"crack_damage\" or \"peak\"",
                 {},
                 {},
                 TriggerKind::At,
                 {},
                 {}};
      e.set = [](TimelineEvent& ev, const Value& v) {
        ev.trigger = TriggerKind::At;
        for (AtPoint a : all_at_points())
          if (std::get<std::string>(v) == at_name(a)) ev.at = a;
      };
      e.get = [](const TimelineEvent& ev) -> std::optional<Value> {
        if (ev.trigger != TriggerKind::At) return std::nullopt;
        return Value{std::string(at_name(ev.at))};
      };
      t.push_back(std::move(e));
    }
    t.push_back(trigger_real(TriggerKind::PostPeak, open_open(0, 1),
                             "live: beyond the running peak's strain, stress below f x the running peak"));
    t.push_back(
        trigger_int(TriggerKind::Cracks, at_least(1), "live: the first sample with at least N cracks"));
    t.push_back(trigger_real(TriggerKind::EveryStrain, open_closed(0, 0.5),
                             "live, repeating: at axial strain 0, x, 2x, ...; for video_start: its frame "
                             "spacing instead (then another key is the trigger)"));
    {
      EventKey e{"action", Kind::Choice,      Role::Action, {}, action_names(), "what the event does", {},
                 {},       TriggerKind::Step, {},           {}};
      e.set = [](TimelineEvent& ev, const Value& v) {
        for (ActionKind a : all_actions())
          if (std::get<std::string>(v) == action_name(a)) ev.action = a;
      };
      e.get = [](const TimelineEvent& ev) -> std::optional<Value> {
        return Value{std::string(action_name(ev.action))};
      };
      t.push_back(std::move(e));
    }
    const auto param = [&t](std::string name, Kind kind, Range r, std::string doc, std::vector<A> used,
                            std::vector<A> required, auto set, auto get) {
      EventKey e{std::move(name),
                 kind,
                 Role::Parameter,
                 r,
                 {},
                 std::move(doc),
                 std::move(used),
                 std::move(required),
                 TriggerKind::Step,
                 set,
                 get};
      t.push_back(std::move(e));
    };
    param(
        "file", Kind::Text, {},
        "output file in the output folder (.png, .mp4, .vtp); {n} (occurrence, 0001...) and {step} are "
        "replaced; video_stop: which video (default: all)",
        {A::Capture, A::VideoStart, A::VideoStop, A::Vtk}, {A::Capture, A::VideoStart, A::Vtk},
        [](TimelineEvent& ev, const Value& v) { ev.file = std::get<std::string>(v); },
        [](const TimelineEvent& ev) -> std::optional<Value> {
          if (ev.action == A::VideoStop && ev.file.empty()) return std::nullopt;
          return Value{ev.file};
        });
    param(
        "layers", Kind::LayerList, {}, "layers of this capture or video (default: render.layers)",
        {A::Capture, A::VideoStart}, {},
        [](TimelineEvent& ev, const Value& v) { ev.layers = std::get<std::vector<std::string>>(v); },
        [](const TimelineEvent& ev) -> std::optional<Value> {
          if (!ev.layers) return std::nullopt;
          return Value{*ev.layers};
        });
    param(
        "width", Kind::Integer, even_in(16, 3840), "image width of this capture or video (px)",
        {A::Capture, A::VideoStart}, {},
        [](TimelineEvent& ev, const Value& v) { ev.width = static_cast<int>(std::get<std::int64_t>(v)); },
        [](const TimelineEvent& ev) -> std::optional<Value> {
          if (!ev.width) return std::nullopt;
          return Value{static_cast<std::int64_t>(*ev.width)};
        });
    param(
        "height", Kind::Integer, even_in(16, 2160), "image height of this capture or video (px)",
        {A::Capture, A::VideoStart}, {},
        [](TimelineEvent& ev, const Value& v) { ev.height = static_cast<int>(std::get<std::int64_t>(v)); },
        [](const TimelineEvent& ev) -> std::optional<Value> {
          if (!ev.height) return std::nullopt;
          return Value{static_cast<std::int64_t>(*ev.height)};
        });
    param(
        "platen_velocity_m_s", Kind::Real, closed(-1, 1),
        "set_velocity: each platen's speed (m/s); 0 holds, negative unloads", {A::SetVelocity},
        {A::SetVelocity}, [](TimelineEvent& ev, const Value& v) { ev.platen_velocity = std::get<double>(v); },
        [](const TimelineEvent& ev) -> std::optional<Value> { return Value{ev.platen_velocity}; });
    param(
        "text", Kind::Text, {}, "print: the line (after the step, strain, stress and crack count)",
        {A::Print}, {A::Print}, [](TimelineEvent& ev, const Value& v) { ev.text = std::get<std::string>(v); },
        [](const TimelineEvent& ev) -> std::optional<Value> { return Value{ev.text}; });
    {
      EventKey e{"button",
                 Kind::Choice,
                 Role::Parameter,
                 {},
                 layer_names(),
                 "click (`bpm2d live`): the panel button, a layer name",
                 {A::Click},
                 {A::Click},
                 TriggerKind::Step,
                 {},
                 {}};
      e.set = [](TimelineEvent& ev, const Value& v) { ev.button = std::get<std::string>(v); };
      e.get = [](const TimelineEvent& ev) -> std::optional<Value> { return Value{ev.button}; };
      t.push_back(std::move(e));
    }
    return t;
  }();
  return t;
}

const EventKey* find_event_key(const std::string& name) {
  for (const EventKey& k : event_keys())
    if (k.name == name) return &k;
  return nullptr;
}

std::vector<std::string> event_key_names() {
  std::vector<std::string> v;
  for (const EventKey& k : event_keys()) v.push_back(k.name);
  return v;
}

std::string trigger_list() {
  std::string s;
  for (TriggerKind k : all_triggers()) s += (s.empty() ? "" : ", ") + std::string(trigger_key(k));
  return s;
}

std::string params_of(ActionKind a) {
  std::string s;
  for (const EventKey& k : event_keys())
    if (k.role == Role::Parameter && std::find(k.used_by.begin(), k.used_by.end(), a) != k.used_by.end())
      s += (s.empty() ? "" : ", ") + k.name;
  if (a == ActionKind::VideoStart) s += ", every_strain";
  return s.empty() ? "no parameters" : s;
}

const char* extension_of(ActionKind a) {
  switch (a) {
    case ActionKind::Capture: return ".png";
    case ActionKind::VideoStart:
    case ActionKind::VideoStop: return ".mp4";
    case ActionKind::Vtk: return ".vtp";
    default: return nullptr;
  }
}

class TimelineReader {
 public:
  TimelineReader(Scenario& s, std::vector<ScenarioIssue>& issues) : s_(s), issues_(issues) {}

  void read_render(const toml::key& key, const toml::node& node) {
    const toml::table* t = node.as_table();
    if (!t)
      return issue(place_of(key.source()),
                   "key 'render' must be a table (a [render] section), got " + toml_type_name(node));
    std::vector<std::string> names;
    for (const RenderKey& k : render_keys()) names.push_back("render." + k.name);
    for (const auto& [k, v] : *t) {
      const std::string name(k.str());
      const auto it = std::find_if(render_keys().begin(), render_keys().end(),
                                   [&](const RenderKey& rk) { return rk.name == name; });
      if (it == render_keys().end()) {
        const std::string dym = did_you_mean("render." + name, names, false);
        issue(place_of(k.source()),
              "unknown key 'render." + name + "'" + (dym.empty() ? " (`bpm2d keys` lists them all)" : dym));
        continue;
      }
      Value value;
      const std::string problem = read_value(it->kind, it->range, {}, "key 'render." + name + "'", v, value);
      if (!problem.empty()) {
        issue(place_of(it->kind == Kind::Integer || it->kind == Kind::Real ? v.source() : k.source()),
              problem);
        continue;
      }
      it->set(s_.render, value);
    }
  }

  void read_timeline(const toml::key& key, const toml::node& node) {
    const toml::array* a = node.as_array();
    if (!a)
      return issue(
          place_of(key.source()),
          "key 'timeline' must be an array of tables ([[timeline]] sections), got " + toml_type_name(node));
    std::size_t i = 0;
    for (const toml::node& el : *a) {
      ++i;
      const toml::table* t = el.as_table();
      if (!t) {
        issue(place_of(el.source()),
              "timeline[" + std::to_string(i) + "] must be a table, got " + toml_type_name(el));
        continue;
      }
      read_event(i, *t);
    }
  }

 private:
  Scenario& s_;
  std::vector<ScenarioIssue>& issues_;

  void issue(SourcePlace p, std::string m) { issues_.push_back({p, std::move(m)}); }

  void read_event(std::size_t index, const toml::table& t) {
    const std::string ev_name = "timeline[" + std::to_string(index) + "]";
    const SourcePlace at_table = place_of(t.source());
    TimelineEvent ev;
    ev.line = at_table.line;
    ev.column = at_table.column;
    bool ok = true;

    // The action first: it decides what every_strain means and which parameters are allowed.
    std::optional<ActionKind> action;
    SourcePlace action_place = at_table;
    if (const toml::node* an = t.get("action")) {
      const EventKey& k = *find_event_key("action");
      Value v;
      const std::string problem =
          read_value(k.kind, k.range, k.choices, "key '" + ev_name + ".action'", *an, v);
      action_place = place_of(an->source());
      if (!problem.empty()) {
        issue(action_place, problem);
        ok = false;
      } else {
        k.set(ev, v);
        action = ev.action;
      }
    } else {
      issue(at_table, ev_name + " needs 'action' (one of " + one_of(action_names()) + ")");
      ok = false;
    }

    struct Given {
      std::string name;
      SourcePlace place;
      const EventKey* key;
      Value value;
    };
    std::vector<Given> triggers;
    for (const auto& [key, node] : t) {
      std::string name(key.str());
      if (name == "action") continue;
      const SourcePlace at_key = place_of(key.source());
      const std::string what = "key '" + ev_name + "." + name + "'";
      const EventKey* k = find_event_key(name);
      if (!k) {
        const std::string dym = did_you_mean(name, event_key_names(), false);
        issue(at_key, "unknown " + what + (dym.empty() ? " (`bpm2d keys` lists them all)" : dym));
        ok = false;
        continue;
      }
      const bool spacing = k->role == Role::Trigger && k->trigger == TriggerKind::EveryStrain && action &&
                           *action == ActionKind::VideoStart;
      if (k->role == Role::Parameter && action &&
          std::find(k->used_by.begin(), k->used_by.end(), *action) == k->used_by.end()) {
        issue(at_key, what + " is not used by action " + quoted(action_name(*action)) + " (it takes " +
                          params_of(*action) + ")");
        ok = false;
        continue;
      }
      Value v;
      const std::string problem = read_value(k->kind, k->range, k->choices, what, node, v);
      if (!problem.empty()) {
        issue(k->kind == Kind::Integer || k->kind == Kind::Real ? place_of(node.source()) : at_key, problem);
        ok = false;
        continue;
      }
      if (spacing) {
        ev.every_strain = std::get<double>(v);
        continue;
      }
      if (k->role == Role::Trigger)
        triggers.push_back({name, at_key, k, v});  // set below, once the file order is known
      else
        k->set(ev, v);
    }
    // toml++ iterates a table in key order: sort the triggers back into file order, so that a
    // second trigger is the one written second.
    std::sort(triggers.begin(), triggers.end(), [](const Given& a, const Given& b) {
      return a.place.line != b.place.line ? a.place.line < b.place.line : a.place.column < b.place.column;
    });
    if (!triggers.empty()) triggers[0].key->set(ev, triggers[0].value);

    if (triggers.empty()) {
      issue(at_table, ev_name + " needs a trigger: exactly one of " + trigger_list() +
                          (action && *action == ActionKind::VideoStart
                               ? " (every_strain of a video_start is its frame spacing, not its trigger)"
                               : ""));
      ok = false;
    } else if (triggers.size() > 1) {
      issue(triggers[1].place, "key '" + ev_name + "." + triggers[1].name + "' is a second trigger (" +
                                   ev_name + " already has '" + triggers[0].name + "'): give exactly one");
      ok = false;
    }
    if (!ok || !action) return;

    for (const EventKey& k : event_keys()) {
      if (std::find(k.required_by.begin(), k.required_by.end(), *action) == k.required_by.end()) continue;
      if (!t.contains(k.name)) {
        issue(action_place, ev_name + ": action " + quoted(action_name(*action)) + " needs '" + k.name + "'");
        ok = false;
      }
    }
    if (!ok) return;
    const bool repeating = ev.trigger == TriggerKind::EveryStrain;
    if (const char* ext = extension_of(*action);
        ext && (*action != ActionKind::VideoStop || !ev.file.empty())) {
      // A repeating video_start would start the same video again: only one file per video.
      if (const std::string p =
              check_output_file(ev.file, ext, repeating && *action != ActionKind::VideoStart);
          !p.empty()) {
        const toml::node* fn = t.get("file");
        issue(fn ? place_of(fn->source()) : action_place, "key '" + ev_name + ".file' " + p);
        return;
      }
    }
    if (repeating && (*action == ActionKind::VideoStart || *action == ActionKind::VideoStop ||
                      steers_loading(*action) || *action == ActionKind::Click)) {
      issue(triggers[0].place, "key '" + ev_name + ".every_strain' repeats; action " +
                                   quoted(action_name(*action)) +
                                   " cannot repeat (use it with capture, vtk or print)");
      return;
    }
    if (is_retrospective(ev.trigger) && steers_loading(*action)) {
      issue(triggers[0].place,
            "key '" + ev_name + "." + triggers[0].name + "' is only known once the test has ended; action " +
                quoted(action_name(*action)) +
                " changes the loading, so it needs a live trigger (step, strain, post_peak, cracks)");
      return;
    }
    s_.timeline.push_back(std::move(ev));
  }
};

}  // namespace

// ---------------------------------------------------------------------------------------------
// Public

const std::vector<std::string>& render_root_names() {
  static const std::vector<std::string> v{"render", "timeline"};
  return v;
}

bool is_render_root(std::string_view name) { return name == "render" || name == "timeline"; }

std::string check_output_file(const std::string& file, const char* extension, bool repeating) {
  if (file.empty()) return "must not be empty";
  if (file.front() == '/') return "must be relative to the output folder, got " + quoted(file);
  std::size_t start = 0;
  while (start <= file.size()) {
    const std::size_t end = std::min(file.find('/', start), file.size());
    if (file.compare(start, end - start, "..") == 0)
      return "must stay inside the output folder (no '..'), got " + quoted(file);
    start = end + 1;
  }
  for (const char c : file)
    if (static_cast<unsigned char>(c) < 0x20 || c == '\\') return "holds a control character or '\\'";
  const std::string ext(extension);
  if (file.size() <= ext.size() || lower(file.substr(file.size() - ext.size())) != ext)
    return "must end in " + ext + ", got " + quoted(file);
  if (repeating && file.find("{n}") == std::string::npos && file.find("{step}") == std::string::npos)
    return "repeats (every_strain), so it needs {n} or {step} in its name, got " + quoted(file);
  return {};
}

std::string check_layer_names(const std::vector<std::string>& names) {
  const std::vector<std::string> valid = layer_names();
  for (const std::string& n : names) {
    if (std::find(valid.begin(), valid.end(), n) != valid.end()) continue;
    return "holds an unknown layer " + quoted(n) + " (layers: " + one_of(valid) + ")" +
           did_you_mean(n, valid, true);
  }
  return {};
}

void read_render_and_timeline(const toml::table& root, Scenario& s, std::vector<ScenarioIssue>& issues) {
  TimelineReader reader(s, issues);
  for (const auto& [key, node] : root) {
    if (key.str() == "render") reader.read_render(key, node);
    if (key.str() == "timeline") reader.read_timeline(key, node);
  }
}

std::string render_and_timeline_to_toml(const Scenario& s) {
  std::ostringstream out;
  out << "\n[render]\n";
  for (const RenderKey& k : render_keys())
    out << k.name << " = " << value_text(k.get(s.render)) << "  # " << k.doc << "\n";
  for (const TimelineEvent& ev : s.timeline) {
    out << "\n[[timeline]]\n";
    for (const EventKey& k : event_keys()) {
      if (k.role == Role::Parameter &&
          std::find(k.used_by.begin(), k.used_by.end(), ev.action) == k.used_by.end())
        continue;
      if (const std::optional<Value> v = k.get(ev)) out << k.name << " = " << value_text(*v) << "\n";
    }
    if (ev.action == ActionKind::VideoStart && ev.every_strain)
      out << "every_strain = " << toml_float_text(*ev.every_strain) << "  # frame spacing\n";
  }
  return out.str();
}

std::string render_and_timeline_keys_markdown() {
  std::ostringstream md;
  const RenderScenario defaults;
  md << "\n### [render]\n\n| key | type | default | allowed | description |\n|---|---|---|---|---|\n";
  for (const RenderKey& k : render_keys())
    md << "| `render." << k.name << "` | " << kind_name(k.kind) << " | `" << value_text(k.get(defaults))
       << "` | "
       << (k.kind == Kind::LayerList ? one_of(layer_names())
           : k.kind == Kind::Boolean ? "true, false"
                                     : k.range.text())
       << " | " << k.doc << " |\n";
  md << "\n### [[timeline]] events: exactly one trigger, an action and its parameters\n\n"
     << "| key | role | type | allowed | used by | description |\n|---|---|---|---|---|---|\n";
  for (const EventKey& k : event_keys()) {
    std::string allowed = !k.choices.empty()          ? one_of(k.choices)
                          : k.kind == Kind::LayerList ? "layer names"
                          : k.kind == Kind::Text      ? "text"
                                                      : k.range.text();
    std::string used;
    for (ActionKind a : k.used_by) {
      const bool req = std::find(k.required_by.begin(), k.required_by.end(), a) != k.required_by.end();
      used += (used.empty() ? "" : ", ") + std::string(action_name(a)) + (req ? " (required)" : "");
    }
    if (k.role == Role::Trigger && k.trigger == TriggerKind::EveryStrain)
      used = "video_start (frame spacing)";
    const char* role = k.role == Role::Trigger ? "trigger" : k.role == Role::Action ? "action" : "parameter";
    std::string doc = k.doc;
    for (char& c : allowed)
      if (c == '|') c = '/';
    md << "| `" << k.name << "` | " << role << " | " << kind_name(k.kind) << " | " << allowed << " | " << used
       << " | " << doc << " |\n";
  }
  return md.str();
}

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
           did_you_mean(cmd, cmds, false);
  }
  return {};
}

}  // namespace bpm2d
