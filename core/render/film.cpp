#include "core/render/film.h"

#include <stdexcept>
#include <string>

namespace specula {

Film::Film(int width, int height, int tileSize, bool ratio)
    : width_(width),
      height_(height),
      tile_(std::max(1, tileSize)),
      tilesX_((width + tile_ - 1) / tile_),
      tileArea_(size_t(tile_) * size_t(tile_)),
      pixels_(size_t(tilesX_) * size_t((height + tile_ - 1) / tile_) * tileArea_) {
  if (ratio) ratio_.resize(pixels_.size());
  // Pixel is 20 bytes: a block of tileArea_ pixels starts on a cache line when tileArea_ * 20 is
  // a multiple of 64 (tile sizes divisible by 4); other sizes still work, merely share lines.
  for (int y = 0; y < height; y += tile_)
    for (int x = 0; x < width; x += tile_) tiles_.push_back({x, y, std::min(x + tile_, width), std::min(y + tile_, height)});
}

void Film::addTile(const TileRect& tile, const Color* sums, const float* lumOdd, const uint32_t* samples,
                   const RatioSums* ratio) {
  if (tile.x0 % tile_ != 0 || tile.y0 % tile_ != 0 || tile.x1 - tile.x0 > tile_ || tile.y1 - tile.y0 > tile_)
    throw std::invalid_argument("Film::addTile: the tile is not one of the film's grid");
  if (bool(ratio) != hasRatio())
    throw std::invalid_argument("Film::addTile: ratio sums are given exactly when the film keeps them");
  std::shared_lock<std::shared_mutex> lock(mutex_);
  Pixel* block = &pixels_[blockIndex(tile.x0, tile.y0)];
  RatioSums* ratioBlock = ratio ? &ratio_[blockIndex(tile.x0, tile.y0)] : nullptr;
  const int w = tile.x1 - tile.x0;
  for (int y = 0; y < tile.y1 - tile.y0; ++y) {
    Pixel* row = block + size_t(y) * tile_;
    for (int x = 0; x < w; ++x) {
      const size_t j = size_t(y) * w + x;
      if (samples[j] == 0) continue;
      row[x].sum += sums[j];
      row[x].lumOdd += lumOdd[j];
      row[x].count += samples[j];
      if (ratio) ratioBlock[size_t(y) * tile_ + x] += ratio[j];
    }
  }
}

FloatImage Film::image() const {
  std::unique_lock<std::shared_mutex> lock(mutex_);
  FloatImage img(width_, height_);
  for (const TileRect& t : tiles_)
    visit(t, [&](int x, int y, size_t i) {
      if (pixels_[i].count > 0) img.set(x, y, total(i) / float(pixels_[i].count));
    });
  return img;
}

FilmMoments Film::moments() const {
  const size_t n = size_t(width_) * size_t(height_);
  FilmMoments m;
  m.mean.assign(n, 0.0f);
  m.halfDiff.assign(n, 0.0f);
  m.count.assign(n, 0);
  forEachMoment([&](int x, int y, const PixelMoment& pm) {
    const size_t i = size_t(y) * size_t(width_) + size_t(x);
    m.mean[i] = pm.mean;
    m.halfDiff[i] = pm.halfDiff;
    m.count[i] = pm.count;
  });
  return m;
}

void Film::updateMoments(FilmMoments& m, const std::vector<uint8_t>& changed) const {
  if (m.count.empty()) {
    m = moments();
    return;
  }
  std::unique_lock<std::shared_mutex> lock(mutex_);
  for (int y = 0; y < height_; ++y)
    for (int x = 0; x < width_; ++x) {
      const size_t i = size_t(y) * size_t(width_) + size_t(x);
      if (!changed[i]) continue;
      const PixelMoment pm = moment(index(x, y));
      m.mean[i] = pm.mean;
      m.halfDiff[i] = pm.halfDiff;
      m.count[i] = pm.count;
    }
}

bool Film::isTileAligned(const TileRect& r) const {
  const auto onGrid = [&](int v, int edge) { return v == edge || v % tile_ == 0; };
  return r.x0 >= 0 && r.y0 >= 0 && r.x0 < r.x1 && r.y0 < r.y1 && r.x1 <= width_ && r.y1 <= height_ &&
         r.x0 % tile_ == 0 && r.y0 % tile_ == 0 && onGrid(r.x1, width_) && onGrid(r.y1, height_);
}

namespace {
void checkInside(const TileRect& r, int width, int height, const char* what) {
  if (r.x0 < 0 || r.y0 < 0 || r.x0 >= r.x1 || r.y0 >= r.y1 || r.x1 > width || r.y1 > height)
    throw std::invalid_argument(std::string(what) + ": the rectangle is empty or leaves the image");
}
}  // namespace

void Film::readPixels(const TileRect& r, Color* sums, float* lumOdd, uint32_t* counts, RatioSums* ratio) const {
  checkInside(r, width_, height_, "Film::readPixels");
  std::unique_lock<std::shared_mutex> lock(mutex_);
  const size_t w = size_t(r.x1 - r.x0);
  for (int y = r.y0; y < r.y1; ++y)
    for (int x = r.x0; x < r.x1; ++x) {
      const Pixel& p = pixels_[index(x, y)];
      const size_t j = size_t(y - r.y0) * w + size_t(x - r.x0);
      sums[j] = p.sum;
      lumOdd[j] = p.lumOdd;
      counts[j] = p.count;
      if (ratio) ratio[j] = ratio_.empty() ? RatioSums{} : ratio_[index(x, y)];
    }
}

void Film::writePixels(const TileRect& r, const Color* sums, const float* lumOdd, const uint32_t* counts,
                       const RatioSums* ratio) {
  checkInside(r, width_, height_, "Film::writePixels");
  std::unique_lock<std::shared_mutex> lock(mutex_);
  if (ratio && ratio_.empty()) ratio_.resize(pixels_.size());  // readers are locked out
  const size_t w = size_t(r.x1 - r.x0);
  for (int y = r.y0; y < r.y1; ++y)
    for (int x = r.x0; x < r.x1; ++x) {
      Pixel& p = pixels_[index(x, y)];
      const size_t j = size_t(y - r.y0) * w + size_t(x - r.x0);
      p.sum = sums[j];
      p.lumOdd = lumOdd[j];
      p.count = counts[j];
      if (!ratio_.empty()) ratio_[index(x, y)] = ratio ? ratio[j] : RatioSums{};
    }
}

uint32_t Film::samples(int x, int y) const {
  std::unique_lock<std::shared_mutex> lock(mutex_);
  return pixels_[index(x, y)].count;
}

}  // namespace specula
