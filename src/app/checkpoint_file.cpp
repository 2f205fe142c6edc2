#include "app/checkpoint_file.h"

#include <algorithm>
#include <fstream>
#include <iterator>

#include "app/output.h"
#include "core/checkpoint.h"
#include "core/state_hash.h"

namespace bpm2d {

namespace {

constexpr char kMagic[8] = {'B', 'P', 'M', '2', 'D', 'C', 'K', 'P'};

/// The payload after the header, in order; its checksum is in the header.
template <class A>
void io_payload(A& a, CheckpointContents& c) {
  io(a, c.build_id), io(a, c.scenario), io(a, c.world), io(a, c.test), io(a, c.run);
}

}  // namespace

void write_checkpoint_file(const std::filesystem::path& path, const CheckpointContents& c) {
  ByteWriter payload;
  io_payload(payload, const_cast<CheckpointContents&>(c));  // the writer only reads
  ByteWriter file;
  char magic[8];
  std::copy(std::begin(kMagic), std::end(kMagic), magic);
  file.bytes(magic, sizeof magic);
  std::uint32_t version = kCheckpointFileVersion, world_version = kWorldBytesVersion;
  std::uint64_t size = payload.out.size(), sum = fnv1a(payload.out);
  io(file, version), io(file, world_version), io(file, size), io(file, sum);
  file.out += payload.out;
  write_file_atomic(path, file.out);
}

CheckpointContents read_checkpoint_file(const std::filesystem::path& path) {
  const std::string where = "checkpoint '" + path.string() + "'";
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CheckpointError("cannot open " + where);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ByteReader r{bytes};
  try {
    char magic[8];
    r.bytes(magic, sizeof magic);
    if (!std::equal(std::begin(kMagic), std::end(kMagic), magic))
      throw CheckpointError("it is not a bpm2d checkpoint");
    std::uint32_t version = 0, world_version = 0;
    std::uint64_t size = 0, sum = 0;
    io(r, version), io(r, world_version), io(r, size), io(r, sum);
    if (version != kCheckpointFileVersion)
      throw CheckpointError("it is of file version " + std::to_string(version) +
                            "; this build reads version " + std::to_string(kCheckpointFileVersion));
    if (world_version != kWorldBytesVersion)
      throw CheckpointError("its World is of version " + std::to_string(world_version) +
                            "; this build reads version " + std::to_string(kWorldBytesVersion));
    if (bytes.size() - r.pos != size)
      throw CheckpointError("it holds " + std::to_string(bytes.size() - r.pos) +
                            " bytes after its header, not the " + std::to_string(size) +
                            " its header names: cut short or grown");
    const std::string_view payload = std::string_view(bytes).substr(r.pos);
    if (fnv1a(payload) != sum) throw CheckpointError("its checksum does not match: the file is damaged");
    CheckpointContents c;
    ByteReader p{payload};
    io_payload(p, c);
    if (p.pos != payload.size()) throw CheckpointError("it has bytes left over after its contents");
    return c;
  } catch (const CheckpointError& e) {
    throw CheckpointError(where + ": " + e.what());
  }
}

}  // namespace bpm2d
