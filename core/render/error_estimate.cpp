#include "core/render/error_estimate.h"

#include <algorithm>
#include <limits>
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

WindowErrors::WindowErrors(const FilmMoments& m, int width, int height)
    : m_(m), width_(width), height_(height), mean_(imageMean(m)),
      errors_(size_t(width) * size_t(height), std::numeric_limits<double>::quiet_NaN()) {}

double WindowErrors::at(int x, int y) {
  double& e = errors_[size_t(y) * size_t(width_) + size_t(x)];
  if (std::isnan(e)) e = windowError(m_, width_, height_, x, y, mean_);
  return e;
}

size_t markConverged(const FilmMoments& m, int width, int height, const AdaptiveRule& rule,
                     std::vector<uint8_t>& active) {
  WindowErrors errors(m, width, height);
  return markConverged(m, errors, rule, active);
}

size_t markConverged(const FilmMoments& m, WindowErrors& errors, const AdaptiveRule& rule,
                     std::vector<uint8_t>& active) {
  const int width = errors.width(), height = errors.height();
  // Pixels that must go on: active and not yet converged.
  std::vector<uint8_t> goOn(active.size(), 0);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const size_t i = size_t(y) * width + x;
      const uint32_t n = m.count[i];
      const double bar = n < rule.trustedSamples ? rule.target * n / rule.trustedSamples : rule.target;
      goOn[i] = active[i] && (n < std::max(2u, rule.minSamples) || !(errors.at(x, y) < bar));
    }
  // Active: those and their 3x3 neighbourhood (spread from the few that go on, late in a render).
  std::fill(active.begin(), active.end(), uint8_t(0));
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      if (!goOn[size_t(y) * width + x]) continue;
      for (int yy = std::max(0, y - 1); yy <= std::min(height - 1, y + 1); ++yy)
        for (int xx = std::max(0, x - 1); xx <= std::min(width - 1, x + 1); ++xx) active[size_t(yy) * width + xx] = 1;
    }
  return size_t(std::count(active.begin(), active.end(), uint8_t(1)));
}

int64_t forecastRemainingSamples(const FilmMoments& m, int width, int height, const AdaptiveRule& rule,
                                 const std::vector<uint8_t>& active, const std::vector<uint32_t>& passEnds) {
  WindowErrors errors(m, width, height);
  return forecastRemainingSamples(m, errors, rule, active, passEnds);
}

int64_t forecastRemainingSamples(const FilmMoments& m, WindowErrors& errors, const AdaptiveRule& rule,
                                 const std::vector<uint8_t>& active, const std::vector<uint32_t>& passEnds) {
  const uint32_t last = passEnds.empty() ? 0 : passEnds.back();
  const int width = errors.width();
  int64_t remaining = 0;
  for (size_t i = 0; i < active.size(); ++i) {
    if (!active[i]) continue;
    const uint32_t n = m.count[i];
    double need = double(last);  // unknown error (fewer than 2 samples): the most it may take
    if (n >= 2) {
      const double rel = errors.at(int(i % size_t(width)), int(i / size_t(width)));
      need = double(n) * (rel / rule.target) * (rel / rule.target);
      // Below trustedSamples the bar is target x m / T: e sqrt(n / m) < target m / T first holds at
      // m = (e sqrt(n) T / target)^(2/3), which meets the formula above at m = T.
      const double t = double(rule.trustedSamples);
      if (need < t) need = std::cbrt(need * t * t);
      need = std::max(double(rule.minSamples), need);
    }
    // Pixels are judged only at the end of a pass: the first pass end at or after the need (rounded
    // up, less a rounding's worth: an estimate that is a pass end to float precision is that end).
    const double at = std::ceil(std::min(need, double(last)) * (1 - 1e-6));
    const auto end = std::lower_bound(passEnds.begin(), passEnds.end(), uint32_t(at));
    const uint32_t stop = end == passEnds.end() ? last : *end;
    if (stop > n) remaining += stop - n;
  }
  return remaining;
}

}  // namespace specula
