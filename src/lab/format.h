// The number formatters of bpm2d's messages and files: printf's conversions for one double, and
// the shortest text that reads back as the same double (plain, or as a TOML float); and the one
// case folding of names read from files (ASCII, whatever the locale), and the one nearness of names
// behind every "did you mean".
#pragma once

#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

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

/// Shortest text that reads back as the same double ("16.9", "0.001", "2e-04").
inline std::string number_text(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

/// A TOML float literal (always with '.' or an exponent, so that it reads back as a float).
inline std::string toml_float_text(double v) {
  std::string s = number_text(v);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // 'n': nan, inf
  return s;
}

/// `s` with A-Z folded to a-z and every other byte kept (names, keys and column headers are ASCII).
inline std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return out;
}

/// Case-insensitive edit distance (optimal string alignment): the measure behind every "did you
/// mean" suggestion, in scenario keys, enum values and timeline keys alike.
std::size_t edit_distance(std::string_view a, std::string_view b);

/// The name of `names` nearest to `bad` by edit_distance, or "" when none is near: within
/// max(2, |bad| / 3) edits and fewer than the longer name's length (a did-you-mean's rule).
std::string nearest_name(std::string_view bad, const std::vector<std::string>& names);

/// `s` in double quotes, as messages show a value: "capture".
inline std::string in_quotes(std::string_view s) {
  std::string out(1, '"');  // appended, not added: GCC 12's -Wrestrict false alarm on "\"" + s
  out += s;
  out += '"';
  return out;
}

/// Each name in double quotes, comma-separated: "a", "b", "c" (a message's list of choices).
inline std::string quoted_list(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + in_quotes(n);
  return s;
}

/// " — did you mean "capture"?" (`quote` '"') or " — did you mean 'file'?" (`quote` '\'') for the
/// nearest of `names`; "" when none is near.
std::string did_you_mean(std::string_view bad, const std::vector<std::string>& names, char quote);

}  // namespace bpm2d
