// Image encode/decode (PNG with libpng, the rest through the image I/O module): round trips,
// channel handling, limits, bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <unistd.h>

#include "core/image/image_io.h"
#include "core/image/tonemap.h"

using namespace specula;
namespace fs = std::filesystem;

namespace {

// A fresh, empty directory under the system temp dir, removed at the end of the test.
struct TempDir {
  fs::path path;
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path = fs::temp_directory_path() /
           (std::string("specula-image-test-") + info->name() + "-" + std::to_string(::getpid()));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

std::vector<unsigned char> readBytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

void writeBytes(const fs::path& p, const std::vector<unsigned char>& bytes) {
  std::ofstream f(p, std::ios::binary);
  f.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

// Encodes raw values with OIIO (through the module: any channel count / type) into memory.
template <typename T>
std::vector<unsigned char> rawEncode(const std::string& format, int w, int h, int nch, RawPixelType type,
                                     const std::vector<T>& data) {
  EXPECT_EQ(data.size(), size_t(w) * size_t(h) * size_t(nch));
  try {
    return encodeRawImage(format, w, h, nch, type, data.data());
  } catch (const std::runtime_error& e) {
    ADD_FAILURE() << e.what();
    return {};
  }
}

float expected8(float radiance, float exposure, Tonemap curve) {
  return float(toSrgb8(radiance, exposure, curve)) / 255.0f;
}

FloatImage gradientImage(int w, int h) {
  FloatImage img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      img.set(x, y, {float(x) / float(w - 1) * 1.2f, float(y) / float(h - 1), 0.3f + 0.01f * float(x % 7)});
  return img;
}

std::string messageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "<no exception>";
}

}  // namespace

TEST(ImageIoTest, PngRoundTripKnownPixels) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<float> values = {0.0f, 0.5f, 1.0f, 2.0f, -1.0f, nan, 0.18f, 0.001f, 0.9f};
  FloatImage img(3, 3);
  for (int i = 0; i < 9; ++i) img.set(i % 3, i / 3, {values[i], values[(i + 1) % 9], values[(i + 4) % 9]});

  for (Tonemap curve : {Tonemap::Clamp, Tonemap::Exposure}) {
    for (float exposure : {1.0f, 2.0f}) {
      const FloatImage back = decodeImageMemory(encodeImage(img, ImageFormat::Png, exposure, curve));
      ASSERT_EQ(back.width, 3);
      ASSERT_EQ(back.height, 3);
      for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 3; ++x)
          for (int c = 0; c < 3; ++c)
            EXPECT_FLOAT_EQ(back.at(x, y)[c], expected8(img.at(x, y)[c], exposure, curve))
                << x << "," << y << " c" << c;
    }
  }
  // Spot checks against hand-computed bytes: row 0 is the top row.
  const FloatImage back = decodeImageMemory(encodeImage(img, ImageFormat::Png, 1.0f, Tonemap::Clamp));
  EXPECT_FLOAT_EQ(back.at(0, 0).x, 0.0f);
  EXPECT_FLOAT_EQ(back.at(1, 0).x, 188.0f / 255.0f);  // linear 0.5
  EXPECT_FLOAT_EQ(back.at(2, 0).x, 1.0f);
  EXPECT_FLOAT_EQ(back.at(0, 1).x, 1.0f);             // 2.0 clamped
  EXPECT_FLOAT_EQ(back.at(1, 1).x, 0.0f);             // -1 clamped
  EXPECT_FLOAT_EQ(back.at(2, 1).x, 0.0f);             // NaN -> 0
  EXPECT_FLOAT_EQ(back.at(0, 2).x, 118.0f / 255.0f);  // 0.18
}

