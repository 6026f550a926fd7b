// Image encoding through OpenImageIO 2.4 into memory (Filesystem::IOVecOutput); files are written
// from the same bytes via a temporary name and a rename, so a reader never sees half a file.
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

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
#include <memory>
#include <stdexcept>
#include <string>
#include <unistd.h>

#include "core/image/image_io.h"

namespace specula {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void fail(const std::string& what, const std::string& msg) {
  throw std::runtime_error(what + ": " + msg);
}

std::string oiioError(const OIIO::ImageOutput* out) {
  std::string msg = out ? out->geterror() : std::string();
  const std::string global = OIIO::geterror();
  if (msg.empty()) msg = global;
  for (char& ch : msg)
    if (ch == '\n' || ch == '\r') ch = ' ';
  return msg.empty() ? std::string("unknown error") : msg;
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

}  // namespace

std::vector<unsigned char> encodeImage(const FloatImage& linear, ImageFormat format, float exposure,
                                       Tonemap tonemap) {
  checkImage(linear);
  const bool png = format == ImageFormat::Png;
  const std::string formatName = png ? "png" : "openexr";
  const std::string what = std::string("image data (") + (png ? "PNG" : "EXR") + " encoding)";

  OIIO::Filesystem::IOVecOutput vecout;  // declared first: it must outlive the output
  std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(formatName);
  if (!out) fail(what, "no writer available: " + oiioError(nullptr));
  if (!out->supports("ioproxy") || !out->set_ioproxy(&vecout))
    fail(what, "writer cannot write to memory: " + oiioError(out.get()));

  OIIO::ImageSpec spec(linear.width, linear.height, 3,
                       png ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::HALF);
  if (png) {
    spec.attribute("png:compressionLevel", 3);  // ~3x faster than zlib 6 on noisy renders, ~6% larger
    spec.attribute("oiio:ColorSpace", "sRGB");
  } else {
    spec.attribute("compression", "zip");
    spec.attribute("oiio:ColorSpace", "Linear");
  }
  if (!out->open(png ? "specula-image.png" : "specula-image.exr", spec))
    fail(what, "cannot start encoding: " + oiioError(out.get()));

  bool ok;
  if (png) {
    const Srgb8Table& table = srgb8Table();
    std::vector<uint8_t> bytes(linear.rgb.size());
    for (size_t i = 0; i < bytes.size(); ++i)
      bytes[i] = table.encode(tonemapValue(linear.rgb[i], exposure, tonemap));
    ok = out->write_image(OIIO::TypeDesc::UINT8, bytes.data());
  } else {
    ok = out->write_image(OIIO::TypeDesc::FLOAT, linear.rgb.data());
  }
  if (!ok) fail(what, "cannot encode: " + oiioError(out.get()));
  if (!out->close()) fail(what, "cannot finish encoding: " + oiioError(out.get()));
  out.reset();
  return std::move(vecout.buffer());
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
