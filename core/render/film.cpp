#include "core/render/film.h"

namespace specula {

Film::Film(int width, int height)
    : width_(width),
      height_(height),
      sum_(size_t(width) * height),
      lumSq_(size_t(width) * height, 0.0f),
      count_(size_t(width) * height, 0) {}

void Film::addTile(const TileRect& tile, const Color* sums, const float* lumSq, uint32_t samples) {
  std::lock_guard<std::mutex> lock(mutex_);
  const int w = tile.x1 - tile.x0;
  for (int y = tile.y0; y < tile.y1; ++y) {
    for (int x = tile.x0; x < tile.x1; ++x) {
      const size_t i = size_t(y) * width_ + x;
      const size_t j = size_t(y - tile.y0) * w + (x - tile.x0);
      sum_[i] += sums[j];
      lumSq_[i] += lumSq[j];
      count_[i] += samples;
    }
  }
}

FloatImage Film::image() const {
  std::lock_guard<std::mutex> lock(mutex_);
  FloatImage img(width_, height_);
  for (int y = 0; y < height_; ++y)
    for (int x = 0; x < width_; ++x) {
      const size_t i = size_t(y) * width_ + x;
      if (count_[i] > 0) img.set(x, y, sum_[i] / float(count_[i]));
    }
  return img;
}

uint32_t Film::samples(int x, int y) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return count_[size_t(y) * width_ + x];
}

}  // namespace specula