TEST(ImageIoTest, PngEncodingMatchesToSrgb8Exactly) {
  // Dense sweep, plus values straddling every 8-bit decision boundary.
  std::vector<float> v;
  for (int i = 0; i < 4096; ++i) v.push_back(float(i) / 4095.0f);
  for (int k = 0; k < 255; ++k) {
    float t = srgbToLinear((float(k) + 0.5f) / 255.0f);
    for (int s = 0; s < 4; ++s) t = std::nextafter(t, 0.0f);
    for (int s = 0; s < 9; ++s) {
      v.push_back(t);
      t = std::nextafter(t, 2.0f);
    }
  }
  while (v.size() % 3 != 0 || (v.size() / 3) % 64 != 0) v.push_back(0.5f);
  const int w = 64, h = int(v.size() / 3 / 64);
  FloatImage img(w, h);
  img.rgb = v;
  for (Tonemap curve : {Tonemap::Clamp, Tonemap::Exposure}) {
    const FloatImage back = decodeImageMemory(encodeImage(img, ImageFormat::Png, 1.3f, curve));
    ASSERT_EQ(back.rgb.size(), v.size());
    for (size_t i = 0; i < v.size(); ++i)
      ASSERT_EQ(std::lround(back.rgb[i] * 255.0f), toSrgb8(v[i], 1.3f, curve)) << "value " << v[i];
  }
}

TEST(ImageIoTest, ExrRoundTripWithinHalfPrecision) {
  const std::vector<float> values = {0.0f, 1e-3f, 0.1f, 0.5f, 1.0f, 1.5f, 7.25f, 1000.0f, 0.333f, 20000.0f};
  FloatImage img(5, 2);
  for (int i = 0; i < 10; ++i) img.set(i % 5, i / 5, {values[i], values[9 - i], values[(i + 3) % 10]});
  // Exposure and tone curve do not apply to EXR: radiance is stored as is.
  const auto bytes1 = encodeImage(img, ImageFormat::Exr, 1.0f, Tonemap::Clamp);
  const auto bytes2 = encodeImage(img, ImageFormat::Exr, 4.0f, Tonemap::Exposure);
  EXPECT_EQ(bytes1, bytes2);
  ASSERT_GE(bytes1.size(), 4u);
  EXPECT_EQ(bytes1[0], 0x76);
  EXPECT_EQ(bytes1[1], 0x2f);
  const FloatImage back = decodeImageMemory(bytes1);
  ASSERT_EQ(back.width, 5);
  ASSERT_EQ(back.height, 2);
  for (size_t i = 0; i < img.rgb.size(); ++i)
    EXPECT_NEAR(back.rgb[i], img.rgb[i], std::fabs(img.rgb[i]) * 4.9e-4f + 1e-7f) << i;
  // Values a half represents exactly come back exactly.
  EXPECT_EQ(back.at(0, 0).x, 0.0f);
  EXPECT_EQ(back.at(3, 0).x, 0.5f);
  EXPECT_EQ(back.at(0, 1).x, 1.5f);
  EXPECT_EQ(back.at(1, 1).x, 7.25f);
  EXPECT_EQ(back.at(2, 1).x, 1000.0f);
}

TEST(ImageIoTest, ExrIsHalfFloatRgb) {
  const auto bytes = encodeImage(gradientImage(8, 4), ImageFormat::Exr, 1.0f, Tonemap::Clamp);
  const ImageInfo info = probeImageMemory(bytes, "openexr");
  EXPECT_EQ(info.channels, 3);
  EXPECT_EQ(info.pixelType, "half");
  ASSERT_EQ(info.channelNames.size(), 3u);
  EXPECT_EQ(info.channelNames[0], "R");
  EXPECT_EQ(info.channelNames[2], "B");
  // Full float on request (the benches' reference images), the same values where half is exact.
  const auto full = encodeExr(gradientImage(8, 4), ExrPixels::Float);
  EXPECT_EQ(probeImageMemory(full, "openexr").pixelType, "float");
  EXPECT_EQ(decodeImageMemory(full).rgb, gradientImage(8, 4).rgb);
}

