// Running another program without a shell: its argument vector is passed as it is (argv[0] looked
// up on PATH), so no character of a path or name from a scenario can become a command.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace bpm2d {

struct ProcessResult {
  bool started = false;  ///< false: the program could not be started (not installed)
  int exit_status = -1;  ///< its exit status; 128 + the signal that ended it
  std::string output;    ///< stdout and stderr, when no log file was given
};

/// Runs argv[0] with argv and waits. Its stdout and stderr go to `log` (created or truncated)
/// when one is given, else into ProcessResult::output.
ProcessResult run_program(const std::vector<std::string>& argv, const std::filesystem::path& log = {});

/// argv as a command a person can paste into a shell (each argument quoted where it needs it):
/// for messages and documents, never run.
std::string command_line_for_display(const std::vector<std::string>& argv);

}  // namespace bpm2d
