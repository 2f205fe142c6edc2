// Driving a scenario's timeline from the loading loop's observer.
//
// Live triggers (step, strain, cracks, post_peak, every_strain) are decided from the samples so
// far. The retrospective ones (stress_fraction, at = "crack_initiation" | "crack_damage" | "peak")
// need the finished test: nobody knows the peak while the stress still rises. Since a scenario and
// seed give a bit-identical test (README, Determinism), `bpm2d run` then runs the test twice: pass
// 1 without captures finds those samples with the same definitions as summary.json (lab/metrics),
// pass 2 captures at exactly those steps. The two passes are checked to agree sample for sample.
// Retrospective triggers may therefore not steer the loading (schema check), and `bpm2d live`,
// which runs once, refuses them.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "app/capture.h"
#include "lab/platen_test.h"
#include "scenario/scenario.h"

namespace bpm2d {

/// Per event: the test step at which a retrospective trigger fires on this finished series
/// (-1: never, e.g. no crack; also -1 for live triggers).
std::vector<std::int64_t> resolve_retrospective(const std::vector<TimelineEvent>& events,
                                                const std::vector<Sample>& series);

/// Which events fire at each sample. Pure (no World, no I/O), so tests can feed it a series.
class TriggerClock {
 public:
  struct Firing {
    std::size_t event;  ///< index into the timeline
    int occurrence;     ///< 1, 2, ... (repeating triggers); 1 otherwise
  };
  TriggerClock(const std::vector<TimelineEvent>& events, std::vector<std::int64_t> resolved);
  /// The events firing at this sample, in timeline order.
  std::vector<Firing> on_sample(const Sample& s);
  /// An unfired `step = N` event remains (the only trigger sure to come while the platens hold).
  bool step_event_pending() const;

 private:
  const std::vector<TimelineEvent>& events_;
  std::vector<std::int64_t> resolved_;
  std::vector<bool> fired_;
  std::vector<double> count_;     ///< EveryStrain: index of the next multiple of the spacing
  std::vector<int> occurrences_;  ///< EveryStrain: firings so far
  double peak_ = 0.0, peak_strain_ = 0.0;
};

/// Replaces {n} (occurrence, 4 digits) and {step} in an event's file name.
std::string expand_file_name(const std::string& pattern, int occurrence, std::int64_t step);

struct TimelineHooks {
  CaptureThread* capture = nullptr;               ///< null: captures off (pass 1, --no-captures)
  std::function<void(const std::string&)> print;  ///< a line for stdout
  bool live = false;                              ///< `bpm2d live`: pause and click are allowed
};

/// Fires the timeline's events at each sample and feeds the open videos.
class TimelineDriver {
 public:
  TimelineDriver(const Scenario& s, std::vector<std::int64_t> resolved, TimelineHooks hooks);
  void on_sample(const World& w, const Sample& s, PlatenControl& c);
  /// Performs one action now (timeline events and live commands).
  void perform(const TimelineEvent& ev, int occurrence, const World& w, const Sample& s, PlatenControl& c);
  /// End of the test: a last frame for every open video, then closes them.
  void finish(const World& w);
  /// A resumed run (`bpm2d resume`): replays the samples before the checkpoint through the
  /// triggers without performing their files or prints, so every event fires as it would have;
  /// then each video open at the checkpoint goes on in a new file, "<stem>.from-step-<N>.<ext>"
  /// (the first part cannot be appended to), starting with the checkpoint's frame. Returns the
  /// files the timeline had written before the checkpoint (for outputs.txt).
  std::vector<std::string> resume(const World& w, const std::vector<Sample>& series);
  /// A pause action ran since the last call (live mode consumes it).
  bool take_pause_request();
  /// The snapshot of the current sample (made once per sample, shared by every action).
  std::shared_ptr<const Snapshot> snapshot(const World& w);
  const std::vector<Sample>& series() const { return series_; }
  std::string title_suffix;  ///< appended to the title (live: "  [paused]")

 private:
  struct Video {
    std::string file;
    ImageSpec spec;
    double spacing;
    double last_strain;
    std::int64_t last_step;
  };
  const Scenario& s_;
  TimelineHooks hooks_;
  TriggerClock clock_;
  std::vector<Sample> series_;
  std::vector<Video> videos_;
  std::shared_ptr<const Snapshot> snap_;
  std::int64_t snap_step_ = -1;
  bool pause_request_ = false;
  std::vector<std::string>* replay_files_ = nullptr;  ///< resume(): the files the replay names
  void frame(Video& v, const World& w);
};

/// "UCS", "Brazilian" or "biaxial".
const char* test_label(TestKind k);

}  // namespace bpm2d