// The file is a function of the pixels: no time of writing in it (OpenImageIO's default capDate),
// so the same render gives the same bytes on any machine at any time (the cluster's merge).
TEST(ImageIoTest, ExrCarriesNoTimeOfWriting) {
  const auto bytes = encodeImage(gradientImage(8, 4), ImageFormat::Exr, 1.0f, Tonemap::Clamp);
  const std::time_t now = std::time(nullptr);
  char year[8];
  std::strftime(year, sizeof year, "%Y:", std::gmtime(&now));
  const std::string text(bytes.begin(), bytes.end());
  EXPECT_EQ(text.find(year), std::string::npos) << "a date in the EXR header";
}

TEST(ImageIoTest, PngIs8BitRgb) {
  const auto bytes = encodeImage(gradientImage(8, 4), ImageFormat::Png, 1.0f, Tonemap::Clamp);
  ASSERT_GE(bytes.size(), 8u);
  EXPECT_EQ(bytes[0], 0x89);
  EXPECT_EQ(bytes[1], 'P');
  const ImageInfo info = probeImageMemory(bytes, "png");
  EXPECT_EQ(info.channels, 3);
  EXPECT_EQ(info.pixelType, "uint8");
  EXPECT_EQ(info.width, 8);
  EXPECT_EQ(info.height, 4);
  // The chunks, read by hand: IHDR (8-bit, colour type 2 = RGB, not interlaced), then sRGB.
  ASSERT_GE(bytes.size(), 33u);
  EXPECT_EQ(std::string(bytes.begin() + 12, bytes.begin() + 16), "IHDR");
  EXPECT_EQ(bytes[24], 8);
  EXPECT_EQ(bytes[25], 2);
  EXPECT_EQ(bytes[28], 0);
  const std::string all(bytes.begin(), bytes.end());
  EXPECT_NE(all.find("sRGB"), std::string::npos);
  EXPECT_NE(all.find("gAMA"), std::string::npos);
}

TEST(ImageIoTest, LibpngWriterMatchesOpenImageIoPixels) {
  // The PNG writer used to be OpenImageIO's; libpng's must give the same pixels for the same
  // 8-bit values: both decoded, compared exactly, on noise (every filter type gets used) and odd sizes.
  std::mt19937 rng(7);
  for (const auto& [w, h] : std::vector<std::pair<int, int>>{{1, 1}, {3, 5}, {64, 64}, {257, 31}}) {
    FloatImage img(w, h);
    for (float& v : img.rgb) v = float(rng() % 4096) / 2048.0f;
    for (Tonemap curve : {Tonemap::Clamp, Tonemap::Exposure}) {
      const std::vector<unsigned char> ours = encodeImage(img, ImageFormat::Png, 1.7f, curve);
      std::vector<uint8_t> raw(img.rgb.size());
      for (size_t i = 0; i < raw.size(); ++i) raw[i] = uint8_t(toSrgb8(img.rgb[i], 1.7f, curve));
      const std::vector<unsigned char> oiio = rawEncode("png", w, h, 3, RawPixelType::UInt8, raw);
      const FloatImage a = decodeImageMemory(ours), b = decodeImageMemory(oiio);
      ASSERT_EQ(a.width, w);
      ASSERT_EQ(a.height, h);
      EXPECT_EQ(a.rgb, b.rgb) << w << "x" << h;
    }
  }
}

TEST(ImageIoTest, EncodeInMemoryEqualsWrittenFile) {
  TempDir dir;
  const FloatImage img = gradientImage(37, 21);
  for (ImageFormat format : {ImageFormat::Png, ImageFormat::Exr}) {
    const fs::path p = dir.path / (format == ImageFormat::Png ? "out.png" : "out.exr");
    writeImageFile(p.string(), img, format, 1.5f, Tonemap::Exposure);
    EXPECT_EQ(readBytes(p), encodeImage(img, format, 1.5f, Tonemap::Exposure));
    const FloatImage fromFile = decodeImageFile(p.string());
    const FloatImage fromMemory = decodeImageMemory(readBytes(p));
    EXPECT_EQ(fromFile.width, 37);
    EXPECT_EQ(fromFile.rgb, fromMemory.rgb);
  }
  // Overwriting works, and no temporary file is left behind.
  writeImageFile((dir.path / "out.png").string(), gradientImage(5, 5), ImageFormat::Png, 1.0f,
                 Tonemap::Clamp);
  EXPECT_EQ(decodeImageFile((dir.path / "out.png").string()).width, 5);
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir.path)) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 2);
}

