// Sampler properties: CMJ is a stratified permutation, values are deterministic in
// (seed, pixel, sample, dimension), and estimates of a known integral converge faster when stratified.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "core/render/sobol.h"
#include "core/render/stratify.h"
#include "core/render/sampler.h"

namespace specula {
namespace {

TEST(SamplerTest, JitteredPointsFillDistinctCells) {
  for (uint32_t n : {4u, 16u, 30u, 64u, 100u}) {
    const uint32_t m = uint32_t(std::ceil(std::sqrt(double(n)))), rows = (n + m - 1) / m;
    std::set<uint32_t> cells;
    for (uint32_t s = 0; s < n; ++s) {
      const Vec2 p = jitteredSample(s, n, 99u);
      ASSERT_GE(p.x, 0.0f);
      ASSERT_LT(p.x, 1.0f);
      ASSERT_GE(p.y, 0.0f);
      ASSERT_LT(p.y, 1.0f);
      cells.insert(uint32_t(p.x * m) + m * uint32_t(p.y * rows));
    }
    EXPECT_EQ(cells.size(), n) << "one point per cell, n=" << n;
  }
}

// The straightforward form of jitteredSample (before the per-N grid was cached): the fast path
// must give the same points bit for bit, so images do not change with the optimisation.
Vec2 referenceJitteredSample(uint32_t s, uint32_t N, uint32_t p) {
  const uint32_t m = std::max(1u, uint32_t(std::ceil(std::sqrt(double(N)))));
  const uint32_t n = (N + m - 1) / m;
  const uint64_t cells = uint64_t(m) * n;
  static constexpr uint64_t kPrimes[4] = {2654435761ULL, 2246822519ULL, 3266489917ULL, 668265263ULL};
  uint64_t a = kPrimes[p & 3u];
  if (cells % a == 0) a = kPrimes[(p + 1) & 3u];
  const uint64_t b = (uint64_t(p) * 0x9e3779b97f4a7c15ULL >> 32) % cells;
  const uint64_t cell = (a % cells * s + b) % cells;
  const float x = (float(cell % m) + hashToUnit(s, p * 0x967a889bu)) / float(m);
  const float y = (float(cell / m) + hashToUnit(s, p * 0x368cc8b7u)) / float(n);
  return {std::min(x, 0x1.fffffep-1f), std::min(y, 0x1.fffffep-1f)};
}

TEST(SamplerTest, CachedJitterGridMatchesTheDirectFormula) {
  uint64_t checked = 0;
  for (uint32_t N : {1u, 2u, 3u, 7u, 16u, 17u, 255u, 256u, 1000u, 65536u, 65537u, 70000u, 1u << 20, 4000000000u}) {
    for (uint32_t p : {0u, 1u, 2u, 3u, 12345u, 0x9e3779b9u, 0xffffffffu}) {
      for (uint32_t k = 0; k < 64; ++k) {
        const uint32_t s = uint32_t((uint64_t(k) * 2654435761ULL) % N);
        const Vec2 a = jitteredSample(s, N, p), r = referenceJitteredSample(s, N, p);
        ASSERT_EQ(a.x, r.x) << "N=" << N << " p=" << p << " s=" << s;
        ASSERT_EQ(a.y, r.y) << "N=" << N << " p=" << p << " s=" << s;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 6000u);
}

TEST(SamplerTest, SobolFirstDimensionsAreTheKnownSequence) {
  // Unscrambled: dimension 0 is van der Corput, dimension 1 the classic second Sobol' dimension.
  const double d0[] = {0, 0.5, 0.25, 0.75, 0.125, 0.625, 0.375, 0.875};
  const double d1[] = {0, 0.5, 0.75, 0.25, 0.625, 0.125, 0.375, 0.875};  // m = 1, 3, 5, ...
  for (uint32_t i = 0; i < 8; ++i) {
    EXPECT_DOUBLE_EQ(sobolDim0(i) / 4294967296.0, d0[i]);
    EXPECT_DOUBLE_EQ(sobolDim1(i) / 4294967296.0, d1[i]);
  }
}

TEST(SamplerTest, SobolSecondDimensionIsItsGeneratorMatrixOnEveryBit) {
  // The definition bit by bit: column b of the matrix is v_b, v_0 = 2^31, v_(b+1) = v_b ^ (v_b >> 1),
  // and dimension 1 of index i is the XOR of the columns of i's set bits.
  auto reference = [](uint32_t i) {
    uint32_t r = 0, v = 1u << 31;
    for (int b = 0; b < 32; ++b, v ^= v >> 1)
      if (i & (1u << b)) r ^= v;
    return r;
  };
  for (int b = 0; b < 32; ++b) EXPECT_EQ(sobolDim1(1u << b), reference(1u << b)) << "bit " << b;
  std::mt19937 rng(9);
  for (int n = 0; n < 100000; ++n) {
    const uint32_t i = uint32_t(rng());
    ASSERT_EQ(sobolDim1(i), reference(i)) << i;
  }
  EXPECT_EQ(sobolDim1(0xffffffffu), reference(0xffffffffu));
}

TEST(SamplerTest, DeterministicAndDistinctAcrossPixels) {
  const PixelSampler a(SamplerType::Stratified, 3, 10, 2, 16), b(SamplerType::Stratified, 3, 10, 2, 16);
  const PixelSampler c(SamplerType::Stratified, 3, 11, 2, 16), d(SamplerType::Stratified, 4, 10, 2, 16);
  EXPECT_EQ(a.pixel2D().x, b.pixel2D().x);
  EXPECT_EQ(a.get2D(5, 1, 4).y, b.get2D(5, 1, 4).y);
  EXPECT_NE(a.pixel2D().x, c.pixel2D().x);
  EXPECT_NE(a.pixel2D().x, d.pixel2D().x);
}

// RMS error over many pixels of the estimate of the integral of f over [0,1]^2.
double rmsError(SamplerType type, uint32_t spp, double (*f)(Vec2), double truth) {
  double se = 0;
  const int trials = 400;
  for (int p = 0; p < trials; ++p) {
    double est = 0;
    for (uint32_t s = 0; s < spp; ++s) est += f(PixelSampler(type, 1, uint32_t(p), s, spp).pixel2D());
    est /= spp;
    se += (est - truth) * (est - truth);
  }
  return std::sqrt(se / trials);
}

double smooth(Vec2 u) { return u.x * u.y; }                   // integral 1/4
double disk(Vec2 u) { return (u.x * u.x + u.y * u.y) < 1.0 ? 1.0 : 0.0; }  // integral pi/4

TEST(SamplerTest, ConvergenceRatesOnKnownIntegrals) {
  // Random: N^-1/2. Stratified: about N^-1 (smooth) and N^-3/4 (an edge) or better.
  const double r16 = rmsError(SamplerType::Random, 16, smooth, 0.25), r256 = rmsError(SamplerType::Random, 256, smooth, 0.25);
  EXPECT_NEAR(std::log2(r16 / r256) / 4.0, 0.5, 0.15);  // slope in log2 N (16x more samples)
  const double s16 = rmsError(SamplerType::Stratified, 16, smooth, 0.25), s256 = rmsError(SamplerType::Stratified, 256, smooth, 0.25);
  EXPECT_GT(std::log2(s16 / s256) / 4.0, 0.85);
  const double e16 = rmsError(SamplerType::Stratified, 16, disk, M_PI / 4), e256 = rmsError(SamplerType::Stratified, 256, disk, M_PI / 4);
  EXPECT_GT(std::log2(e16 / e256) / 4.0, 0.65);
  EXPECT_LT(s256, r256 / 5);
  // Scrambled Sobol': at least as good as stratified on both.
  const double q16 = rmsError(SamplerType::Sobol, 16, smooth, 0.25), q256 = rmsError(SamplerType::Sobol, 256, smooth, 0.25);
  EXPECT_GT(std::log2(q16 / q256) / 4.0, 0.85);
  const double k16 = rmsError(SamplerType::Sobol, 16, disk, M_PI / 4), k256 = rmsError(SamplerType::Sobol, 256, disk, M_PI / 4);
  EXPECT_GT(std::log2(k16 / k256) / 4.0, 0.65);
  RecordProperty("slopes", std::to_string(std::log2(r16 / r256) / 4) + " " + std::to_string(std::log2(s16 / s256) / 4) +
                               " " + std::to_string(std::log2(q16 / q256) / 4));
}

TEST(SamplerTest, SobolPrefixesArePowerOfTwoNets) {
  // Every 2^k prefix of a scrambled pattern is a (0, k, 2)-net: one point in each elementary
  // interval of area 2^-k (checked for all shapes 2^a x 2^b with a + b = k).
  for (uint32_t seed : {1u, 77u, 123456u}) {
    for (uint32_t k : {2u, 4u, 6u}) {
      const uint32_t n = 1u << k;
      for (uint32_t a = 0; a <= k; ++a) {
        std::set<uint32_t> cells;
        for (uint32_t i = 0; i < n; ++i) {
          const Vec2 p = sobolSample(i, seed);
          cells.insert(uint32_t(p.x * (1u << a)) * (1u << (k - a)) + uint32_t(p.y * (1u << (k - a))));
        }
        EXPECT_EQ(cells.size(), n) << "seed " << seed << " k " << k << " a " << a;
      }
    }
  }
}

}  // namespace
}  // namespace specula
