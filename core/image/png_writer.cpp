// PNG encoding with libpng 1.6. libpng reports errors by longjmp: everything between setjmp and
// the libpng calls that may jump (writeWithLibpng) is plain data, so no destructor is skipped; the
// C++ buffers live in the caller. The write callback never lets an exception into libpng.
#include "core/image/png_writer.h"

#include <png.h>

#include <algorithm>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <new>
#include <stdexcept>
#include <string>

namespace specula {
namespace {

struct PngState {
  std::vector<unsigned char>* out = nullptr;
  char error[256] = {};
};

void onError(png_structp png, png_const_charp msg) {
  auto* state = static_cast<PngState*>(png_get_error_ptr(png));
  std::snprintf(state->error, sizeof state->error, "%s", msg ? msg : "libpng error");
  png_longjmp(png, 1);
}

void onWarning(png_structp, png_const_charp) {}

void onWrite(png_structp png, png_bytep data, png_size_t size) {
  auto* state = static_cast<PngState*>(png_get_io_ptr(png));
  bool ok = true;
  try {
    state->out->insert(state->out->end(), data, data + size);
  } catch (const std::bad_alloc&) {
    ok = false;
  }
  if (!ok) png_error(png, "out of memory");
}

void onFlush(png_structp) {}

// Returns false with state->error set on failure. Only plain data between setjmp and the end.
bool writeWithLibpng(PngState* state, png_bytep* rows, int width, int height, const PngOptions& options) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, state, onError, onWarning);
  if (!png) {
    std::snprintf(state->error, sizeof state->error, "cannot create the libpng writer");
    return false;
  }
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    std::snprintf(state->error, sizeof state->error, "cannot create the libpng info");
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, state, onWrite, onFlush);
  png_set_compression_level(png, options.compressionLevel);
  png_set_IHDR(png, info, png_uint_32(width), png_uint_32(height), 8, PNG_COLOR_TYPE_RGB,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  if (options.srgb) png_set_sRGB_gAMA_and_cHRM(png, info, PNG_sRGB_INTENT_ABSOLUTE);
  png_write_info(png, info);
  png_write_image(png, rows);
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

std::vector<unsigned char> encodePngRgb8(const uint8_t* rgb, int width, int height, const PngOptions& options) {
  if (width <= 0 || height <= 0)
    throw std::runtime_error("PNG encoding: image of zero size (" + std::to_string(width) + "x" +
                             std::to_string(height) + ")");
  if (options.compressionLevel < 0 || options.compressionLevel > 9)
    throw std::runtime_error("PNG encoding: compression level " + std::to_string(options.compressionLevel) +
                             " is not in 0..9");
  const size_t stride = size_t(width) * 3;
  std::vector<png_bytep> rows(static_cast<size_t>(height));
  for (size_t y = 0; y < rows.size(); ++y) rows[y] = const_cast<png_bytep>(rgb + y * stride);
  std::vector<unsigned char> out;
  out.reserve(std::min<size_t>(stride * size_t(height) / 4 + 1024, size_t(1) << 24));  // grows as needed
  PngState state;
  state.out = &out;
  if (!writeWithLibpng(&state, rows.data(), width, height, options))
    throw std::runtime_error(std::string("PNG encoding: ") + state.error);
  return out;
}

}  // namespace specula
