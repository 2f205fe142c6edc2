// Finished runs kept on disk by their scenario, so that a calibration or a loop stopped part way
// (Ctrl-C, a kill, a crash) goes on where it stopped when run again with --resume: every run it
// had finished is taken from here instead of being run again. A run is identified by its whole
// resolved scenario text (seed included) and the build that ran it (interrupt.h build_id): the
// same two give the same bits (README, Determinism), so a taken run is the run.
#pragma once

#include <atomic>
#include <filesystem>
#include <optional>
#include <string>

#include "scenario/scenario.h"

namespace bpm2d {

class KeptRuns {
 public:
  /// Keeps runs in `dir` (created). `reuse` false: a fresh start, the folder is emptied first.
  KeptRuns(std::filesystem::path dir, bool reuse);

  /// The payload kept for this scenario by this build, if any (a file of another scenario text
  /// or another build, or a damaged one, is not taken). Safe to call from several threads.
  std::optional<std::string> find(const Scenario& s) const;
  /// Keeps a finished run's payload (written to a temporary name and renamed).
  void keep(const Scenario& s, const std::string& payload) const;
  /// Runs taken by find() so far.
  int taken() const { return taken_.load(); }
  const std::filesystem::path& dir() const { return dir_; }

 private:
  std::filesystem::path file_of(const std::string& scenario_text) const;
  std::filesystem::path dir_;
  bool reuse_;
  mutable std::atomic<int> taken_{0};
};

}  // namespace bpm2d
