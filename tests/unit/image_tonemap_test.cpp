// sRGB transfer functions and the display transform (exposure, tone curve, 8-bit encoding).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/image/tonemap.h"

using namespace specula;

namespace {
// Reference formulas in double precision.
double refToSrgb(double v) {
  v = std::clamp(v, 0.0, 1.0);
  return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
}
double refToLinear(double v) { return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4); }
}  // namespace

TEST(SrgbTest, KnownValues) {
  EXPECT_NEAR(linearToSrgb(0.5f), 0.735357f, 2e-6f);
  EXPECT_NEAR(srgbToLinear(0.5f), 0.214041f, 2e-6f);
  EXPECT_FLOAT_EQ(linearToSrgb(0.0f), 0.0f);
  EXPECT_FLOAT_EQ(linearToSrgb(1.0f), 1.0f);
  EXPECT_FLOAT_EQ(srgbToLinear(0.0f), 0.0f);
  EXPECT_NEAR(srgbToLinear(1.0f), 1.0f, 1e-6f);
  EXPECT_NEAR(linearToSrgb(0.18f), 0.461356f, 2e-6f);
  EXPECT_NEAR(srgbToLinear(0.735357f), 0.5f, 2e-6f);
}

TEST(SrgbTest, LinearSegment) {
  // Below the knee both directions are the linear 12.92 segment.
  EXPECT_FLOAT_EQ(linearToSrgb(0.001f), 0.01292f);
  EXPECT_FLOAT_EQ(linearToSrgb(0.0031308f), 0.0031308f * 12.92f);
  EXPECT_FLOAT_EQ(srgbToLinear(0.02f), 0.02f / 12.92f);
  EXPECT_FLOAT_EQ(srgbToLinear(0.04045f), 0.04045f / 12.92f);
  // Continuity at the knees (the piecewise definition is continuous to ~1e-7).
  EXPECT_NEAR(linearToSrgb(0.00313081f), 0.0031308f * 12.92f, 1e-6f);
  EXPECT_NEAR(srgbToLinear(0.0404501f), 0.04045f / 12.92f, 1e-6f);
}

TEST(SrgbTest, MatchesReferenceAndRoundTrips) {
  for (int i = 0; i <= 1000; ++i) {
    const float v = float(i) / 1000.0f;
    EXPECT_NEAR(linearToSrgb(v), refToSrgb(v), 1e-6) << v;
    EXPECT_NEAR(srgbToLinear(v), refToLinear(v), 1e-6) << v;
    EXPECT_NEAR(srgbToLinear(linearToSrgb(v)), v, 2e-6f) << v;
    EXPECT_NEAR(linearToSrgb(srgbToLinear(v)), v, 2e-6f) << v;
  }
}

TEST(SrgbTest, LinearToSrgbClampsInput) {
  EXPECT_FLOAT_EQ(linearToSrgb(-0.5f), 0.0f);
  EXPECT_FLOAT_EQ(linearToSrgb(3.0f), 1.0f);
  EXPECT_FLOAT_EQ(linearToSrgb(std::numeric_limits<float>::infinity()), 1.0f);
  EXPECT_FLOAT_EQ(linearToSrgb(std::numeric_limits<float>::quiet_NaN()), 0.0f);
}

TEST(SrgbTest, Monotone) {
  float prev = -1.0f;
  for (int i = 0; i <= 100000; ++i) {
    const float s = linearToSrgb(float(i) / 100000.0f);
    ASSERT_GE(s, prev);
    prev = s;
  }
}

TEST(TonemapTest, ClampCurve) {
  EXPECT_FLOAT_EQ(tonemapValue(0.25f, 1.0f, Tonemap::Clamp), 0.25f);
  EXPECT_FLOAT_EQ(tonemapValue(0.25f, 2.0f, Tonemap::Clamp), 0.5f);
  EXPECT_FLOAT_EQ(tonemapValue(0.75f, 2.0f, Tonemap::Clamp), 1.0f);
  EXPECT_FLOAT_EQ(tonemapValue(5.0f, 1.0f, Tonemap::Clamp), 1.0f);
  EXPECT_FLOAT_EQ(tonemapValue(-1.0f, 1.0f, Tonemap::Clamp), 0.0f);
  EXPECT_FLOAT_EQ(tonemapValue(std::numeric_limits<float>::infinity(), 1.0f, Tonemap::Clamp), 1.0f);
}

