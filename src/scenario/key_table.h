// One key-table engine for every TOML file bpm2d reads: a scenario (its sections and [render]), the
// values of [[timeline]] events, study files and calibration files. A table of keys, each with its
// kind, unit and scale to SI, range, one-line doc, aliases and an accessor into the struct it fills,
// drives the reading (every problem kept, with file:line:col, the key, and a near miss for a typo),
// the writing (TOML that reads back bit for bit) and the Markdown of `bpm2d keys`.
//
// Unit scaling is done in decimal (the shortest decimal of the value with its exponent shifted), not
// by a floating-point multiply: "Ec_GPa = 16.9" gives exactly the double nearest 16.9e9, as the
// struct default 16.9e9 does, and saving then loading gives the same bits back.
//
// Alternatives rejected: a reader per file kind (four readers had four error formats); pointer-to-
// member chains (nested members need two hops; an accessor lambda covers const and mutable use and a
// material section prefix).
#pragma once

#include <toml++/toml.h>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

namespace bpm2d {

/// A refused input file (scenario, study, calibration, targets): the message names the file, line
/// and key. `bpm2d` exits 2 for it.
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Where something sits in an input file; line 0 = nowhere (a default, or the whole file).
struct SourcePlace {
  std::uint32_t line = 0;    ///< 1-based
  std::uint32_t column = 0;  ///< 1-based; 0 = unknown
};

/// One refused key: the place and the message (without the "file:line:col: " prefix).
struct ScenarioIssue {
  SourcePlace place;
  std::string message;
};

SourcePlace place_of(const toml::source_region& r);

/// At most this many problems of one file are printed (the count of the rest follows them).
inline constexpr std::size_t kMaxScenarioIssuesShown = 25;

/// "file:line:col: message" (or "file:line:" / "file:" where the place is less known).
std::string format_scenario_issue(const std::string& source_name, const ScenarioIssue& issue);

/// Throws ScenarioError listing the issues (the first kMaxScenarioIssuesShown), each formatted.
[[noreturn]] void refuse_issues(const std::vector<ScenarioIssue>& issues, const std::string& source_name);

/// The table of `file`, read through read_input_file's refusals (lab/input_file.h); a syntax error
/// as "file:line:col: TOML syntax error: ...". `what` names the kind of file ("study file").
toml::table parse_toml_file(const std::filesystem::path& file, std::string_view what);

/// "file:line:col: ", the prefix of a message about what `region` holds.
std::string toml_place(const std::string& file, const toml::source_region& region);

/// A node's TOML type in the words of an error message ("float", "table", ...; "nothing" for none).
std::string toml_type_name(const toml::node& n);

/// A TOML basic string, quoted and escaped.
std::string toml_string(const std::string& s);

namespace schema {

enum class Kind { Real, Integer, Boolean, Text, Choice, TextList, RealList, RealRows };

using Value = std::variant<double, std::int64_t, bool, std::string, std::vector<std::string>,
                           std::vector<double>, std::vector<std::vector<double>>>;

struct Bound {
  double value;
  bool open;  ///< exclusive
};

struct Range {
  std::optional<Bound> lo, hi;
  bool even = false;  ///< integers: must be even (video frames are yuv420p)

