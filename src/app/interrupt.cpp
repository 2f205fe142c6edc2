#include "app/interrupt.h"

#include <signal.h>

#include <atomic>
#include <cstdio>
#include <fstream>
#include <vector>

#include "core/state_hash.h"

namespace bpm2d {

namespace {
std::atomic<int> g_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "the handler may only touch a lock-free atomic");

extern "C" void on_signal(int sig) { g_signal.store(sig, std::memory_order_relaxed); }
}  // namespace

void install_interrupt_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  // SA_RESETHAND: the default action is back once the first signal arrives, so a second one ends
  // the process. No SA_RESTART needed: the run polls the flag, it does not wait in a system call.
  sa.sa_flags = SA_RESETHAND;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

int interrupt_signal() { return g_signal.load(std::memory_order_relaxed); }
void request_interrupt(int sig) { g_signal.store(sig, std::memory_order_relaxed); }
void clear_interrupt() { g_signal.store(0, std::memory_order_relaxed); }

std::string signal_name(int sig) {
  if (sig == SIGINT) return "SIGINT";
  if (sig == SIGTERM) return "SIGTERM";
  return "signal " + std::to_string(sig);
}

void throw_if_interrupted(const std::string& where) {
  if (const int sig = interrupt_signal()) throw Interrupted(sig, where);
}

std::string build_id() {
  static const std::string id = [] {
    std::ifstream in("/proc/self/exe", std::ios::binary);
    if (!in) return std::string();
    Fnv1a h;
    std::vector<char> buf(1 << 16);
    while (in.read(buf.data(), static_cast<std::streamsize>(buf.size())) || in.gcount() > 0)
      h.bytes(buf.data(), static_cast<std::size_t>(in.gcount()));
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h.h));
    return std::string(hex);
  }();
  return id;
}

}  // namespace bpm2d
