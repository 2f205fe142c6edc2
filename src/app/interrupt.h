// SIGINT and SIGTERM: a run that is stopped keeps what it has.
// The first signal only sets a flag; the running test sees it at its next sample, ends there, and
// `bpm2d run` writes series.csv, cracks.csv and summary.json (with "complete": false) up to that
// step, leaves the folder's PARTIAL marker saying how it stopped, and exits with 128 + the signal.
// A second signal of the same kind ends the process at once (the default action is restored when
// the first arrives), so a run that does not answer can still be stopped.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

namespace bpm2d {

/// Installs the handlers for SIGINT and SIGTERM (the command line calls it once).
void install_interrupt_handlers();
/// The signal that asked the process to stop, or 0.
int interrupt_signal();
/// What the handler does: record `sig` (tests call it to stop a run at a known point).
void request_interrupt(int sig);
/// Forgets a recorded signal (tests).
void clear_interrupt();
/// "SIGINT", "SIGTERM" or "signal N".
std::string signal_name(int sig);

/// Thrown where a stop cannot keep a result (genesis, a timeline's first pass, a study's run).
struct Interrupted : std::runtime_error {
  explicit Interrupted(int sig, const std::string& where_)
      : std::runtime_error("interrupted by " + signal_name(sig) + " " + where_), signal(sig), where(where_) {}
  int signal;
  std::string where;  ///< "during genesis: ...", "after 3 of 20 runs", ...
};
/// Throws Interrupted(`where`) when a signal was recorded.
void throw_if_interrupted(const std::string& where);

/// The exit status of a process stopped by `sig`: 128 + sig, as a shell reports it.
inline int interrupted_exit_status(int sig) { return 128 + sig; }

/// A 64-bit FNV-1a hash of this executable's file (/proc/self/exe), as 16 hex digits: two runs
/// come from the same build when it is equal. Empty when the file cannot be read.
std::string build_id();

}  // namespace bpm2d
