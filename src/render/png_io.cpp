#include "render/png_io.h"

#include <png.h>
#include <zlib.h>

#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <system_error>

namespace bpm2d {
namespace {

struct PngError {
  char message[256] = {0};
};

// libpng reports errors by longjmp; this keeps its message so it can become an exception later.
[[noreturn]] void on_png_error(png_structp png, png_const_charp msg) {
  auto* err = static_cast<PngError*>(png_get_error_ptr(png));
  std::snprintf(err->message, sizeof(err->message), "%s", msg);
  png_longjmp(png, 1);
}

void on_png_warning(png_structp, png_const_charp) {}

// Only trivially destructible locals live across setjmp here, so the longjmp skips no destructor.
// Returns false with err->message filled on failure.
bool encode(std::FILE* fp, const std::uint8_t* rgb, int w, int h, PngError* err) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, err, on_png_error, on_png_warning);
  if (!png) {
    std::snprintf(err->message, sizeof(err->message), "png_create_write_struct failed");
    return false;
  }
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    std::snprintf(err->message, sizeof(err->message), "png_create_info_struct failed");
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_init_io(png, fp);
  png_set_IHDR(png, info, static_cast<png_uint_32>(w), static_cast<png_uint_32>(h), 8, PNG_COLOR_TYPE_RGB,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  // Speed over size: level 1 + SUB + RLE is ~8x faster than the defaults on rendered frames
  // (large flat areas) for files ~1.5x larger.
  png_set_compression_level(png, 1);
  png_set_compression_strategy(png, Z_RLE);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
  png_write_info(png, info);
  const std::size_t stride = static_cast<std::size_t>(w) * 3;
  for (int y = 0; y < h; ++y) {
    png_write_row(png, const_cast<png_bytep>(rgb + stride * static_cast<std::size_t>(y)));
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

void write_png(const std::filesystem::path& path, const std::uint8_t* rgb, int w, int h) {
  if (w <= 0 || h <= 0 || rgb == nullptr) {
    throw std::invalid_argument("write_png: " + path.string() + ": empty image (" + std::to_string(w) + "x" +
                                std::to_string(h) + ")");
  }
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  std::FILE* fp = std::fopen(tmp.c_str(), "wb");
  if (!fp) {
    throw std::runtime_error("write_png: cannot open " + tmp.string() + ": " + std::strerror(errno));
  }
  PngError err;
  bool ok = encode(fp, rgb, w, h, &err);
  // fclose reports deferred write errors (e.g. a full disk) that libpng could not see.
  if (std::fclose(fp) != 0 && ok) {
    ok = false;
    std::snprintf(err.message, sizeof(err.message), "%s", std::strerror(errno));
  }
  if (!ok) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error("write_png: " + path.string() + ": " + err.message);
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    const std::string why = ec.message();
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error("write_png: cannot rename " + tmp.string() + " to " + path.string() + ": " +
                             why);
  }
}

RgbImage read_png(const std::filesystem::path& path) {
  png_image image;
  std::memset(&image, 0, sizeof(image));
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&image, path.c_str())) {
    std::string msg = image.message;
    png_image_free(&image);
    throw std::runtime_error("read_png: " + path.string() + ": " + msg);
  }
  image.format = PNG_FORMAT_RGB;
  RgbImage out;
  out.width = static_cast<int>(image.width);
  out.height = static_cast<int>(image.height);
  out.rgb.resize(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, out.rgb.data(), 0, nullptr)) {
    std::string msg = image.message;
    png_image_free(&image);
    throw std::runtime_error("read_png: " + path.string() + ": " + msg);
  }
  return out;
}

}  // namespace bpm2d
