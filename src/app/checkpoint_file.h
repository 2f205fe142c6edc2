// The checkpoint file around the bytes of a World and its platen test (core/checkpoint.h,
// lab/platen_test.h): a header that says what the file is and who wrote it, the scenario it
// belongs to, and a checksum, written to a temporary name and renamed so that a file under the
// final name is always whole.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "core/bytes.h"

namespace bpm2d {

/// Bumped whenever the file's layout changes (the World's own bytes carry kWorldBytesVersion).
constexpr std::uint32_t kCheckpointFileVersion = 1;

/// What a checkpoint holds. The scenario is the resolved scenario text (scenario.toml), which
/// gives the World its rules on resume; `run` is the caller's own record (the genesis report,
/// timings) as JSON text.
struct CheckpointContents {
  std::string build_id;  ///< the build that wrote it (interrupt.h build_id())
  std::string scenario;  ///< the resolved scenario, TOML
  std::string world;     ///< serialize_world
  std::string test;      ///< serialize_platen_test
  std::string run;       ///< JSON
};

/// Writes the checkpoint to `path` (temporary name, then rename). Throws std::runtime_error.
void write_checkpoint_file(const std::filesystem::path& path, const CheckpointContents& c);

/// Reads a checkpoint back. Throws CheckpointError naming the file and what is wrong with it: not
/// a checkpoint, another file version or World version, truncated, or a checksum that does not
/// match (a damaged file). The build id is returned, not judged: the caller decides whether a
/// checkpoint from another build may be resumed (it may not give the same bits).
CheckpointContents read_checkpoint_file(const std::filesystem::path& path);

}  // namespace bpm2d
