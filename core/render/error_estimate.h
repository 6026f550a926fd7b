#pragma once
// Error estimates from the film's even/odd halves. When the even and the odd samples of a pixel
// are independent estimates A and B of its value (random sampling, or two independent stratified
// replicates, see PixelSampler), the full mean is (A + B) / 2 and (A - B)^2 / 4 is an unbiased
// estimate of its squared error. (Halves of ONE stratified pattern are not independent: measured
// here, that overestimates the error 2-3x.)
#include <cstdint>
#include <vector>

#include "core/render/film.h"

namespace specula {

struct ImageErrorEstimate {
  double relativeRmse = -1;  // sqrt(mean e_i^2) / mean luminance; -1 before 2 samples per pixel
  double meanLuminance = 0;
};

// The sums behind the estimate, for part of the film: renderers keep one per tile, taken right
// after the tile is added, and combine them in tile order (deterministic) after each pass.
struct ErrorSums {
  double sumMean = 0, sumErr2 = 0;
  size_t pixels = 0;
  bool complete = true;  // every pixel has 2 samples or more
  void add(const PixelMoment& pm);
  ErrorSums& operator+=(const ErrorSums& o);
};
ErrorSums tileErrorSums(const Film& film, const TileRect& tile);
ImageErrorEstimate estimateImageError(const ErrorSums& sums);
ImageErrorEstimate estimateImageError(const Film& film);  // the whole film

// Adaptive sampling decision: marks pixels whose estimated relative standard error is below
// `target` as converged (active[i] = 0). The per-pixel error is the 5x5 average of (A - B)^2 / 4
// (one degree of freedom per pixel is too noisy alone); the relative error divides by
// max(L, darkFraction x mean L), so black and near-black pixels need an absolute error instead of
// an impossible relative one. Only pixels with at least minSamples are judged. Returns the number
// of pixels still active.
size_t markConverged(const FilmMoments& m, int width, int height, double target, uint32_t minSamples,
                     double darkFraction, std::vector<uint8_t>& active);

// The adaptive stopping rule of one render, as markConverged applies it.
struct AdaptiveRule {
  double target = 0;
  uint32_t minSamples = 0;
  double darkFraction = 0;
};

// How many more samples the active pixels will take before they converge, from each pixel's
// estimated error and its decay as 1/sqrt(n): a pixel at relative error e after n samples needs
// about n (e / target)^2, at least minSamples, and stops at the first pass end (passEnds: the
// cumulative sample counts at which pixels are judged, ascending, the last being spp) at or after
// that. A pixel with fewer than 2 samples is assumed to take them all.
int64_t forecastRemainingSamples(const FilmMoments& m, int width, int height, const AdaptiveRule& rule,
                                 const std::vector<uint8_t>& active, const std::vector<uint32_t>& passEnds);

}  // namespace specula