TEST(ImageIoTest, WriteToBadPathThrowsAndLeavesNothing) {
  TempDir dir;
  const std::string p = (dir.path / "missing-dir" / "out.png").string();
  const std::string msg =
      messageOf([&] { writeImageFile(p, gradientImage(4, 4), ImageFormat::Png, 1.0f, Tonemap::Clamp); });
  EXPECT_NE(msg.find(p), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(dir.path / "missing-dir"));
}

TEST(ImageIoTest, EncodeRejectsEmptyOrInconsistentImage) {
  EXPECT_THROW(encodeImage(FloatImage(), ImageFormat::Png, 1.0f, Tonemap::Clamp), std::runtime_error);
  EXPECT_THROW(encodeImage(FloatImage(), ImageFormat::Exr, 1.0f, Tonemap::Clamp), std::runtime_error);
  FloatImage bad(4, 4);
  bad.rgb.resize(5);
  EXPECT_THROW(encodeImage(bad, ImageFormat::Png, 1.0f, Tonemap::Clamp), std::runtime_error);
}

TEST(ImageIoTest, DecodeGreyPngExpandsToRgb) {
  const std::vector<uint8_t> grey = {0, 51, 102, 255, 7, 200};
  const FloatImage img = decodeImageMemory(rawEncode("png", 3, 2, 1, RawPixelType::UInt8, grey));
  ASSERT_EQ(img.width, 3);
  ASSERT_EQ(img.height, 2);
  for (int i = 0; i < 6; ++i) {
    const Color c = img.at(i % 3, i / 3);
    EXPECT_FLOAT_EQ(c.x, grey[size_t(i)] / 255.0f);
    EXPECT_EQ(c.x, c.y);
    EXPECT_EQ(c.x, c.z);
  }
}

TEST(ImageIoTest, DecodeGreyAlphaPngDropsAlphaKeepsStoredValues) {
  // grey, alpha pairs; alpha must neither appear nor premultiply the grey.
  const std::vector<uint8_t> ga = {10, 255, 128, 128, 255, 0, 60, 30};
  const FloatImage img = decodeImageMemory(rawEncode("png", 2, 2, 2, RawPixelType::UInt8, ga));
  ASSERT_EQ(img.rgb.size(), 12u);
  for (int i = 0; i < 4; ++i) {
    const Color c = img.at(i % 2, i / 2);
    EXPECT_FLOAT_EQ(c.x, ga[size_t(2 * i)] / 255.0f) << i;
    EXPECT_EQ(c.y, c.x);
    EXPECT_EQ(c.z, c.x);
  }
}

TEST(ImageIoTest, DecodeRgbaPngDropsAlphaKeepsStoredValues) {
  const std::vector<uint8_t> rgba = {255, 0, 0, 255,  10, 20, 30, 0,  200, 100, 50, 128,
                                     1, 2, 3, 4};
  const FloatImage img = decodeImageMemory(rawEncode("png", 2, 2, 4, RawPixelType::UInt8, rgba));
  ASSERT_EQ(img.rgb.size(), 12u);
  for (int i = 0; i < 4; ++i)
    for (int c = 0; c < 3; ++c)
      EXPECT_FLOAT_EQ(img.at(i % 2, i / 2)[c], rgba[size_t(4 * i + c)] / 255.0f) << i << " " << c;
}

