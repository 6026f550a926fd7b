// The inlined next-float steps agree with std::nextafter everywhere, and the ray-origin offset
// moves the origin off the surface to the side the ray leaves by.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "core/geometry/ray.h"

namespace specula {
namespace {

TEST(RayOffsetTest, NextFloatMatchesNextafter) {
  const float inf = std::numeric_limits<float>::infinity();
  const float special[] = {0.0f, -0.0f, 1.0f, -1.0f, 1e-45f, -1e-45f, 3.4e38f, -3.4e38f, 1e-40f, inf, -inf};
  for (float v : special) {
    EXPECT_EQ(nextFloatUp(v), std::nextafter(v, inf)) << v;
    EXPECT_EQ(nextFloatDown(v), std::nextafter(v, -inf)) << v;
  }
  std::mt19937 rng(1);
  for (int i = 0; i < 200000; ++i) {
    const uint32_t bits = rng();
    float v;
    std::memcpy(&v, &bits, sizeof v);
    if (std::isnan(v)) continue;
    ASSERT_EQ(nextFloatUp(v), std::nextafter(v, inf)) << v;
    ASSERT_EQ(nextFloatDown(v), std::nextafter(v, -inf)) << v;
  }
}

TEST(RayOffsetTest, OffsetLeavesOnTheSideOfTheDirection) {
  const Vec3 p(1e5f, 2.0f, -3e3f), err(0.01f, 0.0001f, 0.001f), n(0, 1, 0);
  const Vec3 up = offsetRayOrigin(p, err, n, {0.3f, 1, 0});
  const Vec3 down = offsetRayOrigin(p, err, n, {0.3f, -1, 0});
  EXPECT_GT(up.y, p.y + 0.0001f * 0.99f);
  EXPECT_LT(down.y, p.y - 0.0001f * 0.99f);
  EXPECT_EQ(up.x, p.x);  // no offset along directions where the normal has no component
  EXPECT_EQ(up.z, p.z);
}

}  // namespace
}  // namespace specula
