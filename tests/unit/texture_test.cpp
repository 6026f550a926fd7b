// Checker and bilinear image textures: pattern values, filtering, wrap modes, v orientation.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>

#include "core/shading/texture.h"

using namespace specula;

namespace {

const Color kRed{1, 0, 0}, kBlue{0, 0, 1};

void expectColor(Color got, Color want, float tol = 1e-5f) {
  EXPECT_NEAR(got.x, want.x, tol);
  EXPECT_NEAR(got.y, want.y, tol);
  EXPECT_NEAR(got.z, want.z, tol);
}

// Grey image from rows given top row first.
std::shared_ptr<FloatImage> greyImage(int w, int h, const std::vector<float>& topFirst) {
  auto img = std::make_shared<FloatImage>(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) img->set(x, y, Color(topFirst[size_t(y * w + x)]));
  return img;
}

float grey(const Texture& t, float u, float v) { return t.eval({u, v}).x; }

}  // namespace

TEST(TextureTest, CheckerBasicSquares) {
  const Texture t = Texture::checker({{2, 2}, kRed, kBlue});
  EXPECT_FALSE(t.isImage());
  EXPECT_EQ(t.eval({0.1f, 0.1f}), kRed);   // 0 + 0: even -> colorA
  EXPECT_EQ(t.eval({0.6f, 0.1f}), kBlue);  // 1 + 0: odd
  EXPECT_EQ(t.eval({0.1f, 0.6f}), kBlue);  // 0 + 1
  EXPECT_EQ(t.eval({0.6f, 0.6f}), kRed);   // 1 + 1
  EXPECT_EQ(t.eval({1.2f, 0.1f}), kRed);   // 2 + 0
  EXPECT_EQ(t.eval({0.5f, 0.0f}), kBlue);  // boundary belongs to the upper square: floor(1) = 1
  EXPECT_EQ(t.eval({0.0f, 0.0f}), kRed);
}

TEST(TextureTest, CheckerNegativeUv) {
  const Texture t = Texture::checker({{2, 2}, kRed, kBlue});
  EXPECT_EQ(t.eval({-0.1f, 0.1f}), kBlue);   // floor(-0.2) = -1, + 0 -> odd
  EXPECT_EQ(t.eval({-0.1f, -0.1f}), kRed);   // -1 + -1 = -2 -> even
  EXPECT_EQ(t.eval({-0.6f, 0.1f}), kRed);    // floor(-1.2) = -2 -> even
  EXPECT_EQ(t.eval({-0.6f, -0.1f}), kBlue);  // -2 + -1 = -3 -> odd
  EXPECT_EQ(t.eval({-0.5f, 0.2f}), kBlue);   // floor(-1) = -1
  EXPECT_EQ(t.eval({-3.3f, 2.7f}), kRed);    // floor(-6.6) = -7, floor(5.4) = 5 -> -2 even
  // No mirrored seam at zero: the squares either side of u = 0 differ.
  EXPECT_NE(t.eval({-0.01f, 0.25f}), t.eval({0.01f, 0.25f}));
}

TEST(TextureTest, CheckerAnisotropicScaleAndLargeUv) {
  const Texture t = Texture::checker({{4, 1}, kRed, kBlue});
  EXPECT_EQ(t.eval({0.3f, 0.5f}), kBlue);  // floor(1.2) = 1, floor(0.5) = 0
  EXPECT_EQ(t.eval({0.3f, 1.5f}), kRed);   // 1 + 1
  EXPECT_EQ(t.eval({0.55f, 0.9f}), kRed);  // floor(2.2) = 2
  const Texture big = Texture::checker({{1, 1}, kRed, kBlue});
  EXPECT_EQ(big.eval({1000000.25f, 0.5f}), kRed);
  EXPECT_EQ(big.eval({1000001.25f, 0.5f}), kBlue);
  EXPECT_EQ(big.eval({-1000001.25f, 0.5f}), kRed);  // floor = -1000002: even
  EXPECT_EQ(big.eval({3e9f, 0.5f}), kRed);           // beyond int range, still well defined
  // NaN does not crash and picks one of the two colours.
  const Color c = big.eval({std::numeric_limits<float>::quiet_NaN(), 0.5f});
  EXPECT_TRUE(c == kRed || c == kBlue);
}

TEST(TextureTest, CheckerDefaults) {
  const Texture t = Texture::checker({});
  EXPECT_EQ(t.eval({0.25f, 0.25f}), Color(1.0f));
  EXPECT_EQ(t.eval({1.25f, 0.25f}), Color(0.0f));
}

