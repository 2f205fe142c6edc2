// Reading an input file (scenario, study, calibration, targets, measured curve) as a whole, with
// the refusals every reader needs before it parses: a path that is not a regular file is refused
// by what it is (a directory would otherwise read as an empty file, that is as the defaults; a FIFO
// would block the run forever; /dev/null reads as empty), and so is a file too large to be one.
#pragma once

#include <cstddef>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace bpm2d {

/// A refused input file; the message names the file and the reason. `bpm2d` exits 2 (bad input).
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Largest input file read (bytes): far above any scenario or measured curve (the largest committed
/// one is under 1 MB), so a wrong path (a video, a disk image) is refused at once, not parsed.
inline constexpr std::size_t kMaxInputFileBytes = std::size_t(64) << 20;

/// The text of `path`. `what` names the kind of file in the messages ("scenario file", "measured
/// curve"). Throws InputError for a missing path, a directory, a FIFO, socket or device, an
/// unreadable file or one over `max_bytes`.
std::string read_input_file(const std::filesystem::path& path, std::string_view what,
                            std::size_t max_bytes = kMaxInputFileBytes);

}  // namespace bpm2d