  bool contains(double v) const;  ///< false for NaN
  /// "(0, 1]", "> 0", ">= 1", "any" (", even" when even); bounds shifted by 10^k (an alias's units).
  std::string text(int k = 0) const;
  bool two_sided() const { return lo && hi; }
};

inline Range any_value() { return {}; }
inline Range above(double lo) { return {Bound{lo, true}, std::nullopt}; }
inline Range at_least(double lo) { return {Bound{lo, false}, std::nullopt}; }
/// between('(', 0, 1, ']') is (0, 1].
inline Range between(char left, double lo, double hi, char right) {
  return {Bound{lo, left == '('}, Bound{hi, right == ')'}};
}
/// An even integer in [lo, hi].
inline Range even_between(double lo, double hi) { return {Bound{lo, false}, Bound{hi, false}, true}; }

/// The value times 10^k, computed on the shortest decimal of the value (exact for the values people
/// write: any decimal of up to 15 significant digits comes back as the double nearest it).
double shift10(double v, int k);
/// An SI value in a key's units (10^pow10 SI): the value that scales back to exactly `si` where one
/// is within 8 ulps, so that writing it and reading it back is exact.
double in_key_units(double si, int pow10);

struct Alias {
  std::string name;  ///< key name within the section
  int pow10 = 0;     ///< SI = value * 10^pow10
  std::string unit;
};

/// A key, apart from the struct it fills.
struct KeyInfo {
  std::string path;  ///< "section.key", or "key" at the top level
  Kind kind = Kind::Real;
  std::string unit;  ///< "GPa", "-" (dimensionless), "" (not a number)
  int pow10 = 0;     ///< SI = value * 10^pow10
  Range range;       ///< numbers, and each number of a list
  std::string doc;
  std::vector<Alias> aliases;
  std::vector<std::string> choices;  ///< Kind::Choice
  /// Appended to an out-of-range message; for a list, what its entries are ("layer names").
  std::string hint;
  /// Text and lists: the problem with a value of the right type, or "".
  std::function<std::string(const Value&)> check;
  std::string allowed_text = "any";                                 ///< Text, lists: what check allows
  std::int64_t int_max = std::numeric_limits<std::int64_t>::max();  ///< Integer: the field's type
  bool required = false;                                            ///< a file must give it
  std::string default_text;  ///< what `bpm2d keys` shows as the default when not the getter's value

