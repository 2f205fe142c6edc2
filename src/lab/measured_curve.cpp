#include "lab/measured_curve.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "lab/format.h"
#include "lab/input_file.h"

namespace bpm2d {
namespace {

std::string trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

[[noreturn]] void fail(const std::string& source, int line, const std::string& what) {
  throw InputError(source + ":" + std::to_string(line) + ": " + what);
}

/// Splits one line into cells at delim; a double-quoted cell may hold the delimiter ("" is a
/// quote).
std::vector<std::string> split(const std::string& line, char delim) {
  std::vector<std::string> cells;
  std::string cur;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char ch = line[i];
    if (quoted) {
      if (ch == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cur += '"';
        ++i;
      } else if (ch == '"') {
        quoted = false;
      } else {
        cur += ch;
      }
    } else if (ch == '"') {
      quoted = true;
    } else if (ch == delim) {
      cells.push_back(trim(cur));
      cur.clear();
    } else {
      cur += ch;
    }
  }
  cells.push_back(trim(cur));
  return cells;
}

}  // namespace

Table read_table(const std::filesystem::path& path, bool rows_required, std::string_view what) {
  Table t;
  t.source = path.string();
  std::istringstream in(read_input_file(path, what));
  std::string raw;
  int n = 0;
  char delim = ',';
  while (std::getline(in, raw)) {
    ++n;
    if (!raw.empty() && raw.back() == '\r') raw.pop_back();
    if (n == 1 && raw.size() >= 3 && raw.compare(0, 3, "\xEF\xBB\xBF") == 0) raw.erase(0, 3);
    const std::string s = trim(raw);
    if (s.empty() || s[0] == '#') continue;
    if (t.header.empty()) {
      delim = (s.find(',') == std::string::npos && s.find('\t') != std::string::npos) ? '\t' : ',';
      t.header = split(s, delim);
      t.header_line = n;
      continue;
    }
    t.rows.push_back(split(s, delim));
    t.lines.push_back(n);
  }
  if (t.header.empty())
    fail(t.source, std::max(n, 1), "empty file: no header row (only blank or # comment lines)");
  if (rows_required && t.rows.empty()) fail(t.source, t.header_line, "no data rows after the header");
  return t;
}

bool parse_number(const std::string& cell, double& v) {
  const char* b = cell.data();
  const char* e = cell.data() + cell.size();
  if (b != e && *b == '+') ++b;
  if (b == e) return false;
  const auto r = std::from_chars(b, e, v);
  return r.ec == std::errc() && r.ptr == e;
}

namespace {

/// Which column holds what, and the factor to SI (fraction, Pa).
struct ColumnSpec {
  int axial = -1, lateral = -1, stress = -1;
  double axial_scale = 1.0, lateral_scale = 1.0, stress_scale = 1.0;
};

MeasuredCurve build_curve(const Table& t, const ColumnSpec& spec) {
  MeasuredCurve c;
  c.source = t.source;
  c.has_lateral = spec.lateral >= 0;
  const int need = std::max({spec.axial, spec.lateral, spec.stress}) + 1;
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    const auto& row = t.rows[r];
    const int ln = t.lines[r];
    if (static_cast<int>(row.size()) < need)
      fail(t.source, ln,
           "row has " + std::to_string(row.size()) + " cells, the header names " +
               std::to_string(t.header.size()) + " (need at least " + std::to_string(need) + ")");
    auto get = [&](int col, double scale) {
      double v = 0.0;
      if (!parse_number(row[col], v))
        fail(t.source, ln, "column '" + t.header[col] + "': '" + row[col] + "' is not a number");
      if (!std::isfinite(v))
        fail(t.source, ln, "column '" + t.header[col] + "': '" + row[col] + "' is not finite");
      return v * scale;
    };
    c.axial_strain.push_back(get(spec.axial, spec.axial_scale));
    c.lateral_strain.push_back(c.has_lateral ? get(spec.lateral, spec.lateral_scale) : 0.0);
    c.stress_Pa.push_back(get(spec.stress, spec.stress_scale));
    c.line.push_back(ln);
  }
  if (c.size() < 5)
    fail(t.source, t.lines.back(), "only " + std::to_string(c.size()) + " data rows; at least 5 are needed");
  return c;
}

int find_prefix(const Table& t, const std::string& prefix, bool exact) {
  for (std::size_t i = 0; i < t.header.size(); ++i) {
    const std::string h = lower(t.header[i]);
    if (exact ? h == prefix : h.rfind(prefix, 0) == 0) return static_cast<int>(i);
  }
  return -1;
}

}  // namespace