TEST(TonemapTest, ExposureCurve) {
  EXPECT_FLOAT_EQ(tonemapValue(0.0f, 1.0f, Tonemap::Exposure), 0.0f);
  EXPECT_NEAR(tonemapValue(0.5f, 1.0f, Tonemap::Exposure), 1.0 - std::exp(-1.0), 1e-6);
  EXPECT_NEAR(tonemapValue(0.5f, 2.0f, Tonemap::Exposure), 1.0 - std::exp(-2.0), 1e-6);
  EXPECT_NEAR(tonemapValue(1.0f, 1.0f, Tonemap::Exposure), 0.864665, 1e-6);
  EXPECT_NEAR(tonemapValue(0.1f, 3.0f, Tonemap::Exposure), 1.0 - std::exp(-0.6), 1e-6);
  EXPECT_NEAR(tonemapValue(20.0f, 1.0f, Tonemap::Exposure), 1.0f, 1e-6);
  EXPECT_FLOAT_EQ(tonemapValue(-2.0f, 1.0f, Tonemap::Exposure), 0.0f);
  EXPECT_FLOAT_EQ(tonemapValue(std::numeric_limits<float>::infinity(), 1.0f, Tonemap::Exposure), 1.0f);
  // Strictly below 1 for moderate radiance: the curve never clips.
  EXPECT_LT(tonemapValue(4.0f, 1.0f, Tonemap::Exposure), 1.0f);
}

TEST(TonemapTest, NanMapsToZero) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(tonemapValue(nan, 1.0f, Tonemap::Clamp), 0.0f);
  EXPECT_EQ(tonemapValue(nan, 1.0f, Tonemap::Exposure), 0.0f);
  EXPECT_EQ(toSrgb8(nan, 1.0f, Tonemap::Clamp), 0);
  EXPECT_EQ(toSrgb8(nan, 1.0f, Tonemap::Exposure), 0);
  // inf * 0 exposure is NaN, too.
  EXPECT_EQ(toSrgb8(std::numeric_limits<float>::infinity(), 0.0f, Tonemap::Clamp), 0);
}

TEST(TonemapTest, ToSrgb8KnownValues) {
  EXPECT_EQ(toSrgb8(0.0f, 1.0f, Tonemap::Clamp), 0);
  EXPECT_EQ(toSrgb8(1.0f, 1.0f, Tonemap::Clamp), 255);
  EXPECT_EQ(toSrgb8(7.0f, 1.0f, Tonemap::Clamp), 255);
  EXPECT_EQ(toSrgb8(-7.0f, 1.0f, Tonemap::Clamp), 0);
  EXPECT_EQ(toSrgb8(0.5f, 1.0f, Tonemap::Clamp), 188);           // 0.735357 * 255 = 187.52
  EXPECT_EQ(toSrgb8(0.25f, 2.0f, Tonemap::Clamp), 188);          // exposure applied first
  EXPECT_EQ(toSrgb8(srgbToLinear(0.6f), 1.0f, Tonemap::Clamp), 153);  // 0.6 * 255 = 153
  EXPECT_EQ(toSrgb8(0.18f, 1.0f, Tonemap::Clamp), 118);          // 0.461356 * 255 = 117.65
  EXPECT_EQ(toSrgb8(0.001f, 1.0f, Tonemap::Clamp), 3);           // 0.01292 * 255 = 3.29
  // Exposure curve: 1 - exp(-1) = 0.632121 -> sRGB 0.816470 -> 208.20
  EXPECT_EQ(toSrgb8(0.5f, 1.0f, Tonemap::Exposure), 208);
}

TEST(TonemapTest, ToSrgb8MatchesFormula) {
  for (int i = -100; i <= 2100; ++i) {
    const float r = float(i) / 1000.0f;
    for (Tonemap curve : {Tonemap::Clamp, Tonemap::Exposure}) {
      for (float exposure : {0.5f, 1.0f, 3.0f}) {
        const float t = tonemapValue(r, exposure, curve);
        const long expected = std::lround(double(linearToSrgb(t)) * 255.0);
        // Float vs double rounding can only differ exactly at a .5 boundary.
        EXPECT_NEAR(int(toSrgb8(r, exposure, curve)), expected, 1);
        EXPECT_EQ(toSrgb8(r, exposure, curve), uint8_t(std::lround(linearToSrgb(t) * 255.0f)));
      }
    }
  }
}
