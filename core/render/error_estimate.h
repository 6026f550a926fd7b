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

// The adaptive stopping rule of one render (Renderer::afterPass; docs/numerics.md, "Adaptive
// sampling"): no pixel is judged before minSamples; then a pixel stops once its estimated standard
// error is below target x the image's mean luminance.
struct AdaptiveRule {
  double target = 0;
  uint32_t minSamples = 0;
  // Below this many samples a pixel stops only under target x count / trustedSamples: an estimate
  // from few samples misses rare events (a light sample occluded one time in twenty) more often.
  uint32_t trustedSamples = 0;
};

// Adaptive sampling decision. A pixel's error is the 5x5 average of (A - B)^2 / 4 (one degree of
// freedom per pixel is too noisy alone), over the image's mean luminance: the same absolute error
// everywhere, which is what lowers the image's relative RMSE fastest, and black pixels need no
// impossible relative error. A pixel is converged when that is below rule.target (with n <
// rule.trustedSamples samples, below rule.target x n / rule.trustedSamples) and it has
// rule.minSamples or more; every pixel next to one that is not (its 3x3 neighbourhood) stays or
// becomes active again, so a penumbra pixel whose first samples all agreed is not left while its
// neighbours still disagree. Updates `active` (1: sample on) and returns how many are active.
size_t markConverged(const FilmMoments& m, int width, int height, const AdaptiveRule& rule,
                     std::vector<uint8_t>& active);
// The pixels' errors as markConverged judges them, each computed when first asked for: one per
// pass serves markConverged and then forecastRemainingSamples (the overloads below) on the same
// moments. Only active pixels are asked for, a few percent of the image late in a render.
class WindowErrors {
 public:
  WindowErrors(const FilmMoments& m, int width, int height);  // m must outlive this
  double at(int x, int y);
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  const FilmMoments& m_;
  int width_, height_;
  double mean_;
  std::vector<double> errors_;  // NaN: not computed yet
};
size_t markConverged(const FilmMoments& m, WindowErrors& errors, const AdaptiveRule& rule,
                     std::vector<uint8_t>& active);

// How many more samples the active pixels will take before they converge, from each pixel's
// estimated error and its decay as 1/sqrt(n): a pixel at error e (relative to the image's mean
// luminance, as markConverged has it) after n samples needs
// about n (e / target)^2 (below trustedSamples, where its bar is tighter, (n (e / target)^2 T^2)^(1/3)
// with T = trustedSamples), at least minSamples, and stops at the first pass end (passEnds: the
// cumulative sample counts at which pixels are judged, ascending, the last being spp) at or after
// that. A pixel with fewer than 2 samples is assumed to take them all.
int64_t forecastRemainingSamples(const FilmMoments& m, int width, int height, const AdaptiveRule& rule,
                                 const std::vector<uint8_t>& active, const std::vector<uint32_t>& passEnds);
int64_t forecastRemainingSamples(const FilmMoments& m, WindowErrors& errors, const AdaptiveRule& rule,
                                 const std::vector<uint8_t>& active, const std::vector<uint32_t>& passEnds);

}  // namespace specula
