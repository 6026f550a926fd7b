// The generated texture assets of the bundled scenes (tools/make_assets.cpp): present, small,
// decodable, seamless, and normal maps that decode to unit, outward-facing normals.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "core/image/image_io.h"
#include "core/math/vec.h"

using namespace specula;
namespace fs = std::filesystem;

namespace {

std::string asset(const std::string& name) {
  return std::string(SPECULA_SOURCE_DIR) + "/scenes/assets/" + name;
}

Vec3 decodeNormal(Color c) { return c * 2.0f - Vec3(1.0f); }

// Mean absolute difference between column (row) a and b, over all channels.
double columnDiff(const FloatImage& img, int a, int b) {
  double sum = 0;
  for (int y = 0; y < img.height; ++y)
    for (int c = 0; c < 3; ++c) sum += std::fabs(img.at(a, y)[c] - img.at(b, y)[c]);
  return sum / (img.height * 3);
}
double rowDiff(const FloatImage& img, int a, int b) {
  double sum = 0;
  for (int x = 0; x < img.width; ++x)
    for (int c = 0; c < 3; ++c) sum += std::fabs(img.at(x, a)[c] - img.at(x, b)[c]);
  return sum / (img.width * 3);
}

void expectSeamless(const FloatImage& img, const std::string& name) {
  const int w = img.width, h = img.height;
  // The wrap-around step is no larger than a typical step inside the image (plus a little slack).
  double inside = 0;
  for (int x = 1; x < w; ++x) inside = std::max(inside, columnDiff(img, x - 1, x));
  EXPECT_LE(columnDiff(img, w - 1, 0), inside + 1e-6) << name;
  inside = 0;
  for (int y = 1; y < h; ++y) inside = std::max(inside, rowDiff(img, y - 1, y));
  EXPECT_LE(rowDiff(img, h - 1, 0), inside + 1e-6) << name;
}

}  // namespace

TEST(ImageAssetsTest, PresentSmallAndDecodable) {
  for (const char* name : {"bumps_normal.png", "ripple_normal.png", "bricks.png", "grid.png"}) {
    const std::string p = asset(name);
    ASSERT_TRUE(fs::exists(p)) << p << " (regenerate with specula_make_assets scenes/assets)";
    EXPECT_LT(fs::file_size(p), 100u * 1024u) << p;
    const FloatImage img = decodeImageFile(p);
    EXPECT_EQ(img.width, 256) << p;
    EXPECT_EQ(img.height, 256) << p;
    expectSeamless(img, name);
  }
}

TEST(ImageAssetsTest, NormalMapsHoldUnitOutwardNormals) {
  for (const char* name : {"bumps_normal.png", "ripple_normal.png"}) {
    const FloatImage img = decodeImageFile(asset(name));
    for (int y = 0; y < img.height; ++y) {
      for (int x = 0; x < img.width; ++x) {
        const Vec3 n = decodeNormal(img.at(x, y));
        ASSERT_NEAR(length(n), 1.0f, 0.02f) << name << " at " << x << "," << y;
        ASSERT_GT(n.z, 0.3f) << name << " at " << x << "," << y;
      }
    }
    // Corners are flat: (0.5, 0.5, 1) encoded as 128, 128, 255.
    const Vec3 corner = decodeNormal(img.at(0, 0));
    EXPECT_NEAR(corner.x, 0.0f, 0.01f);
    EXPECT_NEAR(corner.y, 0.0f, 0.01f);
  }
}

TEST(ImageAssetsTest, BumpNormalsTiltAwayFromBumpCentres) {
  // Bumps on a 4x4 grid of 64 px cells, centred at pixel 32 + 64 k. Image y grows downwards,
  // v upwards: above a centre (smaller y) the normal tilts towards +v, i.e. green > 0.5.
  const FloatImage img = decodeImageFile(asset("bumps_normal.png"));
  const Vec3 right = decodeNormal(img.at(32 + 12, 32));
  const Vec3 left = decodeNormal(img.at(32 - 12, 32));
  const Vec3 above = decodeNormal(img.at(32, 32 - 12));
  const Vec3 below = decodeNormal(img.at(32, 32 + 12));
  EXPECT_GT(right.x, 0.3f);
  EXPECT_LT(left.x, -0.3f);
  EXPECT_GT(above.y, 0.3f);
  EXPECT_LT(below.y, -0.3f);
  EXPECT_NEAR(right.y, 0.0f, 0.05f);
  EXPECT_NEAR(above.x, 0.0f, 0.05f);
}

TEST(ImageAssetsTest, GridQuadrantColours) {
  // sRGB-encoded; red bottom-left, green bottom-right, blue top-left, yellow top-right.
  const FloatImage img = decodeImageFile(asset("grid.png"));
  const Color bl = img.at(40, 215), br = img.at(215, 215), tl = img.at(40, 40), tr = img.at(215, 40);
  EXPECT_GT(bl.x, bl.y + 0.3f);
  EXPECT_GT(br.y, br.x + 0.3f);
  EXPECT_GT(tl.z, tl.x + 0.3f);
  EXPECT_GT(tr.x, tr.z + 0.3f);
  EXPECT_GT(tr.y, tr.z + 0.3f);
}
