// PNG output tuned for speed (RGB, zlib level 1, SUB filter, Z_RLE: ~65 ms for 1080p instead of
// ~540 ms with libpng's defaults) and a small reader for the visual regression tests.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

namespace bpm2d {

/// An RGB8 image, top row first.
struct RgbImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  ///< width * height * 3 bytes
};

/// Writes `rgb` (w*h*3 bytes, top row first) to "<path>.tmp" and renames it to `path`, so a
/// reader never sees a half-written file. Throws std::runtime_error naming the path on failure.
void write_png(const std::filesystem::path& path, const std::uint8_t* rgb, int w, int h);
inline void write_png(const std::filesystem::path& path, const RgbImage& image) {
  write_png(path, image.rgb.data(), image.width, image.height);
}

/// Reads any PNG libpng understands, converted to RGB8 (alpha composited over black is not done:
/// alpha is dropped). Throws std::runtime_error naming the path on failure.
RgbImage read_png(const std::filesystem::path& path);

}  // namespace bpm2d
