// Fresnel and refraction against the check values of docs/numerics.md, "Refraction and Fresnel".
#include <gtest/gtest.h>

#include <cmath>

#include "core/shading/fresnel.h"

namespace specula {
namespace {

float cosDeg(float deg) { return std::cos(deg * kPi / 180.0f); }

TEST(FresnelTest, KnownValuesForGlass) {
  EXPECT_NEAR(fresnelDielectric(1.0f, 1.5f), 0.04f, 1e-6);
  EXPECT_NEAR(fresnelDielectric(cosDeg(45), 1.5f), 0.05024f, 2e-5);
}

TEST(FresnelTest, BrewsterAngleHasNoParallelReflection) {
  // At Brewster's angle only the perpendicular part reflects: F = r_perp^2 / 2.
  const float thetaB = std::atan(1.5f);
  const float ci = std::cos(thetaB), st = std::sin(thetaB) / 1.5f, ct = std::sqrt(1 - st * st);
  const float rPerp = (ci - 1.5f * ct) / (ci + 1.5f * ct);
  EXPECT_NEAR(fresnelDielectric(ci, 1.5f), 0.5f * rPerp * rPerp, 1e-6);
  EXPECT_NEAR(thetaB * 180 / kPi, 56.31f, 0.01f);
}

TEST(FresnelTest, TotalInternalReflectionPastCriticalAngleAndContinuity) {
  const float eta = 1.0f / 1.5f;  // from inside glass
  const float critical = std::asin(1.0f / 1.5f) * 180 / kPi;
  EXPECT_NEAR(critical, 41.81f, 0.01f);
  EXPECT_EQ(fresnelDielectric(cosDeg(critical + 0.01f), eta), 1.0f);
  EXPECT_GT(fresnelDielectric(cosDeg(critical - 0.01f), eta), 0.85f);  // steep but continuous
  float prev = 0;
  for (float a = 0; a < 90; a += 0.05f) {  // monotone, finite, in [0,1]
    const float f = fresnelDielectric(cosDeg(a), eta);
    ASSERT_TRUE(std::isfinite(f));
    ASSERT_GE(f, prev - 1e-6f);
    ASSERT_LE(f, 1.0f);
    prev = f;
  }
}

TEST(FresnelTest, RefractionObeysSnellsLaw) {
  const Vec3 n(0, 0, 1);
  for (float a = 0; a < 89; a += 7) {
    const float r = a * kPi / 180;
    const Vec3 wi(std::sin(r), 0, std::cos(r));
    Vec3 wt;
    ASSERT_TRUE(refractDirection(wi, n, 1.5f, wt));
    EXPECT_NEAR(length(wt), 1.0f, 1e-5);
    EXPECT_LT(wt.z, 0.0f);
    EXPECT_NEAR(std::sin(r), 1.5f * std::sqrt(wt.x * wt.x + wt.y * wt.y), 1e-5);
    EXPECT_LE(wt.x, 0.0f);  // continues across the normal
  }
  Vec3 wt;
  EXPECT_FALSE(refractDirection(normalize(Vec3(0.9f, 0, 0.1f)), n, 1.0f / 1.5f, wt));
}

}  // namespace
}  // namespace specula
