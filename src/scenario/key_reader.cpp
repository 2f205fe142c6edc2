// The key engine's reader of whole files (key_table.h KeyReader): a root table's keys and
// sections against a table of keys, with near misses for typos, keys given twice and required keys.
#include <algorithm>
#include <set>

#include "lab/format.h"
#include "scenario/key_table.h"

namespace bpm2d {
namespace schema {

// ---------------------------------------------------------------------------------------------
// Reading a file's keys

struct KeyReader::Index {
  struct Entry {
    std::size_t key = 0;
    const Alias* alias = nullptr;  ///< null: the canonical name
  };
  std::map<std::string, std::map<std::string, Entry>> sections;  ///< "" = top level
  std::set<std::string> section_names;                           ///< non-empty sections
};

KeyReader::KeyReader(std::vector<const KeyInfo*> keys, std::vector<std::string> foreign_roots,
                     std::string listing)
    : keys_(std::move(keys)),
      foreign_(std::move(foreign_roots)),
      listing_(std::move(listing)),
      index_(std::make_unique<Index>()) {
  index_->sections[""];
  for (std::size_t i = 0; i < keys_.size(); ++i) {
    const KeyInfo& k = *keys_[i];
    auto& sec = index_->sections[k.section()];
    sec[k.name()] = {i, nullptr};
    for (const Alias& a : k.aliases) sec[a.name] = {i, &a};
    if (!k.section().empty()) index_->section_names.insert(k.section());
  }
}

KeyReader::~KeyReader() = default;

std::optional<std::pair<std::size_t, const Alias*>> KeyReader::find(const std::string& path) const {
  const auto dot = path.find('.');
  const std::string section = dot == std::string::npos ? "" : path.substr(0, dot);
  const std::string name = dot == std::string::npos ? path : path.substr(dot + 1);
  const auto sec = index_->sections.find(section);
  if (sec == index_->sections.end()) return std::nullopt;
  const auto it = sec->second.find(name);
  if (it == sec->second.end()) return std::nullopt;
  return std::make_pair(it->second.key, it->second.alias);
}

namespace {

std::string join_path(const std::string& section, const std::string& name) {
  return section.empty() ? name : section + "." + name;
}

bool before(const SourcePlace& a, const SourcePlace& b) {
  return a.line != b.line ? a.line < b.line : a.column < b.column;
}

struct Occurrence {
  SourcePlace place;
  std::string written;  ///< the name as written in its section
  bool alias = false;
};

/// The state of one read: where each key was written, to find a key given twice.
struct ReadState {
  const KeyReader& reader;
  KeysRead& out;
  std::vector<ScenarioIssue>& issues;
  std::map<std::string, std::vector<Occurrence>> occurrences;

  void entry(std::size_t i, const Alias* alias, const std::string& written_path, const toml::key& key,
             const toml::node& node) {
    const KeyInfo& spec = reader.key(i);
    occurrences[spec.path].push_back({place_of(key.source()), std::string(key.str()), alias != nullptr});
    if (std::optional<Value> v = read_value(spec, alias, written_path, key, node, issues))
      out.values.emplace_back(i, std::move(*v));
  }