std::size_t MeasuredCurve::peak_index() const {
  std::size_t p = 0;
  for (std::size_t i = 1; i < stress_Pa.size(); ++i)
    if (stress_Pa[i] > stress_Pa[p]) p = i;
  return p;
}

double interpolate(const std::vector<double>& x, const std::vector<double>& y, double at) {
  if (x.empty()) return 0.0;
  if (at <= x.front()) return y.front();
  if (at >= x.back()) return y.back();
  const auto it = std::upper_bound(x.begin(), x.end(), at);
  const std::size_t j = static_cast<std::size_t>(it - x.begin());
  const double t = (at - x[j - 1]) / (x[j] - x[j - 1]);
  return y[j - 1] + t * (y[j] - y[j - 1]);
}

void check_monotonic(const MeasuredCurve& c) {
  if (c.size() < 2) return;
  double smax = 0.0, emin = c.axial_strain[0], emax = c.axial_strain[0];
  for (std::size_t i = 0; i < c.size(); ++i) {
    smax = std::max(smax, std::abs(c.stress_Pa[i]));
    emin = std::min(emin, c.axial_strain[i]);
    emax = std::max(emax, c.axial_strain[i]);
  }
  const double ds = 0.02 * smax, de = 0.02 * (emax - emin);
  if (ds <= 0.0) return;
  std::size_t a = 0;        // anchor row
  std::size_t run_max = 0;  // row of the largest axial strain in the current rising run
  bool rising = false;
  auto ln = [&](std::size_t i) { return c.line.empty() ? static_cast<int>(i + 1) : c.line[i]; };
  for (std::size_t i = 1; i < c.size(); ++i) {
    const double d = c.stress_Pa[i] - c.stress_Pa[a];
    if (d >= ds) {
      if (!rising) {
        rising = true;
        run_max = a;
      }
      if (c.axial_strain[a] > c.axial_strain[run_max]) run_max = a;
      if (c.axial_strain[i] > c.axial_strain[run_max]) run_max = i;
      if (c.axial_strain[i] < c.axial_strain[run_max] - de)
        fail(c.source, ln(i),
             "axial strain goes backwards while the stress rises: " + significant(c.axial_strain[run_max]) +
                 " at line " + std::to_string(ln(run_max)) + " (" + significant(c.stress_Pa[run_max] / 1e6) +
                 " MPa), " + significant(c.axial_strain[i]) + " here (" + significant(c.stress_Pa[i] / 1e6) +
                 " MPa); not a loading curve");
      a = i;
    } else if (d <= -ds) {
      rising = false;
      a = i;
    }
  }
}

/// Refuses what is no loading curve, with the reason: no positive peak (all-zero or negative
/// stress), fewer than kMinLoadingPoints rows from the first to the peak (flat, unloading-only),
/// an axial strain that does not grow towards the peak (all-zero strain). Adds a warning note for
/// a likely unit mistake: a peak above 5,000 MPa (Pa or kPa read as MPa), a peak axial strain
/// above 0.2 as a fraction (percent read as a fraction), lateral strain growing from half the
/// peak to the peak (expansion is negative: the sign convention flipped).
void check_loading_curve(MeasuredCurve& c) {
  constexpr std::size_t kMinLoadingPoints = 5;
  auto ln = [&](std::size_t i) { return c.line.empty() ? static_cast<int>(i + 1) : c.line[i]; };
  const std::size_t p = c.peak_index();
  if (!(c.stress_Pa[p] > 0.0))
    fail(c.source, ln(p),
         "no positive axial stress (the largest is " + significant(c.stress_Pa[p] / 1e6) +
             " MPa): a loading curve is compression-positive and rises to a peak");
  if (p + 1 < kMinLoadingPoints)
    fail(c.source, ln(p),
         "the loading branch (first row to the peak, " + significant(c.stress_Pa[p] / 1e6) +
             " MPa here) has " + std::to_string(p + 1) + " rows; at least " +
             std::to_string(kMinLoadingPoints) + " are needed (a flat or unloading-only curve has none)");
  if (!(c.axial_strain[p] > c.axial_strain[0]))
    fail(c.source, ln(p),
         "the axial strain does not grow from the first row (" + significant(c.axial_strain[0]) +
             ") to the peak (" + significant(c.axial_strain[p]) + "): no loading branch");
  if (c.stress_Pa[p] > 5e9)
    c.notes.push_back("warning: the peak is " + significant(c.stress_Pa[p] / 1e6) +
                      " MPa, beyond any rock's strength: is the stress column in Pa or kPa?");
  if (c.axial_strain[p] > 0.2)
    c.notes.push_back("warning: the axial strain at the peak is " + significant(c.axial_strain[p]) +
                      " (a fraction): is the column in percent?");
  // Near the peak a specimen expands sideways whatever it did at low stress (crack closure can
  // make the early lateral strain contract, as in the GGG granite): the sign is judged from half
  // the peak to the peak.
  std::size_t half = 0;
  while (half < p && c.stress_Pa[half] < 0.5 * c.stress_Pa[p]) ++half;
  if (c.has_lateral && half < p && c.lateral_strain[p] > c.lateral_strain[half])
    c.notes.push_back("warning: the lateral strain grows from half the peak to the peak (" +
                      significant(c.lateral_strain[half]) + " to " + significant(c.lateral_strain[p]) +
                      "); expansion is negative here: is its sign convention the other one?");
}