  std::string section() const;
  std::string name() const;
};

/// Reads one TOML value for `key` (written as `written_path`, through `alias` when not null): the
/// value in SI, or none with an issue placed at the key for a wrong type, at the value for a wrong
/// value of the right type (out of range, not a choice, refused by the check).
std::optional<Value> read_value(const KeyInfo& key, const Alias* alias, const std::string& written_path,
                                const toml::key& at_key, const toml::node& node,
                                std::vector<ScenarioIssue>& issues);

/// The value as a TOML literal in the key's units, which reads back as exactly the same value.
std::string value_text(const KeyInfo& key, const Value& v);
/// The key's TOML type in words ("float", "integer", "boolean", "string", "array of strings", ...).
std::string type_text(const KeyInfo& key);
/// What the key allows ("(0, 1]", "true, false", "\"a\", \"b\"", ...).
std::string allowed_values(const KeyInfo& key);
/// A Markdown table cell: '|' escaped.
std::string markdown_cell(const std::string& s);
/// The head of keys_markdown's table, and one row of it (the default, or "(required)").
std::string markdown_head();
std::string markdown_row(const KeyInfo& key, const Value& default_value);

/// A key of a struct T.
template <class T>
struct Key : KeyInfo {
  std::function<void(T&, const Value&)> set;  ///< SI value in
  std::function<Value(const T&)> get;         ///< SI value out
};

// The factories take `field`, a generic accessor [](auto& t) -> auto& { return t.x.y; }, usable on
// const and mutable targets alike: BPM2D_KEY_FIELD(x.y) writes one.
#define BPM2D_KEY_FIELD(member) \
  [](auto& t) -> auto& { return t.member; }

template <class T, class Access>
Key<T> real_key(std::string path, std::string unit, int pow10, Range range, std::string doc, Access field,
                std::vector<Alias> aliases = {}) {
  Key<T> k;
  k.path = std::move(path);
  k.kind = Kind::Real;
  k.unit = std::move(unit);
  k.pow10 = pow10;
  k.range = range;
  k.doc = std::move(doc);
  k.aliases = std::move(aliases);
  k.set = [field](T& s, const Value& v) { field(s) = std::get<double>(v); };
  k.get = [field](const T& s) { return Value{static_cast<double>(field(s))}; };
  return k;
}

template <class T, class Access>
Key<T> integer_key(std::string path, Range range, std::string doc, Access field) {
  Key<T> k;
  k.path = std::move(path);
  k.kind = Kind::Integer;
  k.unit = "-";
  k.range = range;
  k.doc = std::move(doc);
  using F = std::remove_cvref_t<decltype(field(std::declval<T&>()))>;
  if constexpr (std::numeric_limits<F>::max() < std::numeric_limits<std::int64_t>::max()) {
    k.int_max = static_cast<std::int64_t>(std::numeric_limits<F>::max());
  }
  k.set = [field](T& s, const Value& v) { field(s) = static_cast<F>(std::get<std::int64_t>(v)); };
  k.get = [field](const T& s) { return Value{static_cast<std::int64_t>(field(s))}; };
  return k;
}

/// A key whose field holds the value as the engine reads it (a flag, a text, a list).
template <class T, class V, class Access>
Key<T> direct_key(std::string path, Kind kind, std::string doc, Access field) {
  Key<T> k;
  k.path = std::move(path);
  k.kind = kind;
  k.doc = std::move(doc);
  k.set = [field](T& s, const Value& v) { field(s) = std::get<V>(v); };
  k.get = [field](const T& s) { return Value{V(field(s))}; };
  return k;
}

template <class T, class Access>
Key<T> bool_key(std::string path, std::string doc, Access field) {
  return direct_key<T, bool>(std::move(path), Kind::Boolean, std::move(doc), field);
}

template <class T, class Access>
Key<T> text_key(std::string path, std::string doc, Access field,
                std::function<std::string(const std::string&)> check = {}, std::string allowed = "any") {
  Key<T> k = direct_key<T, std::string>(std::move(path), Kind::Text, std::move(doc), field);
  if (check) k.check = [check](const Value& v) { return check(std::get<std::string>(v)); };
  k.allowed_text = std::move(allowed);
  return k;
}

template <class T, class E, class Access>
Key<T> choice_key(std::string path, std::string doc, std::vector<std::pair<std::string, E>> options,
                  Access field) {
  Key<T> k;
  k.path = std::move(path);
  k.kind = Kind::Choice;
  k.doc = std::move(doc);
  for (const auto& o : options) k.choices.push_back(o.first);
  k.set = [field, options](T& s, const Value& v) {
    for (const auto& o : options) {
      if (o.first == std::get<std::string>(v)) field(s) = o.second;
    }
  };
  k.get = [field, options](const T& s) {
    for (const auto& o : options) {
      if (o.second == field(s)) return Value{o.first};
    }
    return Value{std::string("?")};
  };
  return k;
}

/// An array of strings; `check` sees the whole list, `hint` says what its entries are.
template <class T, class Access>
Key<T> text_list_key(std::string path, std::string doc, Access field,
                     std::function<std::string(const std::vector<std::string>&)> check = {},
                     std::string hint = {}, std::string allowed = "strings") {
  Key<T> k = direct_key<T, std::vector<std::string>>(std::move(path), Kind::TextList, std::move(doc), field);
  k.hint = std::move(hint);
  k.allowed_text = std::move(allowed);
  if (check) k.check = [check](const Value& v) { return check(std::get<std::vector<std::string>>(v)); };
  return k;
}

/// A non-empty array of numbers (no unit scaling).
template <class T, class Access>
Key<T> real_list_key(std::string path, std::string doc, Access field) {
  Key<T> k = direct_key<T, std::vector<double>>(std::move(path), Kind::RealList, std::move(doc), field);
  k.unit = "-";
  k.allowed_text = "numbers";
  return k;
}

/// A non-empty array of non-empty arrays of numbers.
template <class T, class Access>
Key<T> real_rows_key(std::string path, std::string doc, Access field) {
  Key<T> k =
      direct_key<T, std::vector<std::vector<double>>>(std::move(path), Kind::RealRows, std::move(doc), field);
  k.unit = "-";
  k.allowed_text = "arrays of numbers";
  return k;
}

/// A Markdown table of a table's keys: key, type, unit, default (from `defaults`), allowed values,
/// aliases and description.
template <class T>
std::string keys_markdown(const std::vector<Key<T>>& keys, const T& defaults) {
  std::string md = markdown_head();
  for (const Key<T>& k : keys) md += markdown_row(k, k.get(defaults));
  return md;
}

/// A key made required: a file without it is refused.
template <class T>
Key<T> required(Key<T> k) {
  k.required = true;
  return k;
}

/// What reading a file's keys gave, before they are applied: each value read, by its key's place in
/// the table, in the order read; and where each key (canonical path) was written.
struct KeysRead {
  std::vector<std::pair<std::size_t, Value>> values;
  std::map<std::string, SourcePlace> given;
};

/// The reader of a table of keys, apart from the struct they fill.
class KeyReader {
 public:
  /// `keys` in table order; `foreign_roots` are the root keys another reader takes ([[timeline]], a
  /// study's [set]): skipped here, and offered as near misses; `listing` follows an unknown key
  /// that has no near miss (" (`bpm2d keys` lists them all)").
  KeyReader(std::vector<const KeyInfo*> keys, std::vector<std::string> foreign_roots, std::string listing);
  ~KeyReader();
  KeyReader(const KeyReader&) = delete;
  KeyReader& operator=(const KeyReader&) = delete;