TEST(ImageIoTest, Decode16BitPngScalesToUnit) {
  const std::vector<uint16_t> rgb = {0, 65535, 32768, 1000, 2000, 3000};
  const FloatImage img = decodeImageMemory(rawEncode("png", 2, 1, 3, RawPixelType::UInt16, rgb));
  for (size_t i = 0; i < 6; ++i) EXPECT_NEAR(img.rgb[i], rgb[i] / 65535.0f, 1e-7f);
}

TEST(ImageIoTest, DecodeOtherFormatsFromMemory) {
  const std::vector<uint8_t> rgb = {255, 0, 0, 0, 255, 0, 0, 0, 255, 128, 128, 128};
  for (const char* format : {"tiff", "bmp", "targa", "pnm"}) {
    const FloatImage img = decodeImageMemory(rawEncode(format, 2, 2, 3, RawPixelType::UInt8, rgb));
    ASSERT_EQ(img.width, 2) << format;
    ASSERT_EQ(img.height, 2) << format;
    for (size_t i = 0; i < 12; ++i) EXPECT_FLOAT_EQ(img.rgb[i], rgb[i] / 255.0f) << format << " " << i;
  }
  // JPEG is lossy: a flat image decodes close to its value.
  std::vector<uint8_t> flat(16 * 16 * 3, 100);
  const FloatImage jpg = decodeImageMemory(rawEncode("jpeg", 16, 16, 3, RawPixelType::UInt8, flat));
  ASSERT_EQ(jpg.width, 16);
  for (float v : jpg.rgb) EXPECT_NEAR(v, 100.0f / 255.0f, 3.0f / 255.0f);
}

TEST(ImageIoTest, DecodeGifAndWebpFromMemory) {
  std::vector<uint8_t> flat(8 * 6 * 3);
  for (size_t i = 0; i < flat.size(); i += 3) {
    flat[i] = 200;
    flat[i + 1] = 40;
    flat[i + 2] = 90;
  }
  for (const char* format : {"gif", "webp"}) {
    const FloatImage img = decodeImageMemory(rawEncode(format, 8, 6, 3, RawPixelType::UInt8, flat));
    ASSERT_EQ(img.width, 8) << format;
    ASSERT_EQ(img.height, 6) << format;
    for (size_t i = 0; i < img.rgb.size(); ++i)
      EXPECT_NEAR(img.rgb[i], flat[i] / 255.0f, 6.0f / 255.0f) << format << " " << i;
  }
}

TEST(ImageIoTest, HeaderSizesCheckedBeforeReaderAllocates) {
  // GIF: the logical screen size (bytes 6..9) is checked before the reader allocates its canvas.
  std::vector<uint8_t> px(4 * 4 * 3, 100);
  std::vector<unsigned char> gif = rawEncode("gif", 4, 4, 3, RawPixelType::UInt8, px);
  ASSERT_GE(gif.size(), 10u);
  gif[6] = gif[7] = gif[8] = gif[9] = 0xff;  // 65535 x 65535
  std::string msg = messageOf([&] { decodeImageMemory(gif, 1 << 20); });
  EXPECT_NE(msg.find("65535x65535"), std::string::npos) << msg;

  // EXR: a dataWindow larger than maxPixels is rejected from the header.
  std::vector<unsigned char> exr = encodeImage(gradientImage(4, 4), ImageFormat::Exr, 1, Tonemap::Clamp);
  const std::string key = std::string("dataWindow\0box2i\0", 17);
  auto it = std::search(exr.begin(), exr.end(), key.begin(), key.end());
  ASSERT_NE(it, exr.end());
  const size_t value = size_t(it - exr.begin()) + key.size() + 4;
  std::vector<unsigned char> bigWindow = exr;
  const int32_t box[4] = {0, 0, 99999, 99999};
  std::memcpy(&bigWindow[value], box, 16);
  msg = messageOf([&] { decodeImageMemory(bigWindow, 1 << 20); });
  EXPECT_NE(msg.find("100000x100000"), std::string::npos) << msg;

  // EXR: an attribute declaring more bytes than there are is rejected before OpenEXR allocates.
  std::vector<unsigned char> hugeAttr = exr;
  const int32_t huge = 0x10000000;
  std::memcpy(&hugeAttr[value - 4], &huge, 4);
  msg = messageOf([&] { decodeImageMemory(hugeAttr); });
  EXPECT_NE(msg.find("corrupt OpenEXR header"), std::string::npos) << msg;
}

