#include "scenario/key_table.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <set>

#include "lab/format.h"
#include "lab/input_file.h"

namespace bpm2d {

// ---------------------------------------------------------------------------------------------
// Files and messages

SourcePlace place_of(const toml::source_region& r) {
  return {static_cast<std::uint32_t>(r.begin.line), static_cast<std::uint32_t>(r.begin.column)};
}

std::string format_scenario_issue(const std::string& source_name, const ScenarioIssue& issue) {
  std::string s = source_name + ":";
  if (issue.place.line > 0) {
    s += std::to_string(issue.place.line) + ":";
    if (issue.place.column > 0) s += std::to_string(issue.place.column) + ":";
  }
  return s + " " + issue.message;
}

void refuse_issues(const std::vector<ScenarioIssue>& issues, const std::string& source_name) {
  std::string message;
  for (std::size_t i = 0; i < issues.size() && i < kMaxScenarioIssuesShown; ++i) {
    if (!message.empty()) message += "\n";
    message += format_scenario_issue(source_name, issues[i]);
  }
  if (issues.size() > kMaxScenarioIssuesShown)
    message += "\n" + source_name + ": and " + std::to_string(issues.size() - kMaxScenarioIssuesShown) +
               " more problems (the first " + std::to_string(kMaxScenarioIssuesShown) + " are shown)";
  throw ScenarioError(message);
}

toml::table parse_toml_file(const std::filesystem::path& file, std::string_view what) {
  std::string text;
  try {
    text = read_input_file(file, what);
  } catch (const InputError& e) {
    throw ScenarioError(e.what());
  }
  try {
    return toml::parse(text, file.string());
  } catch (const toml::parse_error& e) {
    throw ScenarioError(file.string() + ":" + std::to_string(e.source().begin.line) + ":" +
                        std::to_string(e.source().begin.column) +
                        ": TOML syntax error: " + std::string(e.description()));
  }
}

std::string toml_type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table: return "table";
    case toml::node_type::array: return "array";
    case toml::node_type::string: return "string";
    case toml::node_type::integer: return "integer";
    case toml::node_type::floating_point: return "float";
    case toml::node_type::boolean: return "boolean";
    case toml::node_type::date: return "date";
    case toml::node_type::time: return "time";
    case toml::node_type::date_time: return "date-time";
    default: return "nothing";
  }
}

std::string toml_place(const std::string& file, const toml::source_region& r) {
  return file + ":" + std::to_string(r.begin.line) + ":" + std::to_string(r.begin.column) + ": ";
}

std::string toml_string(const std::string& s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (ch) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (c < 0x20 || c == 0x7F) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04X", c);
          out += buf;
        } else {
          out += ch;
        }
    }
  }
  return out + "\"";
}

namespace schema {

// ---------------------------------------------------------------------------------------------
// Numbers

double shift10(double v, int k) {
  if (k == 0 || v == 0.0 || !std::isfinite(v)) return v;
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::scientific);
  std::string s(buf, res.ptr);
  const auto e = s.find('e');
  const int exponent = std::stoi(s.substr(e + 1)) + k;
  s = s.substr(0, e) + "e" + std::to_string(exponent);
  double out = 0.0;
  const auto back = std::from_chars(s.data(), s.data() + s.size(), out);
  if (back.ec == std::errc::result_out_of_range) return v * std::pow(10.0, k);  // over/underflow
  return out;
}

double in_key_units(double si, int pow10) {
  const double v = shift10(si, -pow10);
  if (shift10(v, pow10) == si) return v;
  double up = v, down = v;
  for (int i = 0; i < 8; ++i) {
    up = std::nextafter(up, std::numeric_limits<double>::infinity());
    down = std::nextafter(down, -std::numeric_limits<double>::infinity());
    if (shift10(up, pow10) == si) return up;
    if (shift10(down, pow10) == si) return down;
  }
  return v;
}

bool Range::contains(double v) const {
  if (lo && !(lo->open ? v > lo->value : v >= lo->value)) return false;
  if (hi && !(hi->open ? v < hi->value : v <= hi->value)) return false;
  return true;
}

