#pragma once
// Linear float film: per pixel the sum of radiance samples, the luminance sum of the odd-indexed
// samples (even and odd halves give an honest error estimate, see error_estimate.h) and the sample
// count. Tiles add whole passes under one lock per tile, in pass order, so the result does not
// depend on thread count and previews are never torn.
#include <cstdint>
#include <mutex>
#include <vector>

#include "core/image/float_image.h"

namespace specula {

struct TileRect {
  int x0, y0, x1, y1;  // half-open
  int area() const { return (x1 - x0) * (y1 - y0); }
};

// Per-pixel luminance statistics, row-major.
struct FilmMoments {
  std::vector<float> mean;     // luminance mean
  std::vector<float> halfDiff; // mean of even-indexed minus mean of odd-indexed samples (0 if < 2)
  std::vector<uint32_t> count;
};

class Film {
 public:
  Film(int width, int height);
  int width() const { return width_; }
  int height() const { return height_; }
  // Adds per-pixel sums for a tile (row-major within the tile). samples[j] is how many samples
  // pixel j took in this pass (0: it was not sampled).
  void addTile(const TileRect& tile, const Color* sums, const float* lumOdd, const uint32_t* samples);
  // The current estimate (mean per pixel; pixels with no sample are black).
  FloatImage image() const;
  FilmMoments moments() const;
  uint32_t samples(int x, int y) const;

 private:
  int width_, height_;
  mutable std::mutex mutex_;
  std::vector<Color> sum_;
  std::vector<float> lumOdd_;
  std::vector<uint32_t> count_;
};

}  // namespace specula
