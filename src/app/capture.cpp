#include "app/capture.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>
#include <tuple>

#include "app/vtk_writer.h"
#include "render/renderer.h"

namespace bpm2d {

unsigned layer_mask(const std::vector<std::string>& names) {
  unsigned m = 0;
  for (const std::string& n : names) m |= parse_layer(n);
  return m;
}

ImageSpec image_spec(const RenderScenario& render, const TimelineEvent* ev) {
  ImageSpec s;
  s.width = ev && ev->width ? *ev->width : render.width;
  s.height = ev && ev->height ? *ev->height : render.height;
  s.layers = layer_mask(ev && ev->layers ? *ev->layers : render.layers);
  return s;
}

namespace {

struct Job {
  enum class Kind { Png, VideoStart, VideoFrame, VideoStop, Vtk, LiveLayer, LiveClick } kind = Kind::Png;
  std::string file;
  ImageSpec spec;
  int fps = 25;
  std::shared_ptr<const Snapshot> snapshot;
  std::shared_ptr<const VtkFrame> vtk;
  unsigned layer = 0;
  bool on = true;
};

struct Video {
  std::unique_ptr<VideoWriter> writer;
  ImageSpec spec;
};

}  // namespace

struct CaptureThread::Impl {
  CaptureOptions opt;

  // Shared between the threads, under `m`.
  mutable std::mutex m;
  std::condition_variable work;   ///< a job, a live frame or the stop request arrived
  std::condition_variable space;  ///< a job was taken or finished
  std::deque<Job> queue;
  std::shared_ptr<const Snapshot> live_pending;
  bool stopping = false;
  bool busy = false;
  bool failed = false;
  std::string error;
  std::vector<std::string> files;
  std::map<std::string, int> frames;
  std::atomic<unsigned> live_layers{0};
  std::atomic<double> busy_s{0.0};
  bool joined = false;
  std::thread thread;

  // Render thread only.
  std::map<std::pair<int, int>, std::unique_ptr<Renderer>> renderers;
  std::map<std::string, Video> videos;
  std::unique_ptr<Renderer> live;
  std::shared_ptr<const Snapshot> live_last;

  void fail(const std::string& message) {
    std::lock_guard lk(m);
    if (!failed) {
      failed = true;
      error = message;
    }
  }
  void wrote(const std::string& file) {
    std::lock_guard lk(m);
    files.push_back(file);
  }
  std::filesystem::path path_of(const std::string& file) const {
    const std::filesystem::path p = opt.out_dir / file;
    std::filesystem::create_directories(p.parent_path());
    return p;
  }

  Renderer& renderer(int w, int h) {
    auto& r = renderers[{w, h}];
    if (!r) {
      RenderSettings s;
      s.width = w;
      s.height = h;
      s.layers = layer_mask(opt.render.layers);
      s.crack_by_kind = opt.render.crack_by_kind;
      s.overlay_inset = opt.render.inset;
      s.overlay_panel = opt.render.panel;
      r = std::make_unique<Renderer>(s);
    }
    return *r;
  }
  const std::vector<std::uint8_t>& draw(const ImageSpec& spec, const Snapshot& s) {
    Renderer& r = renderer(spec.width, spec.height);
    r.set_layers(spec.layers);
    return r.render(s);
  }

  Renderer& live_renderer() {
    if (!live) {
      RenderSettings s;
      s.width = opt.live_width;
      s.height = opt.live_height;
      s.layers = opt.live_layers;
      s.crack_by_kind = opt.render.crack_by_kind;
      s.overlay_inset = opt.render.inset;
      s.overlay_panel = true;         // the run's state and one button per layer
      s.panel_toggles_layers = true;  // a (scripted) click toggles its layer
      live = std::make_unique<Renderer>(s);
    }
    return *live;
  }
  void write_live() {
    if (!live_last) return;
    Renderer& r = live_renderer();
    r.render_png(*live_last, path_of("live.png"));
    live_layers = r.settings().layers;
  }

  /// A live change applies to the newest live frame, even one still waiting in the mailbox.
  void take_live_pending() {
    std::lock_guard lk(m);
    if (live_pending) {
      live_last = std::move(live_pending);
      live_pending.reset();
    }
  }

  void close_video(std::map<std::string, Video>::iterator it) {
    const std::string file = it->first;
    Video v = std::move(it->second);
    videos.erase(it);
    v.writer->close();
    std::lock_guard lk(m);
    frames[file] = v.writer->frames();
    files.push_back(file);
  }