std::string Range::text(int k) const {
  const auto b = [k](const Bound& x) { return number_text(shift10(x.value, k)); };
  std::string s;
  if (lo && hi)
    s = std::string(lo->open ? "(" : "[") + b(*lo) + ", " + b(*hi) + (hi->open ? ")" : "]");
  else if (lo)
    s = std::string(lo->open ? "> " : ">= ") + b(*lo);
  else if (hi)
    s = std::string(hi->open ? "< " : "<= ") + b(*hi);
  else
    s = "any";
  return even ? s + ", even" : s;
}

std::string KeyInfo::section() const {
  const auto dot = path.find('.');
  return dot == std::string::npos ? std::string() : path.substr(0, dot);
}

std::string KeyInfo::name() const {
  const auto dot = path.find('.');
  return dot == std::string::npos ? path : path.substr(dot + 1);
}

// ---------------------------------------------------------------------------------------------
// Reading one value

namespace {

/// A number of a file: a float, or an integer taken as one.
std::optional<double> number_of(const toml::node& node) {
  if (const auto* f = node.as_floating_point()) return f->get();
  if (const auto* i = node.as_integer()) return static_cast<double>(i->get());
  return std::nullopt;
}

/// "must be in [0, 1], got 2" for a number out of the key's range; "" when inside.
std::string range_problem(const KeyInfo& k, double v) {
  if (!std::isfinite(v)) return "must be a finite number, got " + number_text(v);
  if (k.range.contains(v)) return {};
  return std::string("must be ") + (k.range.two_sided() ? "in " : "") + k.range.text() + ", got " +
         number_text(v);
}

/// The numbers of an array node, each in range; the problem or "".
std::string read_numbers(const KeyInfo& k, const toml::array& a, std::vector<double>& out) {
  for (const toml::node& el : a) {
    const std::optional<double> v = number_of(el);
    if (!v) return "must hold only numbers, got " + toml_type_name(el);
    if (std::string p = range_problem(k, *v); !p.empty()) return "holds a number that " + p;
    out.push_back(*v);
  }
  return {};
}

std::optional<Value> read_real(const KeyInfo& spec, const Alias* alias, const std::string& what,
                               SourcePlace at_key, SourcePlace at_value, const toml::node& node,
                               std::vector<ScenarioIssue>& issues) {
  const std::optional<double> read = number_of(node);
  if (!read) {
    issues.push_back({at_key, what + " must be a number, got " + toml_type_name(node)});
    return std::nullopt;
  }
  const double v = *read;
  const int unit_pow10 = alias ? alias->pow10 : spec.pow10;
  const std::string& unit = alias ? alias->unit : spec.unit;
  if (!std::isfinite(v)) {
    issues.push_back({at_value, what + " must be a finite number, got " + number_text(v)});
    return std::nullopt;
  }
  // The range is in the canonical key's units; check the value in those units.
  if (!spec.range.contains(shift10(v, unit_pow10 - spec.pow10))) {
    std::string msg =
        what + " must be " + (spec.range.two_sided() ? "in " : "") + spec.range.text(spec.pow10 - unit_pow10);
    if (alias && unit != "-") msg += " " + unit;
    msg += ", got " + number_text(v);
    if (!spec.hint.empty()) msg += ": " + spec.hint;
    issues.push_back({at_value, msg});
    return std::nullopt;
  }
  // PFC's names take Pa: "emod = 16.9" is a modulus written in GPa, not a material of 16.9 Pa.
  if (alias && unit == "Pa" && v > 0.0 && v < 1e3) {
    issues.push_back({at_value, what + " is in Pa, got " + number_text(v) +
                                    " Pa, which no rock has (moduli 1e9 to 1e11 Pa, strengths 1e5 to 1e9 "
                                    "Pa): write it in Pa (" +
                                    number_text(v) + "e9 for GPa, " + number_text(v) +
                                    "e6 for MPa), or use '" + spec.path + "' in " + spec.unit});
    return std::nullopt;
  }
  const double si = shift10(v, unit_pow10);
  if (!std::isfinite(si)) {
    issues.push_back({at_value, what + " is too large, got " + number_text(v)});
    return std::nullopt;
  }
  return Value{si};
}

std::optional<Value> read_integer(const KeyInfo& spec, const std::string& what, SourcePlace at_key,
                                  SourcePlace at_value, const toml::node& node,
                                  std::vector<ScenarioIssue>& issues) {
  const auto* i = node.as_integer();
  if (!i) {
    issues.push_back({at_key, what + " must be an integer, got " + toml_type_name(node)});
    return std::nullopt;
  }
  const std::int64_t v = i->get();
  if (!spec.range.contains(static_cast<double>(v)) || (spec.range.even && v % 2 != 0)) {
    issues.push_back({at_value, what + " must be " + (spec.range.two_sided() ? "in " : "") +
                                    spec.range.text() + ", got " + std::to_string(v)});
    return std::nullopt;
  }
  if (v > spec.int_max) {
    issues.push_back(
        {at_value, what + " must be <= " + std::to_string(spec.int_max) + ", got " + std::to_string(v)});
    return std::nullopt;
  }
  return Value{v};
}

std::optional<Value> read_list(const KeyInfo& spec, const std::string& what, SourcePlace at_key,
                               const toml::node& node, std::vector<ScenarioIssue>& issues) {
  const auto fail = [&](const std::string& problem) -> std::optional<Value> {
    issues.push_back({at_key, what + " " + problem});
    return std::nullopt;
  };
  const std::string hint = spec.hint.empty() ? "" : " (" + spec.hint + ")";
  const toml::array* a = node.as_array();
  Value value;
  switch (spec.kind) {
    case Kind::TextList: {
      if (!a) return fail("must be an array of strings" + hint + ", got " + toml_type_name(node));
      std::vector<std::string> names;
      for (const toml::node& el : *a) {
        const auto* s = el.as_string();
        if (!s) return fail("must hold only strings" + hint + ", got " + toml_type_name(el));
        names.push_back(s->get());
      }
      value = std::move(names);
      break;
    }
    case Kind::RealList: {
      if (!a || a->empty())
        return fail("must be a non-empty array of numbers, got " +
                    (a ? "an empty array" : toml_type_name(node)));
      std::vector<double> numbers;
      if (std::string p = read_numbers(spec, *a, numbers); !p.empty()) return fail(p);
      value = std::move(numbers);
      break;
    }
    default: {  // Kind::RealRows
      if (!a || a->empty())
        return fail("must be a non-empty array of arrays of numbers, got " +
                    (a ? "an empty array" : toml_type_name(node)));
      std::vector<std::vector<double>> rows;
      for (const toml::node& el : *a) {
        const toml::array* row = el.as_array();
        if (!row || row->empty()) {
          issues.push_back({place_of(el.source()), what +
                                                       " must hold only non-empty arrays of numbers, got " +
                                                       (row ? "an empty array" : toml_type_name(el))});
          return std::nullopt;
        }
        rows.emplace_back();
        if (std::string p = read_numbers(spec, *row, rows.back()); !p.empty()) {
          issues.push_back({place_of(el.source()), what + " " + p});
          return std::nullopt;
        }
      }
      value = std::move(rows);
      break;
    }
  }
  if (spec.check)
    if (const std::string problem = spec.check(value); !problem.empty()) {
      issues.push_back({place_of(node.source()), what + " " + problem});
      return std::nullopt;
    }
  return value;
}

}  // namespace

