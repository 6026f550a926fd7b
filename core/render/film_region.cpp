#include "core/render/film_region.h"

#include <cstring>
#include <stdexcept>
#include <string>

namespace specula {
namespace {

constexpr unsigned char kMagic[4] = {'S', 'P', 'F', 'R'};
constexpr uint32_t kFormat = 1;
constexpr size_t kHeaderBytes = 4 + 4 + 4 * 4;
constexpr size_t kPixelBytes = 5 * 4;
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

}  // namespace

FilmRegion extractRegion(const Film& film, const TileRect& rect) {
  FilmRegion r;
  r.rect = rect;
  const size_t n = rect.x1 > rect.x0 && rect.y1 > rect.y0 ? size_t(rect.area()) : 0;
  r.sums.resize(n);
  r.lumOdd.resize(n);
  r.counts.resize(n);
  film.readPixels(rect, r.sums.data(), r.lumOdd.data(), r.counts.data());
  return r;
}

void storeRegion(Film& film, const FilmRegion& region) {
  const size_t n = size_t(region.rect.area());
  if (region.sums.size() != n || region.lumOdd.size() != n || region.counts.size() != n)
    throw std::invalid_argument("storeRegion: the pixel arrays do not match the rectangle");
  film.writePixels(region.rect, region.sums.data(), region.lumOdd.data(), region.counts.data());
}

std::vector<unsigned char> encodeFilmRegion(const FilmRegion& region) {
  const size_t n = size_t(region.rect.area());
  if (region.sums.size() != n || region.lumOdd.size() != n || region.counts.size() != n)
    throw std::invalid_argument("encodeFilmRegion: the pixel arrays do not match the rectangle");
  std::vector<unsigned char> out;
  out.reserve(kHeaderBytes + n * kPixelBytes);
  for (unsigned char c : kMagic) out.push_back(c);
  put32(out, kFormat);
  for (int v : {region.rect.x0, region.rect.y0, region.rect.x1, region.rect.y1}) put32(out, uint32_t(v));
  for (size_t i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) putFloat(out, region.sums[i][c]);
    putFloat(out, region.lumOdd[i]);
    put32(out, region.counts[i]);
  }
  return out;
}

FilmRegion decodeFilmRegion(const unsigned char* data, size_t size) {
  if (size < kHeaderBytes || std::memcmp(data, kMagic, 4) != 0)
    throw std::invalid_argument("not a film region (no SPFR header)");
  if (get32(data + 4) != kFormat)
    throw std::invalid_argument("film region format " + std::to_string(get32(data + 4)) + ", this build reads " +
                                std::to_string(kFormat));
  FilmRegion r;
  int32_t v[4];
  for (int i = 0; i < 4; ++i) v[i] = int32_t(get32(data + 8 + 4 * i));
  r.rect = {v[0], v[1], v[2], v[3]};
  if (v[0] < 0 || v[1] < 0 || v[2] <= v[0] || v[3] <= v[1] || int64_t(v[2] - v[0]) * (v[3] - v[1]) > kMaxArea)
    throw std::invalid_argument("film region rectangle [" + std::to_string(v[0]) + ", " + std::to_string(v[1]) + ", " +
                                std::to_string(v[2]) + ", " + std::to_string(v[3]) + ") is empty or too large");
  const size_t n = size_t(r.rect.area());
  if (size != kHeaderBytes + n * kPixelBytes)
    throw std::invalid_argument("film region of " + std::to_string(n) + " pixels is " + std::to_string(size) +
                                " bytes, expected " + std::to_string(kHeaderBytes + n * kPixelBytes));
  r.sums.resize(n);
  r.lumOdd.resize(n);
  r.counts.resize(n);
  const unsigned char* p = data + kHeaderBytes;
  for (size_t i = 0; i < n; ++i, p += kPixelBytes) {
    r.sums[i] = Color(getFloat(p), getFloat(p + 4), getFloat(p + 8));
    r.lumOdd[i] = getFloat(p + 12);
    r.counts[i] = get32(p + 16);
  }
  return r;
}

}  // namespace specula
