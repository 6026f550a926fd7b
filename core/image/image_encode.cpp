// Image encoding into memory: PNG with libpng (png_writer.h), EXR through the image I/O module
// (OpenImageIO, loaded on first use: imageio_module.h). Files are written from the same bytes via
// a temporary name and a rename, so a reader never sees half a file.

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>
#include <unistd.h>

#include "core/image/image_io.h"
#include "core/image/imageio_module.h"
#include "core/image/png_writer.h"

namespace specula {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void fail(const std::string& what, const std::string& msg) {
  throw std::runtime_error(what + ": " + msg);
}

// Exact, fast 8-bit sRGB encoding of a display value t in [0, 1], equal bit for bit to
// round(linearToSrgb(t) * 255) (what toSrgb8 computes) without a pow per value:
// threshold[k] is the smallest float t whose code is >= k + 1, found by bisection over float bit
// patterns (the code is monotone in t). bucketCode[b] is the code of t = b / kBuckets; a bucket is
// narrower than the smallest code step (1 / (255 * 12.92) > 1 / 4096), so it holds at most one
// threshold and one comparison finishes the lookup, with no data-dependent search.
struct Srgb8Table {
  static constexpr int kBuckets = 4096;
  std::array<float, 256> threshold{};  // threshold[255] = +inf sentinel
  std::array<uint8_t, kBuckets + 1> bucketCode{};

  Srgb8Table() {
    auto code = [](float t) { return int(std::lround(linearToSrgb(t) * 255.0f)); };
    auto bitsToFloat = [](uint32_t b) { float f; std::memcpy(&f, &b, 4); return f; };
    uint32_t one;
    const float fone = 1.0f;
    std::memcpy(&one, &fone, 4);
    for (int k = 1; k <= 255; ++k) {
      uint32_t lo = 0, hi = one;  // code(lo) < k <= code(hi)
      while (hi - lo > 1) {
        const uint32_t mid = lo + (hi - lo) / 2;
        if (code(bitsToFloat(mid)) >= k) hi = mid; else lo = mid;
      }
      threshold[size_t(k - 1)] = bitsToFloat(hi);
    }
    threshold[255] = std::numeric_limits<float>::infinity();
    for (int b = 0; b <= kBuckets; ++b) bucketCode[size_t(b)] = uint8_t(code(float(b) / kBuckets));
  }
  uint8_t encode(float t) const {
    if (!(t > 0.0f)) return 0;  // also NaN
    if (t >= 1.0f) return 255;
    const uint8_t c = bucketCode[size_t(t * float(kBuckets))];  // exact: power-of-two scale
    return uint8_t(c + (t >= threshold[c] ? 1 : 0));
  }
};

const Srgb8Table& srgb8Table() {
  static const Srgb8Table table;
  return table;
}

void checkImage(const FloatImage& img) {
  if (img.width <= 0 || img.height <= 0)
    fail("image data", "cannot encode an image of zero size (" + std::to_string(img.width) + "x" +
                           std::to_string(img.height) + ")");
  if (img.rgb.size() != size_t(img.width) * size_t(img.height) * 3)
    fail("image data", "pixel buffer has " + std::to_string(img.rgb.size()) + " floats, expected " +
                           std::to_string(size_t(img.width) * size_t(img.height) * 3));
}

unsigned char* allocateBytes(void* ctx, size_t size) {
  auto* out = static_cast<std::vector<unsigned char>*>(ctx);
  try {
    out->resize(size);
  } catch (const std::exception&) {
    return nullptr;
  }
  return out->data();
}

}  // namespace

std::vector<unsigned char> encodeExr(const FloatImage& linear, ExrPixels pixels) {
  checkImage(linear);
  const SpeculaImageioApi& module = imageioModule();
  std::vector<unsigned char> out;
  char* error = nullptr;
  const int status = module.encode_exr(linear.rgb.data(), linear.width, linear.height,
                                       pixels == ExrPixels::Float ? 1 : 0, &out, allocateBytes, &error);
  throwOnImageioError(module, status, error, "image data (EXR encoding)");
  return out;
}

std::vector<unsigned char> encodeImage(const FloatImage& linear, ImageFormat format, float exposure,
                                       Tonemap tonemap) {
  if (format == ImageFormat::Exr) return encodeExr(linear, ExrPixels::Half);
  checkImage(linear);
  const Srgb8Table& table = srgb8Table();
  std::vector<uint8_t> bytes(linear.rgb.size());
  for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = table.encode(tonemapValue(linear.rgb[i], exposure, tonemap));
  try {
    return encodePngRgb8(bytes.data(), linear.width, linear.height);
  } catch (const std::runtime_error& e) {
    fail("image data", e.what());  // "image data: PNG encoding: ..."
  }
}

std::vector<unsigned char> encodeRawImage(const std::string& format, int width, int height, int channels,
                                          RawPixelType type, const void* data) {
  const SpeculaImageioApi& module = imageioModule();
  std::vector<unsigned char> out;
  char* error = nullptr;
  const int pixelType = type == RawPixelType::UInt8    ? SPECULA_IMAGEIO_UINT8
                        : type == RawPixelType::UInt16 ? SPECULA_IMAGEIO_UINT16
                                                       : SPECULA_IMAGEIO_FLOAT;
  const int status = module.encode_raw(format.c_str(), width, height, channels, pixelType, data, &out,
                                       allocateBytes, &error);
  throwOnImageioError(module, status, error, "image data (" + format + " encoding)");
  return out;
}

ImageInfo probeImageMemory(const std::vector<unsigned char>& bytes, const std::string& format) {
  const SpeculaImageioApi& module = imageioModule();
  SpeculaImageInfo raw{};
  char* error = nullptr;
  const int status = module.probe_memory(bytes.data(), bytes.size(), format.c_str(), &raw, &error);
  throwOnImageioError(module, status, error, "image data (" + format + ")");
  ImageInfo info;
  info.width = raw.width;
  info.height = raw.height;
  info.channels = raw.channels;
  info.pixelType = raw.pixel_type == SPECULA_IMAGEIO_UINT8    ? "uint8"
                   : raw.pixel_type == SPECULA_IMAGEIO_UINT16 ? "uint16"
                   : raw.pixel_type == SPECULA_IMAGEIO_HALF   ? "half"
                   : raw.pixel_type == SPECULA_IMAGEIO_FLOAT  ? "float"
                                                              : "other";
  for (int c = 0; c < 4 && c < raw.channels; ++c) info.channelNames.emplace_back(raw.channel_names[c]);
  return info;
}

void writeImageFile(const std::string& path, const FloatImage& linear, ImageFormat format,
                    float exposure, Tonemap tonemap) {
  std::vector<unsigned char> bytes;
  try {
    bytes = encodeImage(linear, format, exposure, tonemap);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  static std::atomic<unsigned> counter{0};
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid()) + "-" +
                          std::to_string(counter.fetch_add(1));
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) fail(path, "cannot create file " + tmp + ": " + std::strerror(errno));
    f.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    f.flush();
    if (!f) {
      f.close();
      std::error_code ec;
      fs::remove(tmp, ec);
      fail(path, "cannot write image file");
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    std::error_code ec2;
    fs::remove(tmp, ec2);
    fail(path, "cannot rename temporary file into place: " + ec.message());
  }
}

}  // namespace specula