TEST(ImageIoTest, MutatedImagesNeverCrash) {
  // Bit flips, truncations and overwritten runs in valid files: each decode either succeeds or
  // throws std::runtime_error (anything else fails the test; a crash fails the run).
  std::mt19937 rng(42);
  std::vector<uint8_t> px(24 * 16 * 3);
  for (size_t i = 0; i < px.size(); ++i) px[i] = uint8_t(i * 37 + i / 7);
  for (const char* format : {"png", "jpeg", "openexr", "tiff", "bmp", "gif", "webp", "targa", "hdr"}) {
    const std::vector<unsigned char> good = rawEncode(format, 24, 16, 3, RawPixelType::UInt8, px);
    ASSERT_FALSE(good.empty());
    EXPECT_NO_THROW(decodeImageMemory(good)) << format;
    for (int it = 0; it < 150; ++it) {
      std::vector<unsigned char> b = good;
      if (it % 3 == 0) {
        for (int k = 0; k < 1 + int(rng() % 8); ++k) b[rng() % b.size()] ^= uint8_t(1u << (rng() % 8));
      } else if (it % 3 == 1) {
        b.resize(rng() % b.size());
      } else {
        const size_t at = rng() % b.size();
        for (size_t k = at; k < std::min(b.size(), at + 16); ++k) b[k] = uint8_t(rng());
      }
      try {
        decodeImageMemory(b, 1 << 20);
      } catch (const std::runtime_error&) {
      }
    }
  }
}

TEST(ImageIoTest, MaxPixelsEnforced) {
  TempDir dir;
  const FloatImage img = gradientImage(10, 10);
  const auto bytes = encodeImage(img, ImageFormat::Png, 1.0f, Tonemap::Clamp);
  EXPECT_EQ(decodeImageMemory(bytes, 100).width, 10);
  const std::string msg = messageOf([&] { decodeImageMemory(bytes, 99); });
  EXPECT_NE(msg.find("image data"), std::string::npos) << msg;
  EXPECT_NE(msg.find("10x10"), std::string::npos) << msg;
  EXPECT_NE(msg.find("99"), std::string::npos) << msg;

  const fs::path p = dir.path / "ten.exr";
  writeImageFile(p.string(), img, ImageFormat::Exr, 1.0f, Tonemap::Clamp);
  EXPECT_EQ(decodeImageFile(p.string(), 100).height, 10);
  const std::string fmsg = messageOf([&] { decodeImageFile(p.string(), 50); });
  EXPECT_NE(fmsg.find(p.string()), std::string::npos) << fmsg;
}

TEST(ImageIoTest, MissingFileThrowsNamingIt) {
  const std::string p = "/nonexistent/specula/no-such-texture.png";
  const std::string msg = messageOf([&] { decodeImageFile(p); });
  EXPECT_NE(msg.find(p), std::string::npos) << msg;
}

