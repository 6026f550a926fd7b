// The adaptive forecast against counts worked out by hand: a pixel whose relative error is e
// after n samples needs n (e / target)^2, rounded up to the next pass end it is judged at.
#include <gtest/gtest.h>

#include "core/render/error_estimate.h"

namespace specula {
namespace {

// A uniform w x h film: every pixel has mean luminance 1, `n` samples and the even/odd half
// difference h, so the windowed error estimate is sqrt(h^2 / 4) = h / 2 everywhere.
FilmMoments uniform(int w, int h, uint32_t n, float halfDiff) {
  const size_t count = size_t(w) * h;
  return {std::vector<float>(count, 1.0f), std::vector<float>(count, halfDiff), std::vector<uint32_t>(count, n)};
}

const std::vector<uint32_t> kPassEnds = {16, 32, 48, 64};  // judged at 16, 32, ... (spp 64)

TEST(AdaptiveForecastTest, EachPixelNeedsNTimesTheErrorRatioSquared) {
  // e = 0.1 after 4 samples, target 0.05: 4 x 4 = 16 samples, 12 more per pixel.
  const FilmMoments m = uniform(8, 4, 4, 0.2f);
  std::vector<uint8_t> active(32, 1);
  EXPECT_EQ(forecastRemainingSamples(m, 8, 4, {0.05, 16}, active, kPassEnds), 32 * 12);
  // Target 0.04: 4 x 6.25 = 25 samples, judged at 32: 28 more per pixel.
  EXPECT_EQ(forecastRemainingSamples(m, 8, 4, {0.04, 16}, active, kPassEnds), 32 * 28);
  // Converged pixels take nothing more.
  active[0] = active[5] = 0;
  EXPECT_EQ(forecastRemainingSamples(m, 8, 4, {0.04, 16}, active, kPassEnds), 30 * 28);
}

TEST(AdaptiveForecastTest, BoundedByTheFloorAndBySpp) {
  std::vector<uint8_t> active(16, 1);
  // Already below the target after 2 samples: still the floor of 16.
  EXPECT_EQ(forecastRemainingSamples(uniform(4, 4, 2, 0.01f), 4, 4, {0.05, 16}, active, kPassEnds), 16 * 14);
  // Far above it: spp (64) at most.
  EXPECT_EQ(forecastRemainingSamples(uniform(4, 4, 8, 1.0f), 4, 4, {0.01, 16}, active, kPassEnds), 16 * 56);
  // One sample: the error is unknown, the pixel is assumed to take them all.
  EXPECT_EQ(forecastRemainingSamples(uniform(4, 4, 1, 0.0f), 4, 4, {0.05, 16}, active, kPassEnds), 16 * 63);
}

// Below trustedSamples (T) a pixel stops only under target x n / T (the closed-form estimators'
// floor of 2, core/render/renderer.cpp), and the forecast follows the same bar.
TEST(AdaptiveForecastTest, FewSamplesMustBeatATighterBar) {
  const AdaptiveRule trusting{0.05, 2}, wary{0.05, 2, 8};
  auto activeAfter = [](const FilmMoments& m, const AdaptiveRule& rule) {
    std::vector<uint8_t> active(16, 1);
    return markConverged(m, 4, 4, rule, active);
  };
  // e = 0.02 after 2 samples: below 0.05, above its bar 0.05 x 2 / 8 = 0.0125.
  EXPECT_EQ(activeAfter(uniform(4, 4, 2, 0.04f), trusting), 0u);
  EXPECT_EQ(activeAfter(uniform(4, 4, 2, 0.04f), wary), 16u);
  EXPECT_EQ(activeAfter(uniform(4, 4, 2, 0.02f), wary), 0u);   // e = 0.01: below the bar
  EXPECT_EQ(activeAfter(uniform(4, 4, 4, 0.06f), wary), 16u);  // e = 0.03 > 0.05 x 4 / 8
  EXPECT_EQ(activeAfter(uniform(4, 4, 8, 0.08f), wary), 0u);   // e = 0.04 at 8: the plain target
  const std::vector<uint32_t> ends = {2, 4, 8, 16, 32, 64};
  std::vector<uint8_t> active(16, 1);
  // e = 0.02 at 2: (2 x 0.16 x 64)^(1/3) = 2.74, judged at 4 (there e = 0.014 < 0.025): 2 more.
  EXPECT_EQ(forecastRemainingSamples(uniform(4, 4, 2, 0.04f), 4, 4, wary, active, ends), 16 * 2);
  EXPECT_EQ(forecastRemainingSamples(uniform(4, 4, 2, 0.04f), 4, 4, trusting, active, ends), 0);
  // e = 0.1 at 2: n (e / target)^2 = 8 = T, where both bars meet: 6 more.
  EXPECT_EQ(forecastRemainingSamples(uniform(4, 4, 2, 0.2f), 4, 4, wary, active, ends), 16 * 6);
}

}  // namespace
}  // namespace specula