  void run_job(Job& j) {
    switch (j.kind) {
      case Job::Kind::Png: {
        const auto& rgb = draw(j.spec, *j.snapshot);
        write_png(path_of(j.file), rgb.data(), j.spec.width, j.spec.height);
        wrote(j.file);
        break;
      }
      case Job::Kind::VideoStart: {
        if (videos.count(j.file)) throw std::runtime_error("video already recording (video_start twice)");
        Video v;
        v.spec = j.spec;
        v.writer = std::make_unique<VideoWriter>(path_of(j.file), j.spec.width, j.spec.height, j.fps);
        videos.emplace(j.file, std::move(v));
        break;
      }
      case Job::Kind::VideoFrame: {
        const auto it = videos.find(j.file);
        if (it == videos.end()) throw std::logic_error("frame for a video that is not recording");
        const auto& rgb = draw(it->second.spec, *j.snapshot);
        it->second.writer->add_frame(rgb.data());
        break;
      }
      case Job::Kind::VideoStop: {
        if (j.file.empty()) {
          while (!videos.empty()) close_video(videos.begin());
        } else if (const auto it = videos.find(j.file); it != videos.end()) {
          close_video(it);
        }
        break;
      }
      case Job::Kind::Vtk:
        write_vtp(path_of(j.file), *j.vtk);
        wrote(j.file);
        break;
      case Job::Kind::LiveLayer: {
        take_live_pending();
        Renderer& r = live_renderer();
        r.set_layers(j.on ? (r.settings().layers | j.layer) : (r.settings().layers & ~j.layer));
        live_layers = r.settings().layers;
        write_live();
        break;
      }
      case Job::Kind::LiveClick: {
        take_live_pending();
        if (!live_last) throw std::runtime_error("no live frame yet to click on");
        Renderer& r = live_renderer();
        // ImGui needs the button drawn before it can be hit, then a press in one frame and the
        // release in a later one; the toggle shows from the frame after the release.
        r.set_mouse(-100, -100, false);
        r.render(*live_last);
        const std::optional<WidgetRect> rect = r.button_rect(j.file);
        if (!rect) {
          std::string names;
          for (const std::string& b : r.buttons()) names += (names.empty() ? "" : ", ") + b;
          throw std::runtime_error("no panel button '" + j.file + "' (buttons: " + names + ")");
        }
        r.set_mouse(rect->cx(), rect->cy(), true);
        r.render(*live_last);
        r.set_mouse(rect->cx(), rect->cy(), false);
        r.render(*live_last);
        if (!r.clicked(j.file))
          throw std::runtime_error("the click on panel button '" + j.file + "' did not register");
        r.set_mouse(-100, -100, false);  // move away, so live.png shows no hover highlight
        write_live();
        break;
      }
    }
  }

  static const char* what_of(Job::Kind k) {
    switch (k) {
      case Job::Kind::Png: return "capture";
      case Job::Kind::VideoStart: return "video_start";
      case Job::Kind::VideoFrame: return "video frame";
      case Job::Kind::VideoStop: return "video_stop";
      case Job::Kind::Vtk: return "vtk";
      case Job::Kind::LiveLayer: return "layer";
      case Job::Kind::LiveClick: return "click";
    }
    return "?";
  }

  void loop() {
    for (;;) {
      Job job;
      bool have_job = false;
      std::shared_ptr<const Snapshot> live_frame;
      {
        std::unique_lock lk(m);
        work.wait(lk, [&] { return stopping || !queue.empty() || live_pending; });
        if (!queue.empty()) {
          job = std::move(queue.front());
          queue.pop_front();
          have_job = true;
        } else if (live_pending) {
          live_frame = std::move(live_pending);
          live_pending.reset();
        } else {
          break;  // stopping, nothing left
        }
        busy = true;
      }
      space.notify_all();
      bool ok;
      {
        std::lock_guard lk(m);
        ok = !failed;
      }
      if (ok) {
        const auto t0 = std::chrono::steady_clock::now();
        try {
          if (have_job) {
            run_job(job);
          } else {
            live_last = std::move(live_frame);
            write_live();
          }
        } catch (const std::exception& e) {
          fail(have_job ? std::string(what_of(job.kind)) + (job.file.empty() ? "" : " '" + job.file + "'") +
                              ": " + e.what()
                        : std::string("live.png: ") + e.what());
        }
        busy_s = busy_s + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      }
      {
        std::lock_guard lk(m);
        busy = false;
      }
      space.notify_all();
    }
    // End of the run: a video still recording is finished here (documented in README).
    try {
      while (!videos.empty()) close_video(videos.begin());
    } catch (const std::exception& e) {
      fail(std::string("closing a video: ") + e.what());
    }
    videos.clear();
    renderers.clear();
    live.reset();
  }

