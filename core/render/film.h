#pragma once
// Linear float film: per pixel the sum of radiance samples, the luminance sum of the odd-indexed
// samples (even and odd halves give an honest error estimate, see error_estimate.h) and the sample
// count; for the ratio estimator also the sums of ratio_estimator.h, which the pixel's value uses.
// Tiles add whole passes, in pass order, so the result does not depend on thread count, and readers
// never see part of a tile.
#include <algorithm>
#include <cstdint>
#include <mutex>
#include <new>
#include <shared_mutex>
#include <vector>

#include "core/image/float_image.h"
#include "core/render/ratio_estimator.h"

namespace specula {

struct TileRect {
  int x0, y0, x1, y1;  // half-open
  int area() const { return (x1 - x0) * (y1 - y0); }
};

// One pixel's luminance statistics.
struct PixelMoment {
  float mean = 0;      // luminance mean
  float halfDiff = 0;  // mean of even-indexed minus mean of odd-indexed samples (0 if < 2)
  uint32_t count = 0;
};

// Per-pixel luminance statistics, row-major.
struct FilmMoments {
  std::vector<float> mean;     // luminance mean
  std::vector<float> halfDiff; // mean of even-indexed minus mean of odd-indexed samples (0 if < 2)
  std::vector<uint32_t> count;
};

class Film {
 public:
  // tileSize: the renderer's tile grid. The film is stored tile by tile (each tile's pixels in one
  // 64-byte aligned block), so adding a tile writes one contiguous block and neighbouring tiles
  // added by different threads share no cache line. ratio: the film keeps the ratio estimator's
  // sums (a film without them gets them when a region that has them is written into it).
  explicit Film(int width, int height, int tileSize = 16, bool ratio = false);
  int width() const { return width_; }
  int height() const { return height_; }
  // The tile grid, row by row (edge tiles cut to the image): the tiles addTile takes.
  const std::vector<TileRect>& tiles() const { return tiles_; }
  int tileSize() const { return tile_; }
  // Adds per-pixel sums for a tile of the grid (row-major within the tile). samples[j] is how
  // many samples pixel j took in this pass (0: it was not sampled). Threads may add different
  // tiles at the same time; readers (image, moments, samples) see whole tiles only. ratio: the
  // pixels' ratio sums of this pass, for a film made with them (else null).
  void addTile(const TileRect& tile, const Color* sums, const float* lumOdd, const uint32_t* samples,
               const RatioSums* ratio = nullptr);
  bool hasRatio() const { return !ratio_.empty(); }
  // The current estimate (mean per pixel; pixels with no sample are black).
  FloatImage image() const;
  FilmMoments moments() const;
  // Brings `m` (moments() of this film, earlier) up to date where changed[i] (row-major) is set:
  // what an adaptive render needs after a pass that sampled only some pixels. An empty `m` is
  // computed whole.
  void updateMoments(FilmMoments& m, const std::vector<uint8_t>& changed) const;
  // Calls f(x, y, const PixelMoment&) for every pixel, tile by tile, under the film's lock: the
  // statistics without copying the film (the error estimate reads them so).
  template <class F>
  void forEachMoment(F&& f) const {
    std::unique_lock<std::shared_mutex> lock(mutex_);
    for (const TileRect& t : tiles_) visit(t, [&](int x, int y, size_t i) { f(x, y, moment(i)); });
  }
  // The same for the pixels of one tile of the grid (shared lock: other tiles may be added
  // meanwhile, not this one).
  template <class F>
  void forEachMomentIn(const TileRect& tile, F&& f) const {
    std::shared_lock<std::shared_mutex> lock(mutex_);
    visit(tile, [&](int x, int y, size_t i) { f(x, y, moment(i)); });
  }
  uint32_t samples(int x, int y) const;
  // Whether `rect` is a union of whole tiles of the grid (corners on the grid or the image's
  // edge, inside the image, not empty): what a region render takes.
  bool isTileAligned(const TileRect& rect) const;
  // The raw per-pixel data of a rectangle inside the image, row-major within it (for film_region.h):
  // read whole tiles only (the film's lock), written over what was there. ratio may be null: read,
  // nothing; written, the pixels have no ratio sums (zero: their plain sampled value stands).
  void readPixels(const TileRect& rect, Color* sums, float* lumOdd, uint32_t* counts, RatioSums* ratio = nullptr) const;
  void writePixels(const TileRect& rect, const Color* sums, const float* lumOdd, const uint32_t* counts,
                   const RatioSums* ratio = nullptr);
  // Asks the CPU to fetch a tile's block into its cache (a hint: call it before rendering the
  // tile, so adding the tile does not wait for memory).
  void prefetchTile(const TileRect& tile) const {
    const char* p = reinterpret_cast<const char*>(&pixels_[blockIndex(tile.x0, tile.y0)]);
    for (size_t off = 0; off < tileArea_ * sizeof(Pixel); off += 64) __builtin_prefetch(p + off, 1, 2);
    if (ratio_.empty()) return;
    const char* r = reinterpret_cast<const char*>(&ratio_[blockIndex(tile.x0, tile.y0)]);
    for (size_t off = 0; off < tileArea_ * sizeof(RatioSums); off += 64) __builtin_prefetch(r + off, 1, 2);
  }

