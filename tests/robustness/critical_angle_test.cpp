// Case 5: rays at, just below and just above the critical angle (glass, ior 1.5, from inside:
// eta = 1 / 1.5, theta_c = asin(1 / 1.5) = 41.81 deg, cos theta_c = sqrt(5) / 3).
//
// Correct answers:
//  * F(cos_i) is the exact dielectric Fresnel term of the float input cos_i (the long-double
//    reference evaluates the same float value, so there is no input error): within 2e-7 for every
//    cos_i, including the last float on either side of cos theta_c. That is a few roundings of F:
//    the engine evaluates sin^2(theta_t) and cos_t in double (core/shading/fresnel.h); in float the
//    cancellation in 1 - sin^2 left ~1.4e-3 near theta_c (printed below for comparison).
//  * Past theta_c (cos_i < cos theta_c): F = 1 exactly, refractDirection reports total internal
//    reflection. Before it: refractDirection gives a finite unit direction obeying Snell's law, on
//    the far side of the surface, tangent in the limit. The two agree on where TIR starts.
//  * F is continuous and monotone through theta_c (F -> 1 like 1 - c sqrt(cos_i - cos theta_c)).
//  * Rendered: a camera inside a glass half-space looks up at its surface across theta_c; reflected
//    rays end on an unlit black floor, refracted rays see the background B, so
//    L = B (1 - F(cos_i)) per pixel (within 1e-6 B), 0 past theta_c, and never NaN.
//  * Extreme relative indices (eta = 0 after 1 / ior underflows, 1e-30, 1e30, FLT_MAX, a
//    subnormal) give F in [0, 1] and a finite direction or TIR, never NaN.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>

#include "core/shading/fresnel.h"
#include "support/robustness_scenes.h"