std::optional<Value> read_value(const KeyInfo& spec, const Alias* alias, const std::string& written_path,
                                const toml::key& key, const toml::node& node,
                                std::vector<ScenarioIssue>& issues) {
  const SourcePlace at_key = place_of(key.source());
  const SourcePlace at_value = place_of(node.source());
  const std::string what = "key '" + written_path + "'";
  const std::string got = ", got " + toml_type_name(node);
  switch (spec.kind) {
    case Kind::Real: return read_real(spec, alias, what, at_key, at_value, node, issues);
    case Kind::Integer: return read_integer(spec, what, at_key, at_value, node, issues);
    case Kind::Boolean: {
      const auto* b = node.as_boolean();
      if (!b) {
        issues.push_back({at_key, what + " must be a boolean (true or false)" + got});
        return std::nullopt;
      }
      return Value{b->get()};
    }
    case Kind::Text: {
      const auto* s = node.as_string();
      if (!s) {
        issues.push_back({at_key, what + " must be a string" + got});
        return std::nullopt;
      }
      if (spec.check) {
        if (const std::string problem = spec.check(Value{s->get()}); !problem.empty()) {
          issues.push_back({at_value, what + " " + problem + ", got " + in_quotes(s->get())});
          return std::nullopt;
        }
      }
      return Value{s->get()};
    }
    case Kind::Choice: {
      const auto* s = node.as_string();
      if (!s) {
        issues.push_back({at_key, what + " must be one of " + quoted_list(spec.choices) + got});
        return std::nullopt;
      }
      const std::string& v = s->get();
      if (std::find(spec.choices.begin(), spec.choices.end(), v) == spec.choices.end()) {
        std::string msg = what + " must be one of " + quoted_list(spec.choices) + ", got " + in_quotes(v);
        msg += did_you_mean(v, spec.choices, '"');
        issues.push_back({at_value, msg});
        return std::nullopt;
      }
      return Value{v};
    }
    case Kind::TextList:
    case Kind::RealList:
    case Kind::RealRows: return read_list(spec, what, at_key, node, issues);
  }
  return std::nullopt;
}