 private:
  struct Pixel {
    Color sum{0.0f};
    float lumOdd = 0.0f;
    uint32_t count = 0;
  };
  template <class T>
  struct CacheLineAllocator {  // 64-byte aligned storage for the tile blocks
    using value_type = T;
    CacheLineAllocator() = default;
    template <class U>
    CacheLineAllocator(const CacheLineAllocator<U>&) {}
    T* allocate(size_t n) { return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t(64))); }
    void deallocate(T* p, size_t) { ::operator delete(p, std::align_val_t(64)); }
    bool operator==(const CacheLineAllocator&) const { return true; }
    bool operator!=(const CacheLineAllocator&) const { return false; }
  };
  // The pixel's value times its count: the radiance sum, with the ratio estimator's gain.
  Color total(size_t i) const {
    const Pixel& p = pixels_[i];
    if (ratio_.empty()) return p.sum;
    const RatioSums& r = ratio_[i];
    return p.sum + ratioGain(r.shadowed, r.analytic, r.unshadowed);
  }
  PixelMoment moment(size_t i) const {  // inline: once per pixel in the error sums
    const Pixel& p = pixels_[i];
    PixelMoment pm;
    pm.count = p.count;
    if (pm.count == 0) return pm;
    const float lum = luminance(p.sum);
    pm.mean = (ratio_.empty() ? lum : luminance(total(i))) / float(pm.count);
    if (pm.count < 2) return pm;
    // Samples of a pixel are indexed 0..c-1: (c + 1) / 2 even ones, c / 2 odd ones.
    float odd = p.lumOdd, even = lum - odd;
    if (!ratio_.empty()) {
      const RatioHalves h = ratioHalves(lum, p.lumOdd, ratio_[i]);
      even = h.even;
      odd = h.odd;
    }
    pm.halfDiff = even / float((pm.count + 1) / 2) - odd / float(pm.count / 2);
    return pm;
  }
  // Index of the first pixel of the tile holding (x, y); x and y are multiples of the tile size.
  size_t blockIndex(int x, int y) const { return (size_t(y / tile_) * tilesX_ + size_t(x / tile_)) * tileArea_; }
  size_t index(int x, int y) const {
    return blockIndex(x - x % tile_, y - y % tile_) + size_t(y % tile_) * tile_ + size_t(x % tile_);
  }
  // f(x, y, index of the pixel) for the pixels of a tile of the grid, row by row; the caller locks.
  template <class F>
  void visit(const TileRect& tile, F&& f) const {
    const size_t block = blockIndex(tile.x0, tile.y0);
    for (int y = tile.y0; y < tile.y1; ++y)
      for (int x = tile.x0; x < tile.x1; ++x) f(x, y, block + size_t(y - tile.y0) * tile_ + size_t(x - tile.x0));
  }

  int width_, height_, tile_, tilesX_;
  size_t tileArea_;
  std::vector<TileRect> tiles_;
  // Shared by threads adding (disjoint) tiles, exclusive for readers.
  mutable std::shared_mutex mutex_;
  std::vector<Pixel, CacheLineAllocator<Pixel>> pixels_;
  std::vector<RatioSums, CacheLineAllocator<RatioSums>> ratio_;  // as pixels_, or empty
};

}  // namespace specula
