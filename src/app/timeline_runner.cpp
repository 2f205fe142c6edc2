#include "app/timeline_runner.h"

#include <cmath>
#include <cstdio>
#include <filesystem>

namespace bpm2d {

const char* test_label(TestKind k) {
  return k == TestKind::Brazilian ? "Brazilian" : k == TestKind::Biaxial ? "biaxial" : "UCS";
}

std::vector<std::int64_t> resolve_retrospective(const std::vector<TimelineEvent>& events,
                                                const std::vector<Sample>& s) {
  std::vector<std::int64_t> steps(events.size(), -1);
  if (s.empty()) return steps;
  const Metrics m = analyze(s);  // the definitions summary.json reports
  // The samples of crack initiation and crack damage exactly as summary.json reports them.
  std::int64_t ci = -1, cd = -1;
  if (m.cracks_at_peak > 0) {
    ci = s[m.initiation_index].step;
    cd = s[m.damage_index].step;
  }
  for (std::size_t e = 0; e < events.size(); ++e) {
    const TimelineEvent& ev = events[e];
    if (ev.trigger == TriggerKind::At) {
      steps[e] = ev.at == AtPoint::Peak ? s[m.peak_index].step : ev.at == AtPoint::CrackInitiation ? ci : cd;
    } else if (ev.trigger == TriggerKind::StressFraction) {
      for (std::size_t i = 0; i <= m.peak_index; ++i)
        if (s[i].axial_stress >= ev.value * m.peak_stress) {
          steps[e] = s[i].step;
          break;
        }
    }
  }
  return steps;
}

TriggerClock::TriggerClock(const std::vector<TimelineEvent>& events, std::vector<std::int64_t> resolved)
    : events_(events),
      resolved_(std::move(resolved)),
      fired_(events.size(), false),
      count_(events.size(), 0.0),
      occurrences_(events.size(), 0) {
  resolved_.resize(events.size(), -1);
}

std::vector<TriggerClock::Firing> TriggerClock::on_sample(const Sample& s) {
  if (s.axial_stress > peak_) {
    peak_ = s.axial_stress;
    peak_strain_ = s.axial_strain;
  }
  std::vector<Firing> out;
  for (std::size_t e = 0; e < events_.size(); ++e) {
    const TimelineEvent& ev = events_[e];
    if (ev.trigger == TriggerKind::EveryStrain) {
      // Occurrence k fires at the first sample at or beyond strain (k - 1) x; a sample that skips
      // several multiples fires once (one picture per sample at most).
      const double next = count_[e] * ev.value;
      if (s.axial_strain >= next) {
        count_[e] = std::floor(s.axial_strain / ev.value) + 1.0;
        out.push_back({e, ++occurrences_[e]});
      }
      continue;
    }
    if (fired_[e]) continue;
    bool fire = false;
    switch (ev.trigger) {
      case TriggerKind::Step: fire = s.step >= ev.count; break;
      case TriggerKind::Strain: fire = s.axial_strain >= ev.value; break;
      case TriggerKind::Cracks: fire = s.cracks() >= ev.count; break;
      case TriggerKind::PostPeak:
        // As the lab's post-peak stop: cracks have formed and the strain is past the peak's.
        fire = peak_ > 0.0 && s.cracks() > 0 && s.axial_strain > peak_strain_ &&
               s.axial_stress < ev.value * peak_;
        break;
      case TriggerKind::StressFraction:
      case TriggerKind::At: fire = resolved_[e] >= 0 && s.step >= resolved_[e]; break;
      case TriggerKind::EveryStrain: break;
    }
    if (fire) {
      fired_[e] = true;
      out.push_back({e, 1});
    }
  }
  return out;
}

bool TriggerClock::step_event_pending() const {
  for (std::size_t e = 0; e < events_.size(); ++e)
    if (events_[e].trigger == TriggerKind::Step && !fired_[e]) return true;
  return false;
}

std::string expand_file_name(const std::string& pattern, int occurrence, std::int64_t step) {
  std::string out;
  for (std::size_t i = 0; i < pattern.size();) {
    if (pattern.compare(i, 3, "{n}") == 0) {
      char buf[16];
      std::snprintf(buf, sizeof buf, "%04d", occurrence);
      out += buf;
      i += 3;
    } else if (pattern.compare(i, 6, "{step}") == 0) {
      out += std::to_string(step);
      i += 6;
    } else {
      out += pattern[i++];
    }
  }
  return out;
}

TimelineDriver::TimelineDriver(const Scenario& s, std::vector<std::int64_t> resolved, TimelineHooks hooks)
    : s_(s), hooks_(std::move(hooks)), clock_(s.timeline, std::move(resolved)) {}

std::shared_ptr<const Snapshot> TimelineDriver::snapshot(const World& w) {
  const std::int64_t step = series_.empty() ? -1 : series_.back().step;
  if (!snap_ || snap_step_ != step) {
    snap_ = std::make_shared<const Snapshot>(
        make_snapshot(w, series_, s_.name + title_suffix, test_label(s_.test.kind)));
    snap_step_ = step;
  }
  return snap_;
}

void TimelineDriver::frame(Video& v, const World& w) {
  // Tracked without captures too, so that a replay (resume) knows where the last frame was.
  v.last_strain = series_.empty() ? 0.0 : series_.back().axial_strain;
  v.last_step = series_.empty() ? -1 : series_.back().step;
  if (hooks_.capture) hooks_.capture->video_frame(v.file, snapshot(w));
}

void TimelineDriver::on_sample(const World& w, const Sample& s, PlatenControl& c) {
  series_.push_back(s);
  snap_.reset();  // a new sample: the next snapshot is made afresh
  for (const TriggerClock::Firing& f : clock_.on_sample(s))
    perform(s_.timeline[f.event], f.occurrence, w, s, c);
  // Videos: one frame whenever the strain has moved by the spacing since the last frame (either
  // way, so an unload is filmed too); a hold adds no frames.
  for (Video& v : videos_)
    if (v.last_step != s.step && std::fabs(s.axial_strain - v.last_strain) >= v.spacing * (1.0 - 1e-9))
      frame(v, w);
  // Held or unloading platens never reach the strain limit or the post-peak stop: without a
  // `step` event still to come (or a person typing, in live mode), such a run would never end.
  if (!hooks_.live && !c.stop && c.platen_velocity <= 0.0 && !clock_.step_event_pending()) {
    c.stop = true;
    c.stop_reason = "platens held or unloading with no later step event (timeline)";
  }
}

void TimelineDriver::perform(const TimelineEvent& ev, int occurrence, const World& w, const Sample& s,
                             PlatenControl& c) {
  const std::string file = expand_file_name(ev.file, occurrence, s.step);
  switch (ev.action) {
    case ActionKind::Capture:
      if (hooks_.capture) hooks_.capture->png(snapshot(w), file, image_spec(s_.render, &ev));
      if (replay_files_) replay_files_->push_back(file);
      break;
    case ActionKind::VideoStart: {
      for (const Video& v : videos_)
        if (v.file == file) return;  // already recording: a second start is a no-op
      const ImageSpec spec = image_spec(s_.render, &ev);
      if (hooks_.capture) hooks_.capture->video_start(file, spec, s_.render.fps);
      if (replay_files_) replay_files_->push_back(file);
      videos_.push_back(
          {file, spec, ev.every_strain.value_or(s_.render.video_every_strain), s.axial_strain, -1});
      frame(videos_.back(), w);
      break;
    }
    case ActionKind::VideoStop:
      for (auto it = videos_.begin(); it != videos_.end();) {
        if (!file.empty() && it->file != file) {
          ++it;
          continue;
        }
        if (it->last_step != s.step) frame(*it, w);  // the stop sample is the last frame
        if (hooks_.capture) hooks_.capture->video_stop(it->file);
        it = videos_.erase(it);
      }
      break;
    case ActionKind::SetVelocity: c.platen_velocity = ev.platen_velocity; break;
    case ActionKind::Print:
      if (hooks_.print) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "[step %lld, axial strain %.4f %%, stress %.2f MPa, cracks %lld] ",
                      static_cast<long long>(s.step), 100 * s.axial_strain, s.axial_stress / 1e6,
                      static_cast<long long>(s.cracks()));
        hooks_.print(buf + ev.text);
      }
      break;
    case ActionKind::Vtk:
      if (hooks_.capture) hooks_.capture->vtk(std::make_shared<const VtkFrame>(make_vtk_frame(w, s)), file);
      if (replay_files_) replay_files_->push_back(file);
      break;
    case ActionKind::Pause: pause_request_ = true; break;
    case ActionKind::Stop:
      c.stop = true;
      c.stop_reason = "stopped by timeline";
      break;
    case ActionKind::Click:
      if (hooks_.capture) {
        hooks_.capture->live_frame(snapshot(w));  // the click needs a frame to find its button on
        hooks_.capture->live_click(ev.button);
      }
      break;
  }
}

