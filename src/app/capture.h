// The render thread. The simulation thread copies a Snapshot (or a VtkFrame) at a capture point,
// hands it over and goes on stepping; this thread owns every Renderer (the OSMesa context belongs
// to the thread that made it) and writes the PNGs, MP4s, VTK files and live.png.
//
// Hand-over: a bounded FIFO of jobs (default 3 snapshots). When it is full the simulation waits:
// a video never drops a frame, and memory stays bounded whatever the renderer's speed. Live frames
// are the exception: they go to a one-slot mailbox that a newer frame overwrites, because only the
// latest state matters for live.png.
//
// Errors on the render thread are caught there and carried back: the next call from the
// simulation thread (or finish()) throws CaptureError with the message, naming the file. After an
// error the thread discards further jobs, so the simulation can never block on a dead consumer.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/snapshot_builder.h"
#include "scenario/timeline.h"

namespace bpm2d {

class CaptureError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Size and layers of one picture or video.
struct ImageSpec {
  int width = 1280, height = 720;
  unsigned layers = 0;
};

/// The spec of an event: its own size and layers, else the [render] defaults.
ImageSpec image_spec(const RenderScenario& render, const TimelineEvent* event);
/// renderer.h's bitmask for layer names (already validated by the schema).
unsigned layer_mask(const std::vector<std::string>& names);

struct CaptureOptions {
  std::filesystem::path out_dir;
  RenderScenario render;
  std::size_t queue_capacity = 3;
  /// live.png's renderer (ImGui panel on), created when the first live job arrives.
  int live_width = 960, live_height = 720;
  unsigned live_layers = 0;
};

class CaptureThread {
 public:
  explicit CaptureThread(const CaptureOptions& options);
  /// Joins the thread; unfinished videos are closed, errors are swallowed (call finish()).
  ~CaptureThread();
  CaptureThread(const CaptureThread&) = delete;
  CaptureThread& operator=(const CaptureThread&) = delete;

  // Every call below may block while the queue is full and throws CaptureError once the render
  // thread has failed. Files are relative to out_dir.
  void png(std::shared_ptr<const Snapshot> snapshot, const std::string& file, const ImageSpec& spec);
  void video_start(const std::string& file, const ImageSpec& spec, int fps);
  void video_frame(const std::string& file, std::shared_ptr<const Snapshot> snapshot);
  /// Closes one video ("" = every open video).
  void video_stop(const std::string& file);
  void vtk(std::shared_ptr<const VtkFrame> frame, const std::string& file);

  // --- live.png (bpm2d live) ---
  /// The newest frame for live.png; replaces one the render thread has not reached yet.
  void live_frame(std::shared_ptr<const Snapshot> snapshot);
  /// Turns a layer of live.png on or off and rewrites live.png from the last live frame.
  void live_layer(unsigned layer, bool on);
  /// Clicks the panel button `name` (scripted ImGui input through Renderer::set_mouse and
  /// button_rect) and rewrites live.png; the button toggles its layer.
  void live_click(const std::string& name);
  /// live.png's layers as the render thread last applied them.
  unsigned live_layers() const;

  /// Waits until every queued job is done (videos stay open). Throws CaptureError.
  void flush();
  /// Drains the queue, closes every open video, joins the thread. Throws CaptureError. Idempotent.
  void finish();
  /// Throws CaptureError if the render thread has failed (no waiting).
  void check() const;

  /// After finish(): files written (relative to out_dir, in order) and each video's frame count.
  const std::vector<std::string>& files() const;
  const std::map<std::string, int>& video_frames() const;
  /// Seconds the render thread spent rendering and encoding (not waiting).
  double busy_seconds() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bpm2d