  void given_and_twice() {
    for (const auto& [path, occ] : occurrences) {
      out.given[path] = occ.front().place;
      if (occ.size() < 2) continue;
      std::vector<Occurrence> sorted = occ;
      std::sort(sorted.begin(), sorted.end(),
                [](const Occurrence& a, const Occurrence& b) { return before(a.place, b.place); });
      const auto how = [](const Occurrence& o) {
        return std::string(o.alias ? "as alias '" : "as '") + o.written + "'";
      };
      std::string msg = "key '" + path + "' given twice (";
      if (sorted[0].alias) msg += "here " + how(sorted[0]) + ", ";
      msg += "also " + how(sorted[1]) + " at line " + std::to_string(sorted[1].place.line) + ")";
      issues.push_back({sorted[0].place, msg});
      out.given[path] = sorted[0].place;
    }
  }
};

/// "'material.Ec_GPa'" or "'material.emod' (alias of 'material.Ec_GPa')" for the nearest name, first
/// within `section`, then anywhere; empty when nothing is near enough.
std::string suggestion(const std::map<std::string, std::map<std::string, KeyReader::Index::Entry>>& sections,
                       const std::set<std::string>& section_names, const std::vector<std::string>& foreign,
                       const std::vector<const KeyInfo*>& keys, const std::string& section,
                       const std::string& bad) {
  const std::size_t limit = std::max<std::size_t>(2, bad.size() / 3);
  const auto best_in = [&](bool same_section) -> std::string {
    std::size_t best = limit + 1;
    std::string found;
    const auto consider = [&](const std::string& name, const std::string& shown) {
      const std::size_t dist = edit_distance(bad, name);
      if (dist < best && dist < std::max(name.size(), bad.size())) {
        best = dist;
        found = shown;
      }
    };
    for (const auto& [sec, names] : sections) {
      if (same_section && sec != section) continue;
      for (const auto& [name, entry] : names) {
        std::string shown = join_path(sec, name);  // (built by appending: GCC 12 -Wrestrict false alarm)
        shown.insert(0, 1, '\'');
        shown += '\'';
        if (entry.alias) shown += " (alias of '" + keys[entry.key]->path + "')";
        consider(name, shown);
      }
    }
    if (!same_section || section.empty()) {
      for (const std::string& sec : section_names) consider(sec, "'" + sec + "' (a section)");
      for (const std::string& sec : foreign) consider(sec, "'" + sec + "' (a section)");
    }
    return found;
  };
  std::string s = best_in(true);
  if (s.empty()) s = best_in(false);
  return s;
}

}  // namespace

void KeyReader::read_root(const toml::table& root, KeysRead& out, std::vector<ScenarioIssue>& issues,
                          bool check_required) const {
  const std::size_t first_issue = issues.size();
  ReadState st{*this, out, issues, {}};
  const auto unknown = [&](const std::string& section, const std::string& name, const toml::key& key) {
    // A key name no key comes near (a pasted line, a binary file) is shown cut short and gets no
    // suggestion; past the issues a reader would read, none is looked for (each costs an edit
    // distance to every key).
    constexpr std::size_t kLongest = 64;
    const std::string path = join_path(section, name);
    std::string msg =
        "unknown key '" + (path.size() > kLongest ? path.substr(0, kLongest) + "...' (" +
                                                        std::to_string(path.size()) + " characters)"
                                                  : path + "'");
    const std::string s =
        name.size() <= kLongest && issues.size() < kMaxScenarioIssuesShown
            ? suggestion(index_->sections, index_->section_names, foreign_, keys_, section, name)
            : std::string();
    msg += s.empty() ? listing_ : " \xE2\x80\x94 did you mean " + s + "?";
    issues.push_back({place_of(key.source()), msg});
  };
  const auto& top = index_->sections.at("");
  for (const auto& [key, node] : root) {
    const std::string name(key.str());
    if (const auto it = top.find(name); it != top.end()) {
      st.entry(it->second.key, it->second.alias, name, key, node);
    } else if (index_->section_names.count(name)) {
      const toml::table* sec = node.as_table();
      if (!sec) {
        issues.push_back({place_of(key.source()), "key '" + name + "' must be a table (a [" + name +
                                                      "] section), got " + toml_type_name(node)});
        continue;
      }
      const auto& names = index_->sections.at(name);
      for (const auto& [k, v] : *sec) {
        const std::string n(k.str());
        if (const auto e = names.find(n); e != names.end())
          st.entry(e->second.key, e->second.alias, join_path(name, n), k, v);
        else
          unknown(name, n, k);
      }
    } else if (std::find(foreign_.begin(), foreign_.end(), name) == foreign_.end()) {
      unknown("", name, key);
    }
  }
  st.given_and_twice();
  // toml++ keeps a table's keys in name order: put the issues back into file order.
  std::stable_sort(issues.begin() + static_cast<std::ptrdiff_t>(first_issue), issues.end(),
                   [](const ScenarioIssue& a, const ScenarioIssue& b) { return before(a.place, b.place); });
  if (!check_required) return;
  std::set<std::string> missing_sections;
  for (const KeyInfo* k : keys_) {
    if (!k->required || out.given.count(k->path)) continue;
    const std::string sec = k->section();
    const toml::node* sec_node = sec.empty() ? nullptr : root.get(sec);
    if (!sec.empty() && !sec_node) {
      if (missing_sections.insert(sec).second) issues.push_back({{}, "missing [" + sec + "] section"});
    } else {
      issues.push_back({sec_node ? place_of(sec_node->source()) : SourcePlace{},
                        (sec.empty() ? std::string() : "[" + sec + "] ") + "needs '" + k->name() + "'"});
    }
  }
}

bool KeyReader::read_path(const std::string& path, const toml::key& at_key, const toml::node& node,
                          KeysRead& out, std::vector<ScenarioIssue>& issues) const {
  const auto f = find(path);
  if (!f) {
    std::string msg = "unknown key '" + path + "'";
    const auto dot = path.find('.');
    const std::string s = suggestion(index_->sections, index_->section_names, {}, keys_,
                                     dot == std::string::npos ? "" : path.substr(0, dot),
                                     dot == std::string::npos ? path : path.substr(dot + 1));
    msg += s.empty() ? listing_ : " \xE2\x80\x94 did you mean " + s + "?";
    issues.push_back({place_of(at_key.source()), msg});
    return false;
  }
  if (std::optional<Value> v = read_value(*keys_[f->first], f->second, path, at_key, node, issues))
    out.values.emplace_back(f->first, std::move(*v));
  out.given.emplace(keys_[f->first]->path, place_of(at_key.source()));
  return true;
}

}  // namespace schema
}  // namespace bpm2d
