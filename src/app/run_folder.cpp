// A run's output folder (app/run.h): the previous run's files cleared before a new one writes, the
// result files, and the list of what was written with the PARTIAL marker of an incomplete run.
#include <fstream>
#include <span>

#include "app/output.h"
#include "app/run.h"
#include "scenario/scenario_schema.h"

namespace bpm2d {

void write_run_files(const std::filesystem::path& dir, const World& world, const Scenario& s,
                     const nlohmann::json& summary, const PlatenTestResult& test) {
  std::filesystem::create_directories(dir);
  write_file_atomic(dir / "series.csv", series_csv(test));
  write_file_atomic(dir / "cracks.csv", cracks_csv(world, test));
  write_file_atomic(dir / "scenario.toml", scenario_to_toml(s));
  // summary.json holds only what the scenario and seed determine (it is compared bit for bit);
  // wall-clock times go to timing.json.
  write_file_atomic(dir / "summary.json", summary.dump(2) + "\n");
}

namespace {
constexpr const char* kRunFiles[] = {"series.csv",  "cracks.csv",       "scenario.toml",   "summary.json",
                                     "timing.json", "curves.png",       "crack_kinds.csv", "crack_kinds.png",
                                     "live.png",    "checkpoint.bpm2d", "outputs.txt"};

/// A name a run's writers leave behind when they are killed mid-write: "x.tmp" or "x.tmp.<pid>".
bool is_temporary_name(const std::string& name) {
  const auto at = name.rfind(".tmp");
  if (at == std::string::npos || at == 0) return false;
  const std::string rest = name.substr(at + 4);
  if (rest.empty()) return true;
  return rest[0] == '.' && rest.size() > 1 && rest.find_first_not_of("0123456789", 1) == std::string::npos;
}
}  // namespace

std::span<const char* const> run_file_names() { return kRunFiles; }

void remove_temporary_files(const std::filesystem::path& dir) {
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    if (entry.is_regular_file() && is_temporary_name(entry.path().filename().string()))
      std::filesystem::remove(entry.path());
}

void prepare_run_folder(const std::filesystem::path& dir, const std::string& started) {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  std::vector<fs::path> old;
  for (const char* f : kRunFiles) old.push_back(dir / f);
  // The previous run's captures, as it listed them; only plain relative paths inside the folder.
  if (std::ifstream list(dir / "outputs.txt"); list) {
    for (std::string line; std::getline(list, line);) {
      const fs::path rel(line);
      if (line.empty() || rel.is_absolute() || line.find("..") != std::string::npos) continue;
      old.push_back(dir / rel);
    }
  }
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.is_regular_file() && is_temporary_name(entry.path().filename().string()))
      old.push_back(entry.path());
  std::error_code ec;
  for (const auto& f : old) {
    fs::remove(f, ec);
    if (ec)
      throw std::runtime_error("cannot remove the previous run's '" + f.string() + "': " + ec.message());
  }
  write_file_atomic(dir / "PARTIAL", started);
}

void finish_run_folder(const std::filesystem::path& dir, const std::vector<std::string>& written,
                       const std::string& partial_note) {
  std::string list;
  for (const auto& f : written) list += f + "\n";
  write_file_atomic(dir / "outputs.txt", list);
  if (partial_note.empty())
    std::filesystem::remove(dir / "PARTIAL");
  else
    write_file_atomic(dir / "PARTIAL", partial_note);
}

std::filesystem::path run_folder(const Scenario& s, const RunOptions& opt) {
  return !opt.out_dir.empty()    ? opt.out_dir
         : !s.output.dir.empty() ? std::filesystem::path(s.output.dir)
                                 : std::filesystem::path("captures") / s.name;
}

}  // namespace bpm2d
