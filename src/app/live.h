// `bpm2d live`: the simulation runs while commands read from stdin take effect at the next sample
// boundary (the timeline's action grammar, one per line: pause, resume, step N, layer NAME on|off,
// capture FILE, vtk FILE, video_start FILE, video_stop [FILE], set_velocity V, print TEXT,
// click BUTTON, quit). live.png in the output folder is rewritten (atomically) after each change
// and about every 0.5 s of wall time; it carries the ImGui panel with the run's state.
//
// Bad commands print an error and are ignored. End of input keeps the run going to its end; a
// run paused at end of input resumes, since nothing could resume it later.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "app/capture.h"
#include "app/timeline_runner.h"

namespace bpm2d {

class LiveSession {
 public:
  /// Starts a thread that reads stdin line by line (detached at the end: a blocked read must not
  /// hold up the end of the run).
  LiveSession(const Scenario& s, TimelineDriver& driver, CaptureThread& capture,
              std::function<void(const std::string&)> say);
  ~LiveSession();
  LiveSession(const LiveSession&) = delete;
  LiveSession& operator=(const LiveSession&) = delete;

  /// After the driver's on_sample: applies the commands that arrived, waits while paused.
  void on_sample(const World& w, const Sample& s, PlatenControl& c);
  /// The final live.png (state "finished").
  void finish(const World& w);

 private:
  struct Input;
  const Scenario& s_;
  TimelineDriver& driver_;
  CaptureThread& capture_;
  std::function<void(const std::string&)> say_;
  std::shared_ptr<Input> input_;
  bool paused_ = false;
  std::int64_t step_target_ = -1;
  double last_publish_ = -1e9;

  /// Applies every queued line; returns whether anything changed.
  bool apply_pending(const World& w, const Sample& s, PlatenControl& c);
  void publish(const World& w, const char* state);
};

}  // namespace bpm2d
