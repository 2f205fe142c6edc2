#include "app/kept_runs.h"

#include <cstdio>
#include <fstream>
#include <iterator>

#include "app/interrupt.h"
#include "app/output.h"
#include "core/bytes.h"
#include "core/state_hash.h"
#include "scenario/scenario_schema.h"

namespace bpm2d {

namespace {
constexpr char kMagic[] = "bpm2d kept run 1\n";  // then checksum, build id, scenario, payload

template <class A>
void io_record(A& a, std::string& build, std::string& scenario, std::string& payload) {
  io(a, build), io(a, scenario), io(a, payload);
}
}  // namespace

KeptRuns::KeptRuns(std::filesystem::path dir, bool reuse) : dir_(std::move(dir)), reuse_(reuse) {
  if (!reuse_) std::filesystem::remove_all(dir_);
  std::filesystem::create_directories(dir_);
}

std::filesystem::path KeptRuns::file_of(const std::string& scenario_text) const {
  Fnv1a h;
  h.bytes(scenario_text.data(), scenario_text.size());
  char name[32];
  std::snprintf(name, sizeof name, "%016llx.run", static_cast<unsigned long long>(h.h));
  return dir_ / name;
}

std::optional<std::string> KeptRuns::find(const Scenario& s) const {
  if (!reuse_) return std::nullopt;
  const std::string text = scenario_to_toml(s);
  std::ifstream in(file_of(text), std::ios::binary);
  if (!in) return std::nullopt;
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string_view magic(kMagic);
  if (bytes.compare(0, magic.size(), magic) != 0) return std::nullopt;
  std::string build, scenario, payload;
  try {
    ByteReader r{std::string_view(bytes).substr(magic.size())};
    std::uint64_t sum = 0;
    io(r, sum);
    const std::string_view record = r.in.substr(r.pos);
    if (fnv1a(record) != sum) return std::nullopt;  // a damaged file: the run is run again
    io_record(r, build, scenario, payload);
    if (r.pos != r.in.size()) return std::nullopt;
  } catch (const CheckpointError&) {
    return std::nullopt;
  }
  if (build != build_id() || scenario != text) return std::nullopt;
  ++taken_;
  return payload;
}

void KeptRuns::keep(const Scenario& s, const std::string& payload) const {
  std::string build = build_id(), scenario = scenario_to_toml(s), p = payload;
  ByteWriter record;
  io_record(record, build, scenario, p);
  ByteWriter head;
  std::uint64_t sum = fnv1a(record.out);
  io(head, sum);
  write_file_atomic(file_of(scenario), std::string(kMagic) + head.out + record.out);
}

}  // namespace bpm2d