  void push(Job j) {
    std::unique_lock lk(m);
    space.wait(lk, [&] { return queue.size() < opt.queue_capacity || failed; });
    if (failed) throw CaptureError("render thread: " + error);
    queue.push_back(std::move(j));
    lk.unlock();
    work.notify_one();
  }

  void stop_and_join() {
    {
      std::lock_guard lk(m);
      stopping = true;
    }
    work.notify_all();
    if (thread.joinable()) thread.join();
    joined = true;
  }
};

CaptureThread::CaptureThread(const CaptureOptions& options) : impl_(std::make_unique<Impl>()) {
  impl_->opt = options;
  if (impl_->opt.queue_capacity == 0) impl_->opt.queue_capacity = 1;
  impl_->live_layers = options.live_layers;
  impl_->thread = std::thread([this] { impl_->loop(); });
}

CaptureThread::~CaptureThread() {
  if (!impl_->joined) impl_->stop_and_join();
}

void CaptureThread::png(std::shared_ptr<const Snapshot> s, const std::string& file, const ImageSpec& spec) {
  Job j;
  j.kind = Job::Kind::Png;
  j.snapshot = std::move(s);
  j.file = file;
  j.spec = spec;
  impl_->push(std::move(j));
}

void CaptureThread::video_start(const std::string& file, const ImageSpec& spec, int fps) {
  Job j;
  j.kind = Job::Kind::VideoStart;
  j.file = file;
  j.spec = spec;
  j.fps = fps;
  impl_->push(std::move(j));
}

void CaptureThread::video_frame(const std::string& file, std::shared_ptr<const Snapshot> s) {
  Job j;
  j.kind = Job::Kind::VideoFrame;
  j.file = file;
  j.snapshot = std::move(s);
  impl_->push(std::move(j));
}

void CaptureThread::video_stop(const std::string& file) {
  Job j;
  j.kind = Job::Kind::VideoStop;
  j.file = file;
  impl_->push(std::move(j));
}

void CaptureThread::vtk(std::shared_ptr<const VtkFrame> frame, const std::string& file) {
  Job j;
  j.kind = Job::Kind::Vtk;
  j.vtk = std::move(frame);
  j.file = file;
  impl_->push(std::move(j));
}

void CaptureThread::live_frame(std::shared_ptr<const Snapshot> s) {
  {
    std::lock_guard lk(impl_->m);
    if (impl_->failed) throw CaptureError("render thread: " + impl_->error);
    impl_->live_pending = std::move(s);
  }
  impl_->work.notify_one();
}

void CaptureThread::live_layer(unsigned layer, bool on) {
  Job j;
  j.kind = Job::Kind::LiveLayer;
  j.layer = layer;
  j.on = on;
  impl_->push(std::move(j));
}

void CaptureThread::live_click(const std::string& name) {
  Job j;
  j.kind = Job::Kind::LiveClick;
  j.file = name;  // the button's label
  impl_->push(std::move(j));
}

unsigned CaptureThread::live_layers() const { return impl_->live_layers; }

void CaptureThread::flush() {
  std::unique_lock lk(impl_->m);
  impl_->space.wait(
      lk, [&] { return impl_->failed || (impl_->queue.empty() && !impl_->busy && !impl_->live_pending); });
  if (impl_->failed) throw CaptureError("render thread: " + impl_->error);
}

void CaptureThread::check() const {
  std::lock_guard lk(impl_->m);
  if (impl_->failed) throw CaptureError("render thread: " + impl_->error);
}

void CaptureThread::finish() {
  if (!impl_->joined) impl_->stop_and_join();
  check();
}

const std::vector<std::string>& CaptureThread::files() const { return impl_->files; }
const std::map<std::string, int>& CaptureThread::video_frames() const { return impl_->frames; }
double CaptureThread::busy_seconds() const { return impl_->busy_s; }

}  // namespace bpm2d
