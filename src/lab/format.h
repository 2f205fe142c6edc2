// The one number formatter of bpm2d's messages and files: printf's conversions, for one double.
#pragma once

#include <cstdio>
#include <string>

namespace bpm2d {

/// `v` through one printf conversion ("%.9g", "%.6f", ...); at most 63 characters.
inline std::string format_number(const char* conversion, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, conversion, v);
  return buf;
}

/// `v` with `digits` significant digits (printf's %.<digits>g; std::ostream's default notation at
/// that precision gives the same characters).
inline std::string significant(double v, int digits = 4) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

}  // namespace bpm2d