void TimelineDriver::finish(const World& w) {
  for (Video& v : videos_) {
    if (series_.empty() || v.last_step != series_.back().step) frame(v, w);
    if (hooks_.capture) hooks_.capture->video_stop(v.file);
  }
  videos_.clear();
}

std::vector<std::string> TimelineDriver::resume(const World& w, const std::vector<Sample>& series) {
  const TimelineHooks hooks = hooks_;
  hooks_.capture = nullptr;
  hooks_.print = nullptr;
  std::vector<std::string> files;
  replay_files_ = &files;
  PlatenControl ignored;  // the loading control was saved with the test (PlatenTestState)
  for (const Sample& smp : series) on_sample(w, smp, ignored);
  replay_files_ = nullptr;
  hooks_ = hooks;
  pause_request_ = false;
  if (series.empty()) return files;
  for (Video& v : videos_) {
    const std::filesystem::path f(v.file);
    std::filesystem::path next =
        f.parent_path() /
        (f.stem().string() + ".from-step-" + std::to_string(series.back().step) + f.extension().string());
    v.file = next.string();
    if (hooks_.capture) hooks_.capture->video_start(v.file, v.spec, s_.render.fps);
    frame(v, w);
  }
  return files;
}

bool TimelineDriver::take_pause_request() {
  const bool p = pause_request_;
  pause_request_ = false;
  return p;
}

}  // namespace bpm2d
