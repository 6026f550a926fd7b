// Image decoding: format detection and header prechecks here, the decoding itself in the image I/O
// module (OpenImageIO 2.4, loaded on first use: core/image/imageio_module.h).
//
// Memory buffers: the format is detected from the magic bytes and the module creates the matching
// reader by format name (so OIIO never goes looking for other plugins or touches the file system)
// and feeds it from memory. A format whose reader cannot read from memory (none of the detected
// ones in OIIO 2.4, but plugins vary) is decoded from a private temporary file instead.
//
// Safety: the pixel count is checked against maxPixels from the header before any pixel memory is
// allocated (for GIF and WebP, whose readers allocate inside open(), from our own header parse);
// every failure, an exception out of a reader included, becomes a std::runtime_error naming the
// source.
#include <algorithm>
#include <atomic>
#include <cctype>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <unistd.h>

#include "core/image/image_io.h"
#include "core/image/imageio_module.h"

namespace specula {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void fail(const std::string& what, const std::string& msg) {
  throw std::runtime_error(what + ": " + msg);
}

std::string sizeText(long long w, long long h) { return std::to_string(w) + "x" + std::to_string(h); }

void checkSize(long long w, long long h, const std::string& what, long long maxPixels) {
  if (w <= 0 || h <= 0) fail(what, "image has zero size (" + sizeText(w, h) + ")");
  if (w * h > maxPixels)
    fail(what, "image is " + sizeText(w, h) + " = " + std::to_string(w * h) +
                   " pixels, more than the limit of " + std::to_string(maxPixels));
}

// The module's allocation callback: room for the decoded rgb in a FloatImage.
float* allocateRgb(void* ctx, int width, int height) {
  auto* img = static_cast<FloatImage*>(ctx);
  try {
    img->width = width;
    img->height = height;
    img->rgb.assign(size_t(width) * size_t(height) * 3, 0.0f);
  } catch (const std::exception&) {
    return nullptr;
  }
  return img->rgb.data();
}

bool startsWith(const std::vector<unsigned char>& b, const char* magic, size_t n, size_t at = 0) {
  return b.size() >= at + n && std::memcmp(b.data() + at, magic, n) == 0;
}

// OIIO format name from the leading (or, for TGA, trailing) bytes, or empty if unknown.
std::string detectFormat(const std::vector<unsigned char>& b) {
  if (startsWith(b, "\x89PNG\r\n\x1a\n", 8)) return "png";
  if (startsWith(b, "\xff\xd8\xff", 3)) return "jpeg";
  if (startsWith(b, "\x76\x2f\x31\x01", 4)) return "openexr";
  if (startsWith(b, "#?RADIANCE", 10) || startsWith(b, "#?RGBE", 6)) return "hdr";
  if (startsWith(b, "II*\0", 4) || startsWith(b, "MM\0*", 4) || startsWith(b, "II+\0", 4) ||
      startsWith(b, "MM\0+", 4))
    return "tiff";
  if (startsWith(b, "BM", 2)) return "bmp";
  if (startsWith(b, "GIF87a", 6) || startsWith(b, "GIF89a", 6)) return "gif";
  if (startsWith(b, "RIFF", 4) && startsWith(b, "WEBP", 4, 8)) return "webp";
  if (b.size() >= 3 && b[0] == 'P' && b[1] >= '1' && b[1] <= '6' &&
      (b[2] == ' ' || b[2] == '\n' || b[2] == '\r' || b[2] == '\t'))
    return "pnm";
  // TGA has no leading magic; TGA 2.0 files end with a "TRUEVISION-XFILE.\0" footer.
  if (b.size() >= 44 && std::memcmp(b.data() + b.size() - 18, "TRUEVISION-XFILE.", 18) == 0)
    return "targa";
  return {};
}

std::string extensionFor(const std::string& format) {
  if (format == "jpeg") return "jpg";
  if (format == "openexr") return "exr";
  if (format == "tiff") return "tif";
  if (format == "pnm") return "ppm";
  if (format == "targa") return "tga";
  return format;
}

// Checks of our own, on the raw header, for readers that would otherwise allocate from
// untrusted numbers before the size could be checked: GIF and WebP allocate (WebP: decode) the
// whole canvas inside open(), and OpenEXR allocates attribute values of any declared size.
// `b` holds the first bytes of the image (all of it for memory data), `total` its full size.
long long exrHeaderPrecheck(const std::vector<unsigned char>& b, long long total,
                            const std::string& what, long long* w, long long* h);

void precheckHeader(const std::vector<unsigned char>& b, long long total, const std::string& format,
                    const std::string& what, long long maxPixels) {
  auto byte = [&](size_t at) { return static_cast<long long>(b[at]); };
  auto le16 = [&](size_t at) { return byte(at) | (byte(at + 1) << 8); };
  auto le24 = [&](size_t at) { return le16(at) | (byte(at + 2) << 16); };
  long long w = -1, h = -1;
  if (format == "gif" && b.size() >= 10) {  // logical screen descriptor
    w = le16(6);
    h = le16(8);
  } else if (format == "webp" && b.size() >= 30) {
    if (startsWith(b, "VP8 ", 4, 12)) {  // lossy: 14-bit sizes after the frame tag
      w = le16(26) & 0x3fff;
      h = le16(28) & 0x3fff;
    } else if (startsWith(b, "VP8L", 4, 12)) {  // lossless: 14-bit sizes minus one
      const long long bits = le24(21) | (byte(24) << 24);
      w = 1 + (bits & 0x3fff);
      h = 1 + ((bits >> 14) & 0x3fff);
    } else if (startsWith(b, "VP8X", 4, 12)) {  // extended: 24-bit canvas sizes minus one
      w = 1 + le24(24);
      h = 1 + le24(27);
    }
  } else if (format == "openexr") {
    exrHeaderPrecheck(b, total, what, &w, &h);
  }
  if (w < 0 || h < 0) return;  // no size known here: the reader checks its own header
  checkSize(w, h, what, maxPixels);
}

// Walks the attributes of the (first) OpenEXR header: name\0 type\0 int32 size, value. Every
// declared size must fit in the data; dataWindow (box2i) gives the size. Returns the number of
// header bytes walked. Stops quietly when the header runs past the bytes we have (file heads).
long long exrHeaderPrecheck(const std::vector<unsigned char>& b, long long total,
                            const std::string& what, long long* w, long long* h) {
  auto i32 = [&](size_t at) {
    uint32_t v = uint32_t(b[at]) | (uint32_t(b[at + 1]) << 8) | (uint32_t(b[at + 2]) << 16) |
                 (uint32_t(b[at + 3]) << 24);
    return static_cast<long long>(static_cast<int32_t>(v));
  };
  auto cstring = [&](size_t at, size_t* end) {  // NUL-terminated, at most 255 chars
    for (size_t k = at; k < b.size() && k < at + 256; ++k)
      if (b[k] == 0) { *end = k; return true; }
    return false;
  };
  size_t at = 8;  // magic + version
  for (int attr = 0; attr < 100000; ++attr) {
    size_t nameEnd, typeEnd;
    if (!cstring(at, &nameEnd)) return -1;
    if (nameEnd == at) return static_cast<long long>(at + 1);  // empty name: end of header
    if (!cstring(nameEnd + 1, &typeEnd) || typeEnd + 5 > b.size()) return -1;
    const long long size = i32(typeEnd + 1);
    const size_t value = typeEnd + 5;
    if (size < 0 || static_cast<long long>(value) + size > total)
      fail(what, "corrupt OpenEXR header (attribute size " + std::to_string(size) + ")");
    const std::string name(reinterpret_cast<const char*>(&b[at]), nameEnd - at);
    const std::string type(reinterpret_cast<const char*>(&b[nameEnd + 1]), typeEnd - nameEnd - 1);
    if (name == "dataWindow" && type == "box2i" && size == 16 && value + 16 <= b.size()) {
      const long long x0 = i32(value), y0 = i32(value + 4), x1 = i32(value + 8), y1 = i32(value + 12);
      *w = x1 >= x0 ? x1 - x0 + 1 : 0;
      *h = y1 >= y0 ? y1 - y0 + 1 : 0;
    }
    at = value + size_t(size);
  }
  return -1;
}

FloatImage decodePath(const std::string& path, const std::string& what, long long maxPixels) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) fail(what, "no such image file");
  {
    const long long total = static_cast<long long>(fs::file_size(path, ec));
    if (ec) fail(what, "cannot read image file: " + ec.message());
    std::vector<unsigned char> head(size_t(std::min<long long>(total, 1 << 20)));
    std::ifstream f(path, std::ios::binary);
    f.read(reinterpret_cast<char*>(head.data()), std::streamsize(head.size()));
    head.resize(size_t(std::max<std::streamsize>(f.gcount(), 0)));
    if (head.empty()) fail(what, "image file is empty or unreadable");
    const std::string format = detectFormat(head);
    if (!format.empty()) precheckHeader(head, total, format, what, maxPixels);
  }
  const SpeculaImageioApi& module = imageioModule();
  FloatImage img;
  char* error = nullptr;
  const int status = module.decode_file(path.c_str(), maxPixels, &img, allocateRgb, &error);
  throwOnImageioError(module, status, error, what);
  return img;
}