  /// Every key of a file's root table: known keys read, sections of them opened, unknown keys and
  /// sections named with a near miss, a key given twice (by its name and an alias) named at both;
  /// `check_required`: a required key missing (after the others). Issues in file order.
  void read_root(const toml::table& root, KeysRead& out, std::vector<ScenarioIssue>& issues,
                 bool check_required = true) const;
  /// One key by its path (canonical or alias) with a value node (a study's [set] entry, a number set
  /// by a procedure): false with an issue when no key has that path.
  bool read_path(const std::string& path, const toml::key& at_key, const toml::node& node, KeysRead& out,
                 std::vector<ScenarioIssue>& issues) const;
  /// The key at a path (canonical or alias) and the alias it was named by (null: canonical); none
  /// when no key has that path.
  std::optional<std::pair<std::size_t, const Alias*>> find(const std::string& path) const;
  const KeyInfo& key(std::size_t i) const { return *keys_[i]; }

  struct Index;  ///< names by section (key_reader.cpp)

 private:
  std::vector<const KeyInfo*> keys_;
  std::vector<std::string> foreign_;
  std::string listing_;
  std::unique_ptr<Index> index_;
};

/// A table of keys of a struct T and its reader.
template <class T>
class KeyTable {
 public:
  KeyTable(std::vector<Key<T>> keys, std::vector<std::string> foreign_roots, std::string listing)
      : keys_(std::move(keys)), reader_(pointers(keys_), std::move(foreign_roots), std::move(listing)) {}

  const std::vector<Key<T>>& keys() const { return keys_; }
  const KeyReader& reader() const { return reader_; }

  /// Reads a file's root table onto `target`; returns where each key was given.
  std::map<std::string, SourcePlace> read(const toml::table& root, T& target,
                                          std::vector<ScenarioIssue>& issues,
                                          bool check_required = true) const {
    KeysRead r;
    reader_.read_root(root, r, issues, check_required);
    apply(r, target);
    return std::move(r.given);
  }
  void apply(const KeysRead& r, T& target) const {
    for (const auto& [i, v] : r.values) keys_[i].set(target, v);
  }
  const Key<T>* find(const std::string& path) const {
    const auto f = reader_.find(path);
    return f ? &keys_[f->first] : nullptr;
  }

 private:
  static std::vector<const KeyInfo*> pointers(const std::vector<Key<T>>& keys) {
    std::vector<const KeyInfo*> p;
    for (const Key<T>& k : keys) p.push_back(&k);
    return p;
  }
  std::vector<Key<T>> keys_;
  KeyReader reader_;
};

}  // namespace schema
}  // namespace bpm2d