MeasuredCurve read_measured_csv(const std::filesystem::path& path) {
  const Table t = read_table(path);
  ColumnSpec spec;
  std::vector<std::string> columns, ignored;
  struct Unit {
    const char* suffix;
    double scale;
    const char* text;
  };
  const Unit strain_units[] = {{"", 1.0, "fraction"},
                               {"_pct", 1e-2, "percent, x 0.01"},
                               {"_percent", 1e-2, "percent, x 0.01"},
                               {"_microstrain", 1e-6, "microstrain, x 1e-6"}};
  const Unit stress_units[] = {{"_mpa", 1e6, "MPa, x 1e6 to Pa"},
                               {"_pa", 1.0, "Pa"},
                               {"_kpa", 1e3, "kPa, x 1e3 to Pa"},
                               {"_gpa", 1e9, "GPa, x 1e9 to Pa"}};
  auto take = [&](int i, const std::string& base, const Unit* units, std::size_t nu, int& col,
                  double& scale) {
    const std::string h = lower(t.header[i]);
    if (h.rfind(base, 0) != 0) return false;
    const std::string rest = h.substr(base.size());
    for (std::size_t u = 0; u < nu; ++u)
      if (rest == units[u].suffix) {
        if (col >= 0)
          fail(t.source, t.header_line,
               "columns '" + t.header[col] + "' and '" + t.header[i] + "' both give " + base);
        col = i;
        scale = units[u].scale;
        columns.push_back(t.header[i] + " (" + units[u].text + ")");
        return true;
      }
    std::string known;
    for (std::size_t u = 0; u < nu; ++u)
      known += std::string(known.empty() ? "" : ", ") + base + units[u].suffix;
    if (rest.empty())
      fail(t.source, t.header_line, "column '" + t.header[i] + "' needs a unit suffix: " + known);
    fail(t.source, t.header_line,
         "column '" + t.header[i] + "': unknown unit suffix '" + rest + "' (known: " + known + ")");
  };
  for (int i = 0; i < static_cast<int>(t.header.size()); ++i) {
    if (take(i, "axial_strain", strain_units, 4, spec.axial, spec.axial_scale)) continue;
    if (take(i, "lateral_strain", strain_units, 4, spec.lateral, spec.lateral_scale)) continue;
    if (take(i, "axial_stress", stress_units, 4, spec.stress, spec.stress_scale)) continue;
    ignored.push_back(t.header[i]);
  }
  std::string missing;
  if (spec.axial < 0) missing += " axial_strain[_pct|_percent|_microstrain]";
  if (spec.stress < 0) missing += " axial_stress_{MPa|Pa|kPa|GPa}";
  if (!missing.empty())
    fail(
        t.source, t.header_line, "missing column(s):" + missing + " (the header names: " + [&] {
          std::string h;
          for (const auto& s : t.header) h += (h.empty() ? "" : ", ") + s;
          return h;
        }() + ")");
  MeasuredCurve c = build_curve(t, spec);
  c.columns = columns;
  for (const auto& s : columns) c.notes.push_back("read " + s);
  if (!c.has_lateral) c.notes.push_back("no lateral_strain column: lateral terms are left out (axial only)");
  if (!ignored.empty()) {
    std::string s;
    for (const auto& g : ignored) s += (s.empty() ? "" : ", ") + g;
    c.notes.push_back("ignored columns: " + s);
  }
  check_monotonic(c);
  check_loading_curve(c);
  return c;
}

