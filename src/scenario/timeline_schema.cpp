// The [[timeline]] events of a scenario file. An event is a table of its own kind: exactly one
// trigger key, an `action`, and the parameters that action takes; each value is read by the key
// engine (key_table.h) as the scenario's keys are, so messages have one form: "file:line:col: key
// 'timeline[3].width' must be in [16, 3840], even, got 17". Events are named timeline[N], 1-based
// in file order.
#include "scenario/timeline_schema.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <functional>
#include <optional>
#include <sstream>
#include <variant>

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

using schema::at_least;
using schema::between;
using schema::Kind;
using schema::Range;
using schema::Value;

std::vector<std::string> layer_names() {
  std::vector<std::string> v;
  for (Layer l : all_layers()) v.emplace_back(layer_name(l));
  return v;
}

// ---------------------------------------------------------------------------------------------
// [[timeline]] events

enum class Role { Trigger, Action, Parameter };

/// A key of an event: what the engine reads (its name is its path), and its role in the event.
struct EventKey : schema::KeyInfo {
  Role role = Role::Parameter;
  std::vector<ActionKind> used_by;  ///< Parameter: the actions that take it
  std::vector<ActionKind> required_by;
  TriggerKind trigger = TriggerKind::Step;  ///< Role::Trigger
  std::function<void(TimelineEvent&, const Value&)> set;
  std::function<std::optional<Value>(const TimelineEvent&)> get;  ///< nullopt: not written
};

