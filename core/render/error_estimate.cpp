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

namespace {

// The image's mean luminance, what adaptive errors are relative to (at least 1e-12: a black
// image converges at once).
double imageMean(const FilmMoments& m) {
  double sumMean = 0;
  for (float v : m.mean) sumMean += v;
  return std::max(sumMean / double(std::max<size_t>(1, m.mean.size())), 1e-12);
}

// Pixel (x, y)'s estimated standard error over `scale`: the 5x5 average of (A - B)^2 / 4 over the
// neighbours with 2 samples or more.
double windowError(const FilmMoments& m, int width, int height, int x, int y, double scale) {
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
  return std::sqrt(err2 / std::max(1, k)) / scale;
}

}  // namespace

size_t markConverged(const FilmMoments& m, int width, int height, const AdaptiveRule& rule,
                     std::vector<uint8_t>& active) {
  const double mean = imageMean(m);
  // Pixels that must go on: active and not yet converged.
  std::vector<uint8_t> goOn(active.size(), 0);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const size_t i = size_t(y) * width + x;
      goOn[i] = active[i] && (m.count[i] < std::max(2u, rule.minSamples) ||
                              !(windowError(m, width, height, x, y, mean) < rule.target));
    }
  // Active: those and their 3x3 neighbourhood.
  size_t remaining = 0;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      bool on = false;
      for (int yy = std::max(0, y - 1); yy <= std::min(height - 1, y + 1) && !on; ++yy)
        for (int xx = std::max(0, x - 1); xx <= std::min(width - 1, x + 1) && !on; ++xx)
          on = goOn[size_t(yy) * width + xx] != 0;
      active[size_t(y) * width + x] = on;
      remaining += on;
    }
  return remaining;
}

int64_t forecastRemainingSamples(const FilmMoments& m, int width, int height, const AdaptiveRule& rule,
                                 const std::vector<uint8_t>& active, const std::vector<uint32_t>& passEnds) {
  const double mean = imageMean(m);
  const uint32_t last = passEnds.empty() ? 0 : passEnds.back();
  int64_t remaining = 0;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const size_t i = size_t(y) * width + x;
      if (!active[i]) continue;
      const uint32_t n = m.count[i];
      double need = double(last);  // unknown error (fewer than 2 samples): the most it may take
      if (n >= 2) {
        const double rel = windowError(m, width, height, x, y, mean);
        need = std::max(double(rule.minSamples), double(n) * (rel / rule.target) * (rel / rule.target));
      }
      // Pixels are judged only at the end of a pass: the first pass end at or after the need.
      const auto end = std::lower_bound(passEnds.begin(), passEnds.end(), uint32_t(std::min(need, double(last))));
      const uint32_t stop = end == passEnds.end() ? last : *end;
      if (stop > n) remaining += stop - n;
    }
  }
  return remaining;
}

}  // namespace specula