MeasuredCurve read_shared_dataset(const std::filesystem::path& path) {
  const Table t = read_table(path);
  struct Layout {
    const char* name;
    const char* stress;
    const char* axial;
    const char* lateral;
    bool exact;
    bool contact;  // apply zero_at_contact
  };
  const Layout layouts[] = {
      {"Mancos shale derived SI (UT Austin, SOURCES.md)", "axial_stress_mpa", "axial_strain", "radial_strain",
       true, false},
      {"GGG granite, English headers (Griffiths, SOURCES.md)", "axial_stress_mpa(", "axial_strain_gauge(",
       "radial_strain_gauge(", false, false},
      {"GGG granite, French headers (Griffiths, SOURCES.md)", "sigv(mpa)", "defax", "defrad", true, false},
      {"UCL uniaxial reduced (Zondervan, SOURCES.md)", "axial_stress_mpa", "axial_strain(",
       "circumferential_strain(", false, true},
  };
  for (const Layout& L : layouts) {
    ColumnSpec spec;
    spec.stress = find_prefix(t, L.stress, true);
    if (spec.stress < 0) spec.stress = find_prefix(t, L.stress, false);
    spec.axial = find_prefix(t, L.axial, L.exact);
    spec.lateral = find_prefix(t, L.lateral, L.exact);
    if (spec.stress < 0 || spec.axial < 0 || spec.lateral < 0) continue;
    spec.stress_scale = 1e6;
    MeasuredCurve c = build_curve(t, spec);
    c.columns = {t.header[spec.axial] + " as axial strain (fraction)",
                 t.header[spec.lateral] + " as lateral strain (fraction, expansion negative)",
                 t.header[spec.stress] + " as axial stress (MPa, x 1e6 to Pa)"};
    c.notes.push_back(std::string("layout: ") + L.name);
    for (const auto& s : c.columns) c.notes.push_back("read " + s);
    check_monotonic(c);
    check_loading_curve(c);
    if (L.contact) {
      c.notes.push_back("external LVDT axial strain: platen travel before contact removed");
      c = zero_at_contact(c, 0.01);
    }
    return c;
  }
  MeasuredCurve c = read_measured_csv(path);
  c.notes.insert(c.notes.begin(), "layout: the loop's generic format (no shared/data layout matched)");
  return c;
}

MeasuredCurve loading_branch(const MeasuredCurve& c, std::string* note) {
  MeasuredCurve b;
  b.has_lateral = c.has_lateral;
  b.source = c.source;
  b.columns = c.columns;
  b.notes = c.notes;
  if (c.size() == 0) return b;
  const std::size_t p = c.peak_index();
  const double peak = c.stress_Pa[p];
  const double drop = 0.05 * std::abs(peak);
  auto push = [&](std::size_t i) {
    b.axial_strain.push_back(c.axial_strain[i]);
    b.lateral_strain.push_back(c.lateral_strain[i]);
    b.stress_Pa.push_back(c.stress_Pa[i]);
    b.line.push_back(c.line.empty() ? 0 : c.line[i]);
  };
  push(0);
  double running = c.stress_Pa[0], low = running;
  std::size_t at_max = 0;
  bool unloaded = false;
  std::vector<std::string> loops;
  for (std::size_t i = 1; i <= p; ++i) {
    const double s = c.stress_Pa[i];
    if (s > running) {
      if (unloaded) {
        const int l0 = c.line.empty() ? static_cast<int>(at_max + 1) : c.line[at_max];
        loops.push_back(significant(running / 1e6, 3) + " MPa down to " + significant(low / 1e6, 3) +
                        " MPa (from line " + std::to_string(l0) + ")");
      }
      unloaded = false;
      running = s;
      low = s;
      at_max = i;
      push(i);
    } else {
      low = std::min(low, s);
      if (running - low >= drop) unloaded = true;
    }
  }
  if (note) {
    std::ostringstream o;
    const std::size_t dropped = p + 1 - b.size();
    o << "loading branch: the stress envelope (rows setting a new stress maximum) from line "
      << b.line.front() << " to the peak " << significant(peak / 1e6) << " MPa at line " << b.line.back()
      << "; " << b.size() << " rows kept, " << dropped << " dropped";
    if (loops.empty()) {
      o << "; no unload-reload loop (no drop of 5 % of peak before it)";
    } else {
      o << "; " << loops.size() << " unload-reload loop" << (loops.size() > 1 ? "s" : "") << " removed: ";
      for (std::size_t k = 0; k < loops.size(); ++k) o << (k ? "; " : "") << loops[k];
    }
    const MeasuredCurve post = post_peak_branch(c);
    if (p + 1 >= c.size())
      o << "; the record ends at the peak";
    else if (post.size() > 1)
      o << "; " << (c.size() - p - 1) << " rows after the peak (post-peak, to axial strain "
        << significant(post.axial_strain.back()) << ", stress " << significant(post.stress_Pa.back() / 1e6)
        << " MPa)";
    else
      o << "; " << (c.size() - p - 1)
        << " rows after the maximum without failure (the stress never falls 5 % below the "
           "maximum at larger axial strain; unloading): ignored";
    *note = o.str();
  }
  return b;
}