EventKey event_key(std::string name, Kind kind, Role role, Range range, std::vector<std::string> choices,
                   std::string doc, std::vector<ActionKind> used_by, std::vector<ActionKind> required_by,
                   TriggerKind trigger, std::function<void(TimelineEvent&, const Value&)> set,
                   std::function<std::optional<Value>(const TimelineEvent&)> get) {
  EventKey e;
  e.path = std::move(name);
  e.kind = kind;
  e.unit = kind == Kind::Integer || kind == Kind::Real ? "-" : "";
  e.range = range;
  e.choices = std::move(choices);
  e.doc = std::move(doc);
  if (kind == Kind::TextList) {
    e.check = [](const Value& v) { return check_layer_names(std::get<std::vector<std::string>>(v)); };
    e.hint = "layer names, e.g. [\"clumps\", \"cracks\"]";
    e.allowed_text = "layer names";
  }
  e.role = role;
  e.used_by = std::move(used_by);
  e.required_by = std::move(required_by);
  e.trigger = trigger;
  e.set = std::move(set);
  e.get = std::move(get);
  return e;
}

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
  EventKey e =
      event_key(trigger_key(k), Kind::Integer, Role::Trigger, r, {}, std::move(doc), {}, {}, k, {}, {});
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
  EventKey e = event_key(trigger_key(k), Kind::Real, Role::Trigger, r, {}, std::move(doc), {}, {}, k, {}, {});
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
        trigger_real(TriggerKind::Strain, between('[', 0, 0.5, ']'),
                     "live: the first sample at or beyond axial strain x (a fraction: 1e-3 = 0.1 %)"));
    t.push_back(trigger_real(TriggerKind::StressFraction, between('(', 0, 1, ']'),
                             "retrospective: the first pre-peak sample at or above f x the peak strength"));
    {
      EventKey e =
          event_key("at", Kind::Choice, Role::Trigger, {}, at_names(),
                    "retrospective: the sample of \"crack_initiation\" (2 % of the cracks at peak, as in "
                    "summary.json), \"crack_damage\" or \"peak\"",
                    {}, {}, TriggerKind::At, {}, {});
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
    t.push_back(trigger_real(TriggerKind::PostPeak, between('(', 0, 1, ')'),
                             "live: beyond the running peak's strain, stress below f x the running peak"));
    t.push_back(
        trigger_int(TriggerKind::Cracks, at_least(1), "live: the first sample with at least N cracks"));
    t.push_back(trigger_real(TriggerKind::EveryStrain, between('(', 0, 0.5, ']'),
                             "live, repeating: at axial strain 0, x, 2x, ...; for video_start: its frame "
                             "spacing instead (then another key is the trigger)"));
    {
      EventKey e = event_key("action", Kind::Choice, Role::Action, {}, action_names(), "what the event does",
                             {}, {}, TriggerKind::Step, {}, {});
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
      EventKey e = event_key(std::move(name), kind, Role::Parameter, r, {}, std::move(doc), std::move(used),
                             std::move(required), TriggerKind::Step, set, get);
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
        "layers", Kind::TextList, {}, "layers of this capture or video (default: render.layers)",
        {A::Capture, A::VideoStart}, {},
        [](TimelineEvent& ev, const Value& v) { ev.layers = std::get<std::vector<std::string>>(v); },
        [](const TimelineEvent& ev) -> std::optional<Value> {
          if (!ev.layers) return std::nullopt;
          return Value{*ev.layers};
        });
    param(
        "width", Kind::Integer, schema::even_between(16, 3840), "image width of this capture or video (px)",
        {A::Capture, A::VideoStart}, {},
        [](TimelineEvent& ev, const Value& v) { ev.width = static_cast<int>(std::get<std::int64_t>(v)); },
        [](const TimelineEvent& ev) -> std::optional<Value> {
          if (!ev.width) return std::nullopt;
          return Value{static_cast<std::int64_t>(*ev.width)};
        });
    param(
        "height", Kind::Integer, schema::even_between(16, 2160), "image height of this capture or video (px)",
        {A::Capture, A::VideoStart}, {},
        [](TimelineEvent& ev, const Value& v) { ev.height = static_cast<int>(std::get<std::int64_t>(v)); },
        [](const TimelineEvent& ev) -> std::optional<Value> {
          if (!ev.height) return std::nullopt;
          return Value{static_cast<std::int64_t>(*ev.height)};
        });
    param(
        "platen_velocity_m_s", Kind::Real, between('[', -1, 1, ']'),
        "set_velocity: each platen's speed (m/s); 0 holds, negative unloads", {A::SetVelocity},
        {A::SetVelocity}, [](TimelineEvent& ev, const Value& v) { ev.platen_velocity = std::get<double>(v); },
        [](const TimelineEvent& ev) -> std::optional<Value> { return Value{ev.platen_velocity}; });
    param(
        "text", Kind::Text, {}, "print: the line (after the step, strain, stress and crack count)",
        {A::Print}, {A::Print}, [](TimelineEvent& ev, const Value& v) { ev.text = std::get<std::string>(v); },
        [](const TimelineEvent& ev) -> std::optional<Value> { return Value{ev.text}; });
    {
      EventKey e = event_key("button", Kind::Choice, Role::Parameter, {}, layer_names(),
                             "click (`bpm2d live`): the panel button, a layer name", {A::Click}, {A::Click},
                             TriggerKind::Step, {}, {});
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
    if (k.name() == name) return &k;
  return nullptr;
}

std::vector<std::string> event_key_names() {
  std::vector<std::string> v;
  for (const EventKey& k : event_keys()) v.push_back(k.name());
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
      s += (s.empty() ? "" : ", ") + k.name();
  if (a == ActionKind::VideoStart) s += ", every_strain";
  return s.empty() ? "no parameters" : s;
}

class TimelineReader {
 public:
  TimelineReader(std::vector<TimelineEvent>& timeline, std::vector<ScenarioIssue>& issues)
      : timeline_(timeline), issues_(issues) {}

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
  std::vector<TimelineEvent>& timeline_;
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
      action_place = place_of(an->source());
      const std::size_t before = issues_.size();
      for (const auto& [key, node] : t) {
        if (key.str() != "action") continue;
        if (const std::optional<Value> v =
                schema::read_value(k, nullptr, ev_name + ".action", key, node, issues_)) {
          k.set(ev, *v);
          action = ev.action;
        }
      }
      ok = issues_.size() == before;
    } else {
      issue(at_table, ev_name + " needs 'action' (one of " + quoted_list(action_names()) + ")");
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
        const std::string dym = did_you_mean(name, event_key_names(), '\'');
        issue(at_key, "unknown " + what + (dym.empty() ? " (`bpm2d keys` lists them all)" : dym));
        ok = false;
        continue;
      }
      const bool spacing = k->role == Role::Trigger && k->trigger == TriggerKind::EveryStrain && action &&
                           *action == ActionKind::VideoStart;
      if (k->role == Role::Parameter && action &&
          std::find(k->used_by.begin(), k->used_by.end(), *action) == k->used_by.end()) {
        issue(at_key, what + " is not used by action " + in_quotes(action_name(*action)) + " (it takes " +
                          params_of(*action) + ")");
        ok = false;
        continue;
      }
      const std::optional<Value> read =
          schema::read_value(*k, nullptr, ev_name + "." + name, key, node, issues_);
      if (!read) {
        ok = false;
        continue;
      }
      const Value& v = *read;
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
      if (!t.contains(k.name())) {
        issue(action_place,
              ev_name + ": action " + in_quotes(action_name(*action)) + " needs '" + k.name() + "'");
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
                                   in_quotes(action_name(*action)) +
                                   " cannot repeat (use it with capture, vtk or print)");
      return;
    }
    if (is_retrospective(ev.trigger) && steers_loading(*action)) {
      issue(triggers[0].place,
            "key '" + ev_name + "." + triggers[0].name + "' is only known once the test has ended; action " +
                in_quotes(action_name(*action)) +
                " changes the loading, so it needs a live trigger (step, strain, post_peak, cracks)");
      return;
    }
    timeline_.push_back(std::move(ev));
  }
};

}  // namespace

