// MP4 / H.264 video from frames in memory, through FFmpeg's libraries (no ffmpeg process, no
// temporary PNGs).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

namespace bpm2d {

struct VideoOptions {
  /// x264 preset; ultrafast ~8 ms per 1080p frame, veryfast ~40 ms (ignored by other encoders).
  std::string preset = "ultrafast";
  int crf = 20;  ///< x264 constant rate factor (lower = better quality, bigger file)
};

/// Writes an MP4 (H.264, yuv420p, BT.709 tags) to "<path>.tmp" and renames it to `path` on
/// close(). Uses libx264 when libavcodec has it, else the default H.264 encoder. Frames are RGB8,
/// top row first, w*h*3 bytes. Width and height must be even (yuv420p). Errors throw
/// std::runtime_error (std::invalid_argument for bad sizes) naming the path.
class VideoWriter {
 public:
  VideoWriter(const std::filesystem::path& path, int w, int h, int fps, const VideoOptions& options = {});
  /// Finishes the file if close() was not called (errors are swallowed there; call close() to
  /// see them).
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  void add_frame(const std::uint8_t* rgb);
  /// Flushes the encoder, writes the trailer and renames the file into place. Idempotent.
  void close();

  int frames() const;
  const std::string& encoder_name() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bpm2d
