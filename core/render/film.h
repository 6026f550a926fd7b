#pragma once
// Linear float film: per pixel the sum of radiance samples, the sum of squared luminance (for
// the error estimate) and the sample count. Tiles add whole passes under one lock per tile, in
// pass order, so the result does not depend on thread count and previews are never torn.
#include <cstdint>
#include <mutex>
#include <vector>

#include "core/image/float_image.h"

namespace specula {

struct TileRect {
  int x0, y0, x1, y1;  // half-open
  int area() const { return (x1 - x0) * (y1 - y0); }
};

class Film {
 public:
  Film(int width, int height);
  int width() const { return width_; }
  int height() const { return height_; }
  // Adds per-pixel sums for a tile (row-major within the tile), each pixel having taken `samples`.
  void addTile(const TileRect& tile, const Color* sums, const float* lumSq, uint32_t samples);
  // The current estimate (mean per pixel; pixels with no sample are black).
  FloatImage image() const;
  uint32_t samples(int x, int y) const;

 private:
  int width_, height_;
  mutable std::mutex mutex_;
  std::vector<Color> sum_;
  std::vector<float> lumSq_;
  std::vector<uint32_t> count_;
};

}  // namespace specula
