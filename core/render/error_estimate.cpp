#include "core/render/error_estimate.h"

#include <algorithm>
#include <cmath>

namespace specula {
namespace {

// Window of the per-pixel error estimate: 5x5 pixels give ~25 degrees of freedom, so a pixel
// rarely stops early on a lucky estimate (its 5th percentile is 0.76x the true error, against
// 0.61x for 3x3).
constexpr int kRadius = 2;

}  // namespace

void ErrorSums::add(const PixelMoment& pm) {
  complete = complete && pm.count >= 2;
  sumMean += pm.mean;
  sumErr2 += 0.25 * double(pm.halfDiff) * double(pm.halfDiff);
  ++pixels;
}

ErrorSums& ErrorSums::operator+=(const ErrorSums& o) {
  sumMean += o.sumMean;
  sumErr2 += o.sumErr2;
  pixels += o.pixels;
  complete = complete && o.complete;
  return *this;
}

ErrorSums tileErrorSums(const Film& film, const TileRect& tile) {
  ErrorSums e;
  film.forEachMomentIn(tile, [&](int, int, const PixelMoment& pm) { e.add(pm); });
  return e;
}

ImageErrorEstimate estimateImageError(const ErrorSums& sums) {
  ImageErrorEstimate e;
  if (!sums.complete || sums.pixels == 0) return e;
  e.meanLuminance = sums.sumMean / double(sums.pixels);
  e.relativeRmse = e.meanLuminance > 0 ? std::sqrt(sums.sumErr2 / double(sums.pixels)) / e.meanLuminance : 0.0;
  return e;
}

ImageErrorEstimate estimateImageError(const Film& film) {
  ErrorSums e;
  film.forEachMoment([&](int, int, const PixelMoment& pm) { e.add(pm); });
  return estimateImageError(e);
}

size_t markConverged(const FilmMoments& m, int width, int height, double target, uint32_t minSamples,
                     double darkFraction, std::vector<uint8_t>& active) {
  double sumMean = 0;
  for (float v : m.mean) sumMean += v;
  const double floorL = darkFraction * sumMean / double(std::max<size_t>(1, m.mean.size()));
  size_t remaining = 0;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const size_t i = size_t(y) * width + x;
      if (!active[i]) continue;
      if (m.count[i] < std::max(2u, minSamples)) {
        ++remaining;
        continue;
      }
      double err2 = 0;
      int k = 0;
      for (int dy = -kRadius; dy <= kRadius; ++dy)
        for (int dx = -kRadius; dx <= kRadius; ++dx) {
          const int xx = x + dx, yy = y + dy;
          if (xx < 0 || yy < 0 || xx >= width || yy >= height) continue;
          const size_t j = size_t(yy) * width + xx;
          if (m.count[j] < 2) continue;
          err2 += 0.25 * double(m.halfDiff[j]) * double(m.halfDiff[j]);
          ++k;
        }
      const double rel = std::sqrt(err2 / std::max(1, k)) / std::max(double(m.mean[i]), std::max(floorL, 1e-12));
      if (rel < target) {
        active[i] = 0;
      } else {
        ++remaining;
      }
    }
  }
  return remaining;
}

}  // namespace specula