namespace specula {
namespace {

using test::LD;

constexpr float kEta = 1.0f / 1.5f;

// The previous float evaluation, kept only to report what the double evaluation gained.
float fresnelFloat(float cosI, float eta) {
  cosI = std::clamp(cosI, 0.0f, 1.0f);
  const float sin2T = (1.0f - cosI * cosI) / (eta * eta);
  if (sin2T >= 1.0f) return 1.0f;
  const float cosT = safeSqrt(1.0f - sin2T);
  const float rPar = (eta * cosI - cosT) / (eta * cosI + cosT);
  const float rPerp = (cosI - eta * cosT) / (cosI + eta * cosT);
  return 0.5f * (rPar * rPar + rPerp * rPerp);
}

// cos theta_c as the engine sees it: the smallest float cos_i with sin^2(theta_t) < 1 in double.
float criticalCos(float eta) {
  float c = float(std::sqrt(1.0 - double(eta) * eta));
  while (fresnelDielectric(c, eta) < 1.0f) c = std::nextafter(c, 0.0f);
  while (fresnelDielectric(c, eta) == 1.0f) c = std::nextafter(c, 2.0f);
  return c;
}

TEST(CriticalAngleTest, FresnelIsExactAndContinuousThroughTheCriticalAngle) {
  const float eta = kEta;
  const float cc = criticalCos(eta);
  EXPECT_NEAR(cc, std::sqrt(5.0) / 3, 1e-7);
  // Float inputs from 1e6 ulps below to 1e6 ulps above, densest at the critical angle.
  // Every float within 64 ulps of cos theta_c, then steps of 256 ulps out to ~1e6 ulps (6e-2).
  std::vector<float> cosines;
  uint32_t bits;
  std::memcpy(&bits, &cc, sizeof bits);
  for (int k = -4096; k <= 4096; ++k) {
    const int steps = std::abs(k) < 64 ? std::abs(k) : (std::abs(k) - 63) * 256;
    const uint32_t b = k < 0 ? bits - uint32_t(steps) : bits + uint32_t(steps);  // positive floats: ordered
    float c;
    std::memcpy(&c, &b, sizeof c);
    cosines.push_back(c);
  }
  std::sort(cosines.begin(), cosines.end());
  double worst = 0, worstFloat = 0;
  float prev = 1.0f;
  for (float c : cosines) {
    const float f = fresnelDielectric(c, eta);
    const LD ref = test::fresnelL(LD(c), LD(eta));
    ASSERT_TRUE(std::isfinite(f)) << c;
    ASSERT_GE(f, 0.0f);
    ASSERT_LE(f, 1.0f);
    worst = std::max(worst, double(std::fabs(f - ref)));
    worstFloat = std::max(worstFloat, double(std::fabs(fresnelFloat(c, eta) - ref)));
    EXPECT_NEAR(f, double(ref), 2e-7) << "cos " << c;
    EXPECT_LE(f, prev + 1e-7f) << "not monotone at cos " << c;  // F falls as cos_i grows
    prev = f;
    Vec3 wt;
    const Vec3 n(0, 0, 1), wi(std::sqrt(std::max(0.0f, 1 - c * c)), 0, c);
    const bool refracted = refractDirection(wi, n, eta, wt);
    if (c < cc) {
      EXPECT_EQ(f, 1.0f) << "past the critical angle, cos " << c;
      EXPECT_FALSE(refracted) << "cos " << c;
    } else {
      ASSERT_TRUE(refracted) << "cos " << c;
      EXPECT_LT(f, 1.0f);
      ASSERT_TRUE(isFinite(wt));
      EXPECT_NEAR(length(wt), 1.0, 2e-6);
      EXPECT_LE(wt.z, 0.0f);                              // the far side (tangent at the limit)
      EXPECT_NEAR(wt.x * eta, -wi.x, 2e-6) << "Snell";   // sin_t eta = sin_i, across the normal
    }
  }
  // The last float before theta_c already reflects almost everything; the next one reflects all.
  EXPECT_GT(fresnelDielectric(cc, eta), 0.99f);
  EXPECT_EQ(fresnelDielectric(std::nextafter(cc, 0.0f), eta), 1.0f);
  std::printf("critical angle sweep: %zu cosines, worst |F - F_ref| %.2e (float evaluation: %.2e)\n", cosines.size(),
              worst, worstFloat);
}

TEST(CriticalAngleTest, ExtremeRelativeIndicesNeverGiveNaN) {
  const float etas[] = {0.0f, 1e-30f, 1e-38f, 1e-42f /* subnormal */, 1.0f, 1e30f, FLT_MAX, 1.0f / FLT_MAX};
  for (float eta : etas) {
    for (float c : {0.0f, 1e-30f, 0.5f, std::nextafter(1.0f, 0.0f), 1.0f}) {
      const float f = fresnelDielectric(c, eta);
      EXPECT_TRUE(std::isfinite(f) && f >= 0.0f && f <= 1.0f) << "eta " << eta << " cos " << c << " F " << f;
      Vec3 wt;
      const Vec3 wi(std::sqrt(1 - c * c), 0, c);
      if (refractDirection(wi, Vec3(0, 0, 1), eta, wt)) {
        EXPECT_TRUE(isFinite(wt)) << "eta " << eta << " cos " << c;
      }
    }
  }
}

TEST(CriticalAngleTest, RenderedInterfaceFadesContinuouslyToTotalReflection) {
  // The camera sits in glass (y < 0; the glass plane's normal is +y) and looks up; a black floor
  // at y = -2 catches the reflected rays. Incidence at row y of a tilted camera sweeps through the
  // critical angle; two fovs: 4 degrees (coarse) and 4e-3 degrees (rows 1e-6 rad apart).
  constexpr float kB = 0.8f;
  const double thetaC = std::asin(1.0 / 1.5);
  for (double fov : {4.0, 4e-3}) {
    SCOPED_TRACE("fov " + std::to_string(fov));
    SceneDesc d = test::baseScene(8, 64);
    d.background = Color(kB);
    d.render.maxDepth = 2;
    d.render.minWeight = 0.0f;
    d.camera.position = {0, -1, 0};
    d.camera.lookAt = d.camera.position + Vec3(float(std::sin(thetaC)), float(std::cos(thetaC)), 0);
    d.camera.up = {0, 0, 1};
    d.camera.fovDeg = float(fov);
    test::addPlane(d, {0, 0, 0}, {0, 1, 0}, test::addMaterial(d, test::glassMaterial(1.5f)));
    test::addPlane(d, {0, -2, 0}, {0, 1, 0}, test::addMaterial(d, test::diffuse(0.0f)));
    const PreparedScene prepared(d);
    const FloatImage img = test::renderScene(d);
    ASSERT_EQ(test::countNonFinite(img), 0);
    int below = 0, above = 0;
    double worst = 0;
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 8; ++x) {
        const Ray r = prepared.camera().generate(x + 0.5f, y + 0.5f);
        const float cosI = r.d.y;  // n = -y faces the camera; cos_i = n . wo = d.y exactly
        // eta as the integrator has it: the float 1.0f / 1.5f (its rounding moves theta_c by 2e-8,
        // which is visible this close to it).
        const LD expected = kB * (1 - test::fresnelL(LD(cosI), LD(kEta)));
        const float v = img.at(x, y).x;
        worst = std::max(worst, double(std::fabs(v - expected)));
        EXPECT_NEAR(v, double(expected), 1e-6 * kB) << x << "," << y << " cos " << cosI;
        if (fresnelDielectric(cosI, 1.0f / 1.5f) == 1.0f) {
          ++above;
          EXPECT_EQ(v, 0.0f);
        } else {
          ++below;
        }
      }
    std::printf("rendered interface fov %g: %d pixels before, %d past the critical angle, worst error %.2e\n", fov,
                below, above, worst);
    EXPECT_GT(below, 8);
    EXPECT_GT(above, 8);
  }
}

}  // namespace
}  // namespace specula