// ---------------------------------------------------------------------------------------------
// Writing and documenting

std::string value_text(const KeyInfo& k, const Value& v) {
  const auto numbers = [](const std::vector<double>& xs) {
    std::string s = "[";
    for (const double x : xs) s += (s.size() > 1 ? ", " : "") + toml_float_text(x);
    return s + "]";
  };
  switch (k.kind) {
    case Kind::Real: return toml_float_text(in_key_units(std::get<double>(v), k.pow10));
    case Kind::Integer: return std::to_string(std::get<std::int64_t>(v));
    case Kind::Boolean: return std::get<bool>(v) ? "true" : "false";
    case Kind::Text:
    case Kind::Choice: return toml_string(std::get<std::string>(v));
    case Kind::TextList: {
      std::string s = "[";
      for (const std::string& n : std::get<std::vector<std::string>>(v))
        s += (s.size() > 1 ? ", " : "") + toml_string(n);
      return s + "]";
    }
    case Kind::RealList: return numbers(std::get<std::vector<double>>(v));
    case Kind::RealRows: {
      std::string s = "[";
      for (const std::vector<double>& row : std::get<std::vector<std::vector<double>>>(v))
        s += (s.size() > 1 ? ", " : "") + numbers(row);
      return s + "]";
    }
  }
  return {};
}

std::string type_text(const KeyInfo& k) {
  switch (k.kind) {
    case Kind::Real: return "float";
    case Kind::Integer: return "integer";
    case Kind::Boolean: return "boolean";
    case Kind::Text:
    case Kind::Choice: return "string";
    case Kind::TextList: return "array of strings";
    case Kind::RealList: return "array of floats";
    case Kind::RealRows: return "array of arrays of floats";
  }
  return "?";
}

std::string allowed_values(const KeyInfo& k) {
  switch (k.kind) {
    case Kind::Real:
    case Kind::Integer: return k.range.text();
    case Kind::Boolean: return "true, false";
    case Kind::Choice: return quoted_list(k.choices);
    default: return k.allowed_text;
  }
}

std::string markdown_cell(const std::string& s) {
  std::string out;
  for (const char c : s) {
    if (c == '|')
      out += "\\|";
    else
      out += c;
  }
  return out;
}

std::string markdown_head() {
  return "| key | type | unit | default | allowed | aliases | description |\n"
         "|---|---|---|---|---|---|---|\n";
}

std::string markdown_row(const KeyInfo& k, const Value& default_value) {
  std::string aliases;
  for (const Alias& a : k.aliases) {
    aliases += (aliases.empty() ? "" : ", ") + std::string("`") + a.name + "`";
    if (a.unit != k.unit) aliases += " (" + a.unit + ")";
  }
  const std::string dflt = k.required ? "(required)"
                           : !k.default_text.empty()
                               ? k.default_text
                               : "`" + markdown_cell(value_text(k, default_value)) + "`";
  return "| `" + k.path + "` | " + type_text(k) + " | " + k.unit + " | " + dflt + " | " +
         markdown_cell(allowed_values(k)) + " | " + aliases + " | " + markdown_cell(k.doc) + " |\n";
}

}  // namespace schema
}  // namespace bpm2d
