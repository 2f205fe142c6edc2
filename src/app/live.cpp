#include "app/live.h"

#include <chrono>
#include <condition_variable>
#include <deque>
#include <iostream>
#include <mutex>
#include <thread>

#include "render/renderer.h"
#include "scenario/timeline_schema.h"

namespace bpm2d {

struct LiveSession::Input {
  std::mutex m;
  std::condition_variable cv;
  std::deque<std::string> lines;
  bool eof = false;
};

namespace {

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string layer_list(unsigned mask) {
  std::string s;
  for (Layer l : all_layers()) {
    if (!(mask & l)) continue;
    if (!s.empty()) s += ',';
    s += layer_name(l);
  }
  return s.empty() ? "none" : s;
}

}  // namespace

LiveSession::LiveSession(const Scenario& s, TimelineDriver& driver, CaptureThread& capture,
                         std::function<void(const std::string&)> say)
    : s_(s), driver_(driver), capture_(capture), say_(std::move(say)), input_(std::make_shared<Input>()) {
  // The reader owns a reference to the queue, so it may outlive this session (it is detached).
  std::thread([in = input_] {
    std::string line;
    while (std::getline(std::cin, line)) {
      if (!line.empty() && line.back() == '\r') line.pop_back();
      std::lock_guard lk(in->m);
      in->lines.push_back(line);
      in->cv.notify_all();
    }
    std::lock_guard lk(in->m);
    in->eof = true;
    in->cv.notify_all();
  }).detach();
}

LiveSession::~LiveSession() = default;

void LiveSession::publish(const World& w, const char* state) {
  capture_.live_frame(std::make_shared<const Snapshot>(
      make_snapshot(w, driver_.series(), s_.name + "  [" + state + "]", test_label(s_.test.kind))));
  last_publish_ = now_s();
}

bool LiveSession::apply_pending(const World& w, const Sample& s, PlatenControl& c) {
  std::deque<std::string> lines;
  {
    std::lock_guard lk(input_->m);
    lines.swap(input_->lines);
  }
  bool changed = false;
  for (const std::string& line : lines) {
    if (line.find_first_not_of(" \t") == std::string::npos || line[line.find_first_not_of(" \t")] == '#')
      continue;
    LiveCommand cmd;
    if (const std::string problem = parse_live_command(line, cmd); !problem.empty()) {
      say_("live: error: " + problem + " (ignored)");
      continue;
    }
    changed = true;
    switch (cmd.kind) {
      case LiveCommand::Kind::Resume:
        paused_ = false;
        step_target_ = -1;
        say_("live: resumed at step " + std::to_string(s.step));
        break;
      case LiveCommand::Kind::Step:
        paused_ = false;
        step_target_ = s.step + cmd.steps;
        break;
      case LiveCommand::Kind::Quit:
        c.stop = true;
        c.stop_reason = "quit (live)";
        paused_ = false;
        say_("live: quit at step " + std::to_string(s.step));
        break;
      case LiveCommand::Kind::Layer:
        capture_.live_layer(parse_layer(cmd.layer), cmd.on);
        capture_.flush();
        say_("live: layers " + layer_list(capture_.live_layers()));
        break;
      case LiveCommand::Kind::Action:
        if (cmd.event.action == ActionKind::Pause) {
          paused_ = true;
          step_target_ = -1;
          say_("live: paused at step " + std::to_string(s.step));
          break;
        }
        if (cmd.event.action == ActionKind::Click) publish(w, paused_ ? "paused" : "running");
        driver_.perform(cmd.event, 1, w, s, c);
        if (cmd.event.action == ActionKind::Click) {
          capture_.flush();
          say_("live: clicked '" + cmd.event.button + "', layers " + layer_list(capture_.live_layers()));
        } else if (cmd.event.action == ActionKind::SetVelocity) {
          say_("live: platen velocity " + std::to_string(c.platen_velocity) + " m/s");
        } else if (cmd.event.action != ActionKind::Print) {
          say_(std::string("live: ") + action_name(cmd.event.action) +
               (cmd.event.file.empty() ? "" : " " + cmd.event.file));
        }
        break;
    }
  }
  return changed;
}

void LiveSession::on_sample(const World& w, const Sample& s, PlatenControl& c) {
  bool changed = apply_pending(w, s, c);
  if (driver_.take_pause_request()) {
    paused_ = true;
    changed = true;
    say_("live: paused by the timeline at step " + std::to_string(s.step));
  }
  if (step_target_ >= 0 && s.step >= step_target_) {
    paused_ = true;
    step_target_ = -1;
    changed = true;
    say_("live: paused at step " + std::to_string(s.step));
  }
  while (paused_ && !c.stop) {
    if (changed) publish(w, "paused");
    changed = false;
    std::unique_lock lk(input_->m);
    input_->cv.wait_for(lk, std::chrono::milliseconds(500),
                        [&] { return !input_->lines.empty() || input_->eof; });
    const bool eof = input_->eof && input_->lines.empty();
    lk.unlock();
    if (eof) {
      paused_ = false;
      say_("live: end of input, resuming at step " + std::to_string(s.step));
      changed = true;
      break;
    }
    changed = apply_pending(w, s, c);
  }
  if (changed || now_s() - last_publish_ >= 0.5) publish(w, c.stop ? "stopped" : "running");
}

void LiveSession::finish(const World& w) { publish(w, "finished"); }

}  // namespace bpm2d
