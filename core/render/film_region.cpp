#include "core/render/film_region.h"

#include <cstring>
#include <stdexcept>
#include <string>

namespace specula {
namespace {

constexpr unsigned char kMagic[4] = {'S', 'P', 'F', 'R'};
constexpr uint32_t kPlainFormat = 1, kRatioFormat = 2;
constexpr size_t kHeaderBytes = 4 + 4 + 4 * 4;
constexpr size_t kPixelBytes = 5 * 4;
constexpr size_t kRatioBytes = 8 * 4;  // format 2's addition per pixel
// A region is at most as large as the loader lets an image be (2^26 pixels).
constexpr int64_t kMaxArea = int64_t(1) << 26;

void put32(std::vector<unsigned char>& out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<unsigned char>(v >> (8 * i)));
}
void putFloat(std::vector<unsigned char>& out, float f) {
  uint32_t bits;
  std::memcpy(&bits, &f, 4);
  put32(out, bits);
}
uint32_t get32(const unsigned char* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}
float getFloat(const unsigned char* p) {
  const uint32_t bits = get32(p);
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}

void checkSizes(const FilmRegion& region, const char* what) {
  const size_t n = size_t(region.rect.area());
  if (region.sums.size() != n || region.lumOdd.size() != n || region.counts.size() != n ||
      (!region.ratio.empty() && region.ratio.size() != n))
    throw std::invalid_argument(std::string(what) + ": the pixel arrays do not match the rectangle");
}

}  // namespace

FilmRegion extractRegion(const Film& film, const TileRect& rect) {
  FilmRegion r;
  r.rect = rect;
  const size_t n = rect.x1 > rect.x0 && rect.y1 > rect.y0 ? size_t(rect.area()) : 0;
  r.sums.resize(n);
  r.lumOdd.resize(n);
  r.counts.resize(n);
  if (film.hasRatio()) r.ratio.resize(n);
  film.readPixels(rect, r.sums.data(), r.lumOdd.data(), r.counts.data(), r.ratio.empty() ? nullptr : r.ratio.data());
  return r;
}

void storeRegion(Film& film, const FilmRegion& region) {
  checkSizes(region, "storeRegion");
  film.writePixels(region.rect, region.sums.data(), region.lumOdd.data(), region.counts.data(),
                   region.ratio.empty() ? nullptr : region.ratio.data());
}

std::vector<unsigned char> encodeFilmRegion(const FilmRegion& region) {
  checkSizes(region, "encodeFilmRegion");
  const size_t n = size_t(region.rect.area());
  const bool ratio = !region.ratio.empty();
  std::vector<unsigned char> out;
  out.reserve(kHeaderBytes + n * (kPixelBytes + (ratio ? kRatioBytes : 0)));
  for (unsigned char c : kMagic) out.push_back(c);
  put32(out, ratio ? kRatioFormat : kPlainFormat);
  for (int v : {region.rect.x0, region.rect.y0, region.rect.x1, region.rect.y1}) put32(out, uint32_t(v));
  for (size_t i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) putFloat(out, region.sums[i][c]);
    putFloat(out, region.lumOdd[i]);
    put32(out, region.counts[i]);
    if (!ratio) continue;
    const RatioSums& q = region.ratio[i];
    for (float f : {q.shadowed.x, q.shadowed.y, q.shadowed.z, q.unshadowed, q.analytic, q.shadowedLumOdd,
                    q.unshadowedOdd, q.analyticOdd})
      putFloat(out, f);
  }
  return out;
}

FilmRegion decodeFilmRegion(const unsigned char* data, size_t size) {
  if (size < kHeaderBytes || std::memcmp(data, kMagic, 4) != 0)
    throw std::invalid_argument("not a film region (no SPFR header)");
  const uint32_t format = get32(data + 4);
  if (format != kPlainFormat && format != kRatioFormat)
    throw std::invalid_argument("film region format " + std::to_string(format) + ", this build reads " +
                                std::to_string(kPlainFormat) + " and " + std::to_string(kRatioFormat));
  const bool ratio = format == kRatioFormat;
  const size_t pixelBytes = kPixelBytes + (ratio ? kRatioBytes : 0);
  FilmRegion r;
  int32_t v[4];
  for (int i = 0; i < 4; ++i) v[i] = int32_t(get32(data + 8 + 4 * i));
  r.rect = {v[0], v[1], v[2], v[3]};
  if (v[0] < 0 || v[1] < 0 || v[2] <= v[0] || v[3] <= v[1] || int64_t(v[2] - v[0]) * (v[3] - v[1]) > kMaxArea)
    throw std::invalid_argument("film region rectangle [" + std::to_string(v[0]) + ", " + std::to_string(v[1]) + ", " +
                                std::to_string(v[2]) + ", " + std::to_string(v[3]) + ") is empty or too large");
  const size_t n = size_t(r.rect.area());
  if (size != kHeaderBytes + n * pixelBytes)
    throw std::invalid_argument("film region of " + std::to_string(n) + " pixels is " + std::to_string(size) +
                                " bytes, expected " + std::to_string(kHeaderBytes + n * pixelBytes));
  r.sums.resize(n);
  r.lumOdd.resize(n);
  r.counts.resize(n);
  if (ratio) r.ratio.resize(n);
  const unsigned char* p = data + kHeaderBytes;
  for (size_t i = 0; i < n; ++i, p += pixelBytes) {
    r.sums[i] = Color(getFloat(p), getFloat(p + 4), getFloat(p + 8));
    r.lumOdd[i] = getFloat(p + 12);
    r.counts[i] = get32(p + 16);
    if (!ratio) continue;
    const unsigned char* q = p + kPixelBytes;
    RatioSums& s = r.ratio[i];
    s.shadowed = Color(getFloat(q), getFloat(q + 4), getFloat(q + 8));
    s.unshadowed = getFloat(q + 12);
    s.analytic = getFloat(q + 16);
    s.shadowedLumOdd = getFloat(q + 20);
    s.unshadowedOdd = getFloat(q + 24);
    s.analyticOdd = getFloat(q + 28);
  }
  return r;
}

}  // namespace specula
