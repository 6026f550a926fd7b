#include "core/render/film.h"

namespace specula {

Film::Film(int width, int height)
    : width_(width),
      height_(height),
      sum_(size_t(width) * height),
      lumOdd_(size_t(width) * height, 0.0f),
      count_(size_t(width) * height, 0) {}

void Film::addTile(const TileRect& tile, const Color* sums, const float* lumOdd, const uint32_t* samples) {
  std::lock_guard<std::mutex> lock(mutex_);
  const int w = tile.x1 - tile.x0;
  for (int y = tile.y0; y < tile.y1; ++y) {
    for (int x = tile.x0; x < tile.x1; ++x) {
      const size_t j = size_t(y - tile.y0) * w + (x - tile.x0);
      if (samples[j] == 0) continue;
      const size_t i = size_t(y) * width_ + x;
      sum_[i] += sums[j];
      lumOdd_[i] += lumOdd[j];
      count_[i] += samples[j];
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

FilmMoments Film::moments() const {
  std::lock_guard<std::mutex> lock(mutex_);
  const size_t n = sum_.size();
  FilmMoments m;
  m.mean.assign(n, 0.0f);
  m.halfDiff.assign(n, 0.0f);
  m.count = count_;
  for (size_t i = 0; i < n; ++i) {
    const uint32_t c = count_[i];
    if (c == 0) continue;
    const float total = luminance(sum_[i]);
    m.mean[i] = total / float(c);
    if (c < 2) continue;
    // Samples of a pixel are indexed 0..c-1: (c + 1) / 2 even ones, c / 2 odd ones.
    const float odd = lumOdd_[i], even = total - odd;
    m.halfDiff[i] = even / float((c + 1) / 2) - odd / float(c / 2);
  }
  return m;
}

uint32_t Film::samples(int x, int y) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return count_[size_t(y) * width_ + x];
}

}  // namespace specula