// ---------------------------------------------------------------------------------------------
// Public

const char* extension_of(ActionKind a) {
  switch (a) {
    case ActionKind::Capture: return ".png";
    case ActionKind::VideoStart:
    case ActionKind::VideoStop: return ".mp4";
    case ActionKind::Vtk: return ".vtp";
    default: return nullptr;
  }
}

std::string check_output_file(const std::string& file, const char* extension, bool repeating) {
  if (file.empty()) return "must not be empty";
  if (file.front() == '/') return "must be relative to the output folder, got " + in_quotes(file);
  std::size_t start = 0;
  while (start <= file.size()) {
    const std::size_t end = std::min(file.find('/', start), file.size());
    if (file.compare(start, end - start, "..") == 0)
      return "must stay inside the output folder (no '..'), got " + in_quotes(file);
    start = end + 1;
  }
  for (const char c : file)
    if (static_cast<unsigned char>(c) < 0x20 || c == '\\') return "holds a control character or '\\'";
  const std::string ext(extension);
  if (file.size() <= ext.size() || lower(file.substr(file.size() - ext.size())) != ext)
    return "must end in " + ext + ", got " + in_quotes(file);
  if (repeating && file.find("{n}") == std::string::npos && file.find("{step}") == std::string::npos)
    return "repeats (every_strain), so it needs {n} or {step} in its name, got " + in_quotes(file);
  return {};
}

std::string check_layer_names(const std::vector<std::string>& names) {
  const std::vector<std::string> valid = layer_names();
  for (const std::string& n : names) {
    if (std::find(valid.begin(), valid.end(), n) != valid.end()) continue;
    return "holds an unknown layer " + in_quotes(n) + " (layers: " + quoted_list(valid) + ")" +
           did_you_mean(n, valid, '"');
  }
  return {};
}

std::string layer_names_text() { return quoted_list(layer_names()); }

void read_timeline(const toml::table& root, std::vector<TimelineEvent>& timeline,
                   std::vector<ScenarioIssue>& issues) {
  TimelineReader reader(timeline, issues);
  for (const auto& [key, node] : root) {
    if (key.str() == "timeline") reader.read_timeline(key, node);
  }
}

std::string timeline_to_toml(const std::vector<TimelineEvent>& timeline) {
  std::ostringstream out;
  for (const TimelineEvent& ev : timeline) {
    out << "\n[[timeline]]\n";
    for (const EventKey& k : event_keys()) {
      if (k.role == Role::Parameter &&
          std::find(k.used_by.begin(), k.used_by.end(), ev.action) == k.used_by.end())
        continue;
      if (const std::optional<Value> v = k.get(ev))
        out << k.name() << " = " << schema::value_text(k, *v) << "\n";
    }
    if (ev.action == ActionKind::VideoStart && ev.every_strain)
      out << "every_strain = " << toml_float_text(*ev.every_strain) << "  # frame spacing\n";
  }
  return out.str();
}

std::string timeline_keys_markdown() {
  std::ostringstream md;
  md << "\n### [[timeline]] events: exactly one trigger, an action and its parameters\n\n"
     << "| key | role | type | allowed | used by | description |\n|---|---|---|---|---|---|\n";
  for (const EventKey& k : event_keys()) {
    const std::string allowed = k.kind == Kind::Text ? "text" : schema::allowed_values(k);
    std::string used;
    for (ActionKind a : k.used_by) {
      const bool req = std::find(k.required_by.begin(), k.required_by.end(), a) != k.required_by.end();
      used += (used.empty() ? "" : ", ") + std::string(action_name(a)) + (req ? " (required)" : "");
    }
    if (k.role == Role::Trigger && k.trigger == TriggerKind::EveryStrain)
      used = "video_start (frame spacing)";
    const char* role = k.role == Role::Trigger ? "trigger" : k.role == Role::Action ? "action" : "parameter";
    md << "| `" << k.name() << "` | " << role << " | " << schema::type_text(k) << " | "
       << schema::markdown_cell(allowed) << " | " << used << " | " << schema::markdown_cell(k.doc) << " |\n";
  }
  return md.str();
}

}  // namespace bpm2d
