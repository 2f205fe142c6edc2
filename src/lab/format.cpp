#include "lab/format.h"

#include <algorithm>
#include <vector>

namespace bpm2d {

/// Case-insensitive edit distance (optimal string alignment: a swap of neighbours counts once).
std::size_t edit_distance(std::string_view a_in, std::string_view b_in) {
  const std::string a = lower(a_in), b = lower(b_in);
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[n][m];
}

std::string nearest_name(std::string_view bad, const std::vector<std::string>& names) {
  std::size_t best = std::max<std::size_t>(2, bad.size() / 3) + 1;
  std::string found;
  for (const std::string& n : names) {
    const std::size_t d = edit_distance(bad, n);
    if (d < best && d < std::max(n.size(), bad.size())) {
      best = d;
      found = n;
    }
  }
  return found;
}

std::string did_you_mean(std::string_view bad, const std::vector<std::string>& names, char quote) {
  const std::string n = nearest_name(bad, names);
  if (n.empty()) return {};
  return " \xE2\x80\x94 did you mean " + std::string(1, quote) + n + std::string(1, quote) + "?";
}

}  // namespace bpm2d