TEST(TextureTest, BilinearAtTexelCentresAndMidpoints) {
  // Top row: TL = (1,0,0), TR = (0,1,0); bottom row: BL = (0,0,1), BR = (1,1,1).
  auto img = std::make_shared<FloatImage>(2, 2);
  const Color TL{1, 0, 0}, TR{0, 1, 0}, BL{0, 0, 1}, BR{1, 1, 1};
  img->set(0, 0, TL);
  img->set(1, 0, TR);
  img->set(0, 1, BL);
  img->set(1, 1, BR);
  for (bool repeat : {true, false}) {
    const Texture t = Texture::image({img, repeat});
    EXPECT_TRUE(t.isImage());
    // Texel centres at (i + 0.5) / 2; v = 0 is the bottom row.
    expectColor(t.eval({0.25f, 0.25f}), BL);
    expectColor(t.eval({0.75f, 0.25f}), BR);
    expectColor(t.eval({0.25f, 0.75f}), TL);
    expectColor(t.eval({0.75f, 0.75f}), TR);
    // Midpoints.
    expectColor(t.eval({0.5f, 0.25f}), {0.5f, 0.5f, 1.0f});   // (BL + BR) / 2
    expectColor(t.eval({0.5f, 0.75f}), {0.5f, 0.5f, 0.0f});   // (TL + TR) / 2
    expectColor(t.eval({0.25f, 0.5f}), {0.5f, 0.0f, 0.5f});   // (BL + TL) / 2
    expectColor(t.eval({0.5f, 0.5f}), {0.5f, 0.5f, 0.5f});    // mean of all four
  }
}

TEST(TextureTest, BilinearGeneralWeights) {
  // Grey 2x2: top row 2, 4; bottom row 0, 1.
  const Texture t = Texture::image({greyImage(2, 2, {2, 4, 0, 1}), true});
  // u = 0.4 -> x = 0.3 ; v = 0.35 -> y = 0.2 (from the bottom).
  // bottom = 0 * 0.7 + 1 * 0.3 = 0.3 ; top = 2 * 0.7 + 4 * 0.3 = 2.6 ; 0.3 * 0.8 + 2.6 * 0.2 = 0.76
  EXPECT_NEAR(grey(t, 0.4f, 0.35f), 0.76f, 1e-5f);
  // 4x1 ramp 0 1 2 3: u = 0.3 -> x = 0.7 -> 0.7 ; u = 0.6 -> x = 1.9 -> 1.9
  const Texture r = Texture::image({greyImage(4, 1, {0, 1, 2, 3}), false});
  EXPECT_NEAR(grey(r, 0.3f, 0.5f), 0.7f, 1e-5f);
  EXPECT_NEAR(grey(r, 0.6f, 0.5f), 1.9f, 1e-5f);
  EXPECT_NEAR(grey(r, 0.625f, 0.1f), 2.0f, 1e-5f);  // centre of texel 2; 1-row image ignores v
}

TEST(TextureTest, RepeatWraps) {
  const Texture t = Texture::image({greyImage(4, 1, {0, 1, 2, 3}), true});
  EXPECT_NEAR(grey(t, 0.0f, 0.5f), 1.5f, 1e-5f);     // halfway between texel 3 and texel 0
  EXPECT_NEAR(grey(t, 1.0f, 0.5f), 1.5f, 1e-5f);
  EXPECT_NEAR(grey(t, 0.0625f, 0.5f), 0.75f, 1e-5f);  // x = -0.25: 3 * 0.25 + 0 * 0.75
  EXPECT_NEAR(grey(t, -0.125f, 0.5f), 3.0f, 1e-5f);   // = u 0.875, texel 3 centre
  EXPECT_NEAR(grey(t, 1.125f, 0.5f), 0.0f, 1e-5f);    // = u 0.125, texel 0 centre
  EXPECT_NEAR(grey(t, -2.7f, 0.5f), grey(t, 0.3f, 0.5f), 1e-5f);
  EXPECT_NEAR(grey(t, 5.3f, -7.0f), grey(t, 0.3f, 0.5f), 1e-4f);
  // v wraps too: column image, top first 10 20 30 40.
  const Texture c = Texture::image({greyImage(1, 4, {10, 20, 30, 40}), true});
  EXPECT_NEAR(grey(c, 0.5f, 0.0f), 25.0f, 1e-4f);     // between bottom (40) and top (10)
  EXPECT_NEAR(grey(c, 0.5f, -0.125f), 10.0f, 1e-4f);  // = v 0.875: top row
  EXPECT_NEAR(grey(c, 0.5f, 1.125f), 40.0f, 1e-4f);   // = v 0.125: bottom row
}

