#include "core/avx2.h"

#include <cstdlib>
#include <cstring>

namespace bpm2d::avx2 {

bool wanted() {
  static const bool yes = [] {
    const char* env = std::getenv("BPM2D_SIMD");
    if (env != nullptr && std::strcmp(env, "0") == 0) return false;
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") != 0;
  }();
  return yes;
}

}  // namespace bpm2d::avx2