MeasuredCurve post_peak_branch(const MeasuredCurve& c) {
  MeasuredCurve b;
  b.has_lateral = c.has_lateral;
  b.source = c.source;
  if (c.size() == 0) return b;
  const std::size_t p = c.peak_index();
  double emax = c.axial_strain[p];
  for (std::size_t i = p; i < c.size(); ++i) {
    if (i > p && c.axial_strain[i] <= emax) continue;
    emax = c.axial_strain[i];
    b.axial_strain.push_back(c.axial_strain[i]);
    b.lateral_strain.push_back(c.lateral_strain[i]);
    b.stress_Pa.push_back(c.stress_Pa[i]);
    b.line.push_back(c.line.empty() ? 0 : c.line[i]);
  }
  // Not a failure unless the stress falls 5 % below the peak (GGG creeps a little at its maximum
  // stress, then unloads).
  const double lowest = *std::min_element(b.stress_Pa.begin(), b.stress_Pa.end());
  if (lowest > 0.95 * c.stress_Pa[p]) {
    b.axial_strain.resize(1);
    b.lateral_strain.resize(1);
    b.stress_Pa.resize(1);
    b.line.resize(1);
  }
  return b;
}

bool unloaded_without_failure(const MeasuredCurve& c) {
  if (c.size() == 0) return false;
  const std::size_t p = c.peak_index();
  if (p + 1 >= c.size() || post_peak_branch(c).size() > 1) return false;
  return *std::min_element(c.stress_Pa.begin() + static_cast<std::ptrdiff_t>(p), c.stress_Pa.end()) <
         0.95 * c.stress_Pa[p];
}

MeasuredCurve zero_at_contact(const MeasuredCurve& c, double fraction) {
  if (c.size() == 0) return c;
  const std::size_t p = c.peak_index();
  const double limit = fraction * c.stress_Pa[p];
  std::size_t k = c.size();
  for (std::size_t i = p; i-- > 0;)
    if (c.stress_Pa[i] <= limit) {
      k = i;
      break;
    }
  if (k == c.size() || k == 0) return c;
  MeasuredCurve z = c;
  const double ea = c.axial_strain[k], el = c.lateral_strain[k];
  z.axial_strain.assign(c.axial_strain.begin() + k, c.axial_strain.end());
  z.lateral_strain.assign(c.lateral_strain.begin() + k, c.lateral_strain.end());
  z.stress_Pa.assign(c.stress_Pa.begin() + k, c.stress_Pa.end());
  if (!c.line.empty()) z.line.assign(c.line.begin() + k, c.line.end());
  for (auto& e : z.axial_strain) e -= ea;
  for (auto& e : z.lateral_strain) e -= el;
  z.notes.push_back("zero at contact: the last row before the peak at or below " +
                    significant(fraction * 100.0) + " % of peak stress is line " +
                    std::to_string(c.line.empty() ? static_cast<int>(k + 1) : c.line[k]) + "; " +
                    std::to_string(k) + " rows before it dropped and axial strain " + significant(ea) +
                    ", lateral strain " + significant(el) + " subtracted");
  return z;
}

MeasuredCurve from_samples(const std::vector<Sample>& s, const std::string& source) {
  MeasuredCurve c;
  c.has_lateral = true;
  c.source = source;
  for (const Sample& a : s) {
    c.axial_strain.push_back(a.axial_strain);
    c.lateral_strain.push_back(a.lateral_strain);
    c.stress_Pa.push_back(a.axial_stress);
    c.line.push_back(0);
  }
  return c;
}

}  // namespace bpm2d