TEST(ImageIoTest, GarbageBytesThrow) {
  std::mt19937 rng(1234);
  std::uniform_int_distribution<int> byte(0, 255);
  const std::vector<std::vector<unsigned char>> prefixes = {
      {},
      {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'},
      {0xff, 0xd8, 0xff, 0xe0},
      {0x76, 0x2f, 0x31, 0x01},
      {'#', '?', 'R', 'A', 'D', 'I', 'A', 'N', 'C', 'E', '\n'},
      {'I', 'I', '*', 0},
      {'M', 'M', 0, '*'},
      {'B', 'M'},
      {'G', 'I', 'F', '8', '9', 'a'},
      {'P', '6', '\n'},
      {'R', 'I', 'F', 'F', 0, 0, 0, 0, 'W', 'E', 'B', 'P'},
  };
  EXPECT_THROW(decodeImageMemory({}), std::runtime_error);
  for (const auto& prefix : prefixes) {
    for (size_t len : {size_t(0), size_t(1), size_t(16), size_t(100), size_t(5000)}) {
      std::vector<unsigned char> bytes = prefix;
      for (size_t i = 0; i < len; ++i) bytes.push_back((unsigned char)byte(rng));
      if (bytes.empty()) continue;
      const std::string msg = messageOf([&] { decodeImageMemory(bytes); });
      EXPECT_NE(msg.find("image data"), std::string::npos)
          << "prefix size " << prefix.size() << " len " << len << ": " << msg;
    }
  }
}

TEST(ImageIoTest, TruncatedImagesThrow) {
  const FloatImage img = gradientImage(64, 48);
  for (ImageFormat format : {ImageFormat::Png, ImageFormat::Exr}) {
    const auto bytes = encodeImage(img, format, 1.0f, Tonemap::Clamp);
    for (size_t keep : {size_t(4), size_t(8), size_t(20), size_t(33), bytes.size() / 4, bytes.size() / 2,
                        bytes.size() - 20}) {
      const std::vector<unsigned char> cut(bytes.begin(), bytes.begin() + long(keep));
      EXPECT_THROW(decodeImageMemory(cut), std::runtime_error) << "kept " << keep << " of " << bytes.size();
    }
    // Corrupting the pixel data (not the header) must not crash either.
    std::vector<unsigned char> corrupt = bytes;
    for (size_t i = corrupt.size() / 2; i < corrupt.size() - 16; i += 7) corrupt[i] ^= 0x5a;
    try {
      decodeImageMemory(corrupt);
    } catch (const std::runtime_error&) {
    }
  }
}

TEST(ImageIoTest, GarbageFileThrowsNamingIt) {
  TempDir dir;
  const fs::path p = dir.path / "garbage.png";
  std::vector<unsigned char> bytes(3000);
  std::mt19937 rng(7);
  for (auto& b : bytes) b = (unsigned char)(rng() & 0xff);
  writeBytes(p, bytes);
  const std::string msg = messageOf([&] { decodeImageFile(p.string()); });
  EXPECT_NE(msg.find(p.string()), std::string::npos) << msg;

  const fs::path t = dir.path / "truncated.png";
  const auto png = encodeImage(gradientImage(64, 64), ImageFormat::Png, 1.0f, Tonemap::Clamp);
  writeBytes(t, std::vector<unsigned char>(png.begin(), png.begin() + long(png.size() / 2)));
  EXPECT_THROW(decodeImageFile(t.string()), std::runtime_error);
}


// A file's bytes decoded from memory under its name (how the scene loader reads asset files).
TEST(ImageIoTest, NamedMemoryDecodeNamesTheFileInErrors) {
  FloatImage img(1, 1);
  img.set(0, 0, Color(0.0f, 1.0f, 0.0f));
  const FloatImage back = decodeImageMemory(encodeImage(img, ImageFormat::Png, 1.0f, Tonemap::Clamp), 100, "t/g.png");
  EXPECT_EQ(back.rgb, (std::vector<float>{0.0f, 1.0f, 0.0f}));
  const std::vector<unsigned char> text = {'h', 'e', 'l', 'l', 'o'};
  EXPECT_EQ(messageOf([&] { decodeImageMemory(text, 100, "t/notes.txt"); }).rfind("t/notes.txt: unrecognised image format", 0), 0u);
  EXPECT_EQ(messageOf([&] { decodeImageMemory(text, 100, "t/bad.png"); }).rfind("t/bad.png: ", 0), 0u);
  EXPECT_EQ(messageOf([&] { decodeImageMemory(text); }).rfind("image data: unrecognised image format", 0), 0u);
}
