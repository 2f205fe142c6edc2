// A one-line progress display on a terminal (stderr), silent when stderr is not a terminal.
#pragma once

#include <chrono>
#include <string>

namespace bpm2d {

class ProgressLine {
 public:
  explicit ProgressLine(bool enabled);
  ~ProgressLine();
  /// Redraws the line at most ~10 times a second.
  void update(const std::string& text);
  void finish();
  bool enabled() const { return enabled_; }

 private:
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point last_{};
};

/// True when stderr is a terminal.
bool stderr_is_terminal();

}  // namespace bpm2d
