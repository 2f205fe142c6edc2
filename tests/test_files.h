// File helpers shared by the command-line and output tests.
#pragma once

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

extern char** environ;

namespace bpm2d::test {

/// The whole file as bytes ("" when it cannot be read).
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// An empty (removed, not created) folder under the temporary directory, named
/// bpm2d_<name>_<pid>: CTest runs each test in its own process, possibly at the same time.
inline std::filesystem::path fresh_dir(const std::string& name) {
  const std::filesystem::path d =
      std::filesystem::temp_directory_path() / ("bpm2d_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  return d;
}

/// Runs `binary` with `args` (no shell: each argument reaches it as written), its stdout and
/// stderr together appended to `output`; `on_output(pid, output)` is called after each read (a
/// test may signal the child there). Returns the wait status, or -1 when it could not start.
inline int spawn_binary(const std::string& binary, const std::vector<std::string>& args, std::string& output,
                        const std::function<void(pid_t, const std::string&)>& on_output = {}) {
  int out[2];
  if (::pipe(out) != 0) return -1;
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, out[1], 1);
  posix_spawn_file_actions_adddup2(&fa, out[1], 2);
  posix_spawn_file_actions_addclose(&fa, out[0]);
  std::vector<std::string> all = {binary};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, binary.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  ::close(out[1]);
  if (spawned != 0) {
    ::close(out[0]);
    return -1;
  }
  char buf[512];
  for (ssize_t got; (got = ::read(out[0], buf, sizeof buf)) > 0;) {
    output.append(buf, static_cast<std::size_t>(got));
    if (on_output) on_output(pid, output);
  }
  ::close(out[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return status;
}

/// spawn_binary's exit status (-1 when it did not exit normally).
inline int run_binary(const std::string& binary, const std::vector<std::string>& args, std::string& output) {
  const int status = spawn_binary(binary, args, output);
  return status >= 0 && WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace bpm2d::test