// The file name's extension (lower case, no dot), or empty.
std::string extensionOf(const std::string& name) {
  std::string ext = fs::path(name).extension().string();
  if (!ext.empty()) ext.erase(0, 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext;
}

FloatImage decodeMemory(const std::vector<unsigned char>& bytes, long long maxPixels, const std::string& name) {
  const std::string what = name.empty() ? std::string("image data") : name;
  if (bytes.empty()) fail(what, "empty");
  std::string format = detectFormat(bytes);
  // No magic bytes: a named file's extension picks the reader (OIIO creates readers by extension).
  if (format.empty() && !name.empty()) format = extensionOf(name);
  if (format.empty())
    fail(what, "unrecognised image format (expected PNG, JPEG, EXR, HDR, TIFF, BMP, GIF, WebP, "
               "PNM or TGA 2.0)");
  precheckHeader(bytes, static_cast<long long>(bytes.size()), format, what, maxPixels);

  const SpeculaImageioApi& module = imageioModule();
  FloatImage img;
  char* error = nullptr;
  const std::string fileName = "specula-memory-image." + extensionFor(format);
  const int status = module.decode_memory(bytes.data(), bytes.size(), format.c_str(), fileName.c_str(), maxPixels,
                                          &img, allocateRgb, &error);
  if (status == SPECULA_IMAGEIO_NO_READER) {
    const std::string why = error ? error : "unknown error";
    if (error) module.free_message(error);
    if (detectFormat(bytes).empty())
      fail(what, "unrecognised image format (expected PNG, JPEG, EXR, HDR, TIFF, BMP, GIF, WebP, "
                 "PNM or TGA 2.0)");
    fail(what, "no " + format + " reader available: " + why);
  }
  if (status != SPECULA_IMAGEIO_NEEDS_FILE) {
    throwOnImageioError(module, status, error, what);
    return img;
  }
  if (error) module.free_message(error);

  // Fallback: a private temporary file, removed again whatever happens.
  static std::atomic<unsigned> counter{0};
  const fs::path tmp = fs::temp_directory_path() /
                       ("specula-decode-" + std::to_string(::getpid()) + "-" +
                        std::to_string(counter.fetch_add(1)) + "." + extensionFor(format));
  struct Remove {
    fs::path p;
    ~Remove() { std::error_code ec; fs::remove(p, ec); }
  } remove{tmp};
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    if (!out) fail(what, "cannot write a temporary file");
  }
  return decodePath(tmp.string(), what, maxPixels);
}

}  // namespace

FloatImage decodeImageFile(const std::string& path, long long maxPixels) {
  try {
    return decodePath(path, path, maxPixels);
  } catch (const std::runtime_error&) {
    throw;
  } catch (const std::exception& e) {  // e.g. std::length_error or bad_alloc out of a reader
    fail(path, std::string("cannot decode image: ") + e.what());
  }
}

FloatImage decodeImageMemory(const std::vector<unsigned char>& bytes, long long maxPixels, const std::string& name) {
  try {
    return decodeMemory(bytes, maxPixels, name);
  } catch (const std::runtime_error&) {
    throw;
  } catch (const std::exception& e) {
    fail(name.empty() ? std::string("image data") : name, std::string("cannot decode image: ") + e.what());
  }
}

}  // namespace specula