TEST(TextureTest, ClampClamps) {
  const Texture t = Texture::image({greyImage(4, 1, {0, 1, 2, 3}), false});
  EXPECT_NEAR(grey(t, 0.0f, 0.5f), 0.0f, 1e-6f);
  EXPECT_NEAR(grey(t, 0.1f, 0.5f), 0.0f, 1e-6f);   // x = -0.1: both taps clamp to texel 0
  EXPECT_NEAR(grey(t, 1.0f, 0.5f), 3.0f, 1e-6f);
  EXPECT_NEAR(grey(t, 0.95f, 0.5f), 3.0f, 1e-6f);
  EXPECT_NEAR(grey(t, -5.0f, 0.5f), 0.0f, 1e-6f);
  EXPECT_NEAR(grey(t, 7.0f, 0.5f), 3.0f, 1e-6f);
  const Texture c = Texture::image({greyImage(1, 4, {10, 20, 30, 40}), false});
  EXPECT_NEAR(grey(c, 0.5f, 0.0f), 40.0f, 1e-4f);   // bottom
  EXPECT_NEAR(grey(c, 0.5f, -3.0f), 40.0f, 1e-4f);
  EXPECT_NEAR(grey(c, 0.5f, 1.0f), 10.0f, 1e-4f);   // top
  EXPECT_NEAR(grey(c, 0.5f, 9.0f), 10.0f, 1e-4f);
}

TEST(TextureTest, VZeroIsBottomRow) {
  // Rows top first: 10, 20, 30, 40. v = 0.125 is the centre of the bottom row (image row 3).
  const Texture t = Texture::image({greyImage(1, 4, {10, 20, 30, 40}), true});
  EXPECT_NEAR(grey(t, 0.5f, 0.125f), 40.0f, 1e-4f);
  EXPECT_NEAR(grey(t, 0.5f, 0.375f), 30.0f, 1e-4f);
  EXPECT_NEAR(grey(t, 0.5f, 0.625f), 20.0f, 1e-4f);
  EXPECT_NEAR(grey(t, 0.5f, 0.875f), 10.0f, 1e-4f);
  EXPECT_NEAR(grey(t, 0.5f, 0.5f), 25.0f, 1e-4f);
  EXPECT_NEAR(grey(t, 0.5f, 0.2f), 40.0f * 0.7f + 30.0f * 0.3f, 1e-4f);  // y = 0.3 from the bottom
}

TEST(TextureTest, UZeroIsLeftColumn) {
  const Texture t = Texture::image({greyImage(4, 2, {5, 6, 7, 8, 1, 2, 3, 4}), false});
  EXPECT_NEAR(grey(t, 0.125f, 0.25f), 1.0f, 1e-5f);  // bottom-left
  EXPECT_NEAR(grey(t, 0.875f, 0.25f), 4.0f, 1e-5f);  // bottom-right
  EXPECT_NEAR(grey(t, 0.125f, 0.75f), 5.0f, 1e-5f);  // top-left
  EXPECT_NEAR(grey(t, 0.875f, 0.75f), 8.0f, 1e-5f);  // top-right
}

TEST(TextureTest, SingleTexelAndDegenerateImages) {
  const Texture one = Texture::image({greyImage(1, 1, {0.7f}), true});
  EXPECT_NEAR(grey(one, 0.0f, 0.0f), 0.7f, 1e-6f);
  EXPECT_NEAR(grey(one, -12.3f, 45.6f), 0.7f, 1e-6f);
  EXPECT_EQ(Texture::image({nullptr, true}).eval({0.5f, 0.5f}), Color(0.0f));
  EXPECT_EQ(Texture::image({std::make_shared<FloatImage>(), true}).eval({0.5f, 0.5f}), Color(0.0f));
  // Non-finite uv does not crash or read out of bounds.
  const Texture t = Texture::image({greyImage(4, 1, {0, 1, 2, 3}), true});
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  EXPECT_TRUE(std::isfinite(grey(t, nan, 0.5f)));
  EXPECT_TRUE(std::isfinite(grey(t, inf, -inf)));
  EXPECT_TRUE(std::isfinite(grey(Texture::image({greyImage(4, 1, {0, 1, 2, 3}), false}), -inf, nan)));
}

TEST(TextureTest, RepeatIsSeamlessAcrossTheEdge) {
  auto img = std::make_shared<FloatImage>(8, 8);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) img->set(x, y, Color(float(x * 8 + y)));
  const Texture t = Texture::image({img, true});
  for (float v : {0.1f, 0.5f, 0.93f}) {
    // Approaching u = 1 from below and u = 0 from above gives the same value.
    EXPECT_NEAR(grey(t, 0.99999f, v), grey(t, 0.00001f, v), 0.01f);
    EXPECT_NEAR(grey(t, v, 0.99999f), grey(t, v, 0.00001f), 0.01f);
  }
}
