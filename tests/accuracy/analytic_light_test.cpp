// The estimators of area light that use its closed form (render.direct_estimator "control_variate"
// and "ratio", Integrator::direct, core/render/ratio_estimator.h) against closed forms: exact at one
// light sample where the light is unoccluded, and, under an occluder, converging to the light that
// the occluder leaves visible (Lambert's formula over the light minus the occluder's shadow polygon),
// as the plain estimator does; the ratio estimator over a pixel's samples, not per sample.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "support/closed_forms.h"
#include "support/scene_builders.h"

namespace specula {
namespace {

using test::planeHit;
using test::polygonIrradiance;

constexpr float kRho = 0.5f, kL = 4.0f;

// A diffuse floor (y = 0) under a one-sided light emitting downwards, seen from above.
SceneDesc floorUnderLight(int size, AreaLightDesc& light) {
  SceneDesc s = test::baseScene(size, size);
  s.camera.position = {0, 3, 0.001f};
  test::addPlane(s, {0, 0, 0}, {0, 1, 0}, test::addMaterial(s, test::diffuse(kRho)));
  light = test::areaLight({-0.5f, 1.0f, -0.4f}, {1.0f, 0, 0}, {0, 0, 0.8f}, Color(kL));
  light.visible = false;  // keep the camera's view of the floor unobstructed
  s.lights.push_back(light);
  return s;
}

std::vector<Vec3> corners(const AreaLightDesc& a) {
  return {a.corner, a.corner + a.edgeU, a.corner + a.edgeU + a.edgeV, a.corner + a.edgeV};
}

// Worst |rendered - closed form| / closed form over the image of floorUnderLight.
double worstUnoccludedError(const SceneDesc& s, const AreaLightDesc& light) {
  const FloatImage img = test::renderScene(s);
  const Camera cam(s.camera, s.image.width, s.image.height);
  double worst = 0;
  for (int y = 0; y < s.image.height; ++y)
    for (int x = 0; x < s.image.width; ++x) {
      Vec3 p;
      EXPECT_TRUE(planeHit(cam, x, y, p));
      const double expected = kRho / M_PI * polygonIrradiance(corners(light), p, {0, 1, 0}, kL);
      worst = std::max(worst, std::fabs(img.at(x, y).x - expected) / expected);
    }
  return worst;
}

TEST(AnalyticLightTest, UnoccludedLightIsExactAtOneSample) {
  // With nothing in the way every sample's visibility is 1: what the samples add, the control
  // variate takes away again, and the closed form is left (float rounding only). The plain
  // estimator at one area sample is far off, which is what makes this a test of the estimator.
  for (LightSampling how : {LightSampling::SolidAngle, LightSampling::Area}) {
    AreaLightDesc light;
    SceneDesc s = floorUnderLight(24, light);
    s.render.lightSampling = how;
    s.render.directEstimator = DirectEstimator::ControlVariate;
    const double cv = worstUnoccludedError(s, light);
    EXPECT_LT(cv, 2e-5) << "light_sampling " << int(how);
    s.render.directEstimator = DirectEstimator::Ratio;
    const double ratio = worstUnoccludedError(s, light);
    EXPECT_LT(ratio, 2e-5) << "light_sampling " << int(how);
    s.render.directEstimator = DirectEstimator::Sampled;
    const double plain = worstUnoccludedError(s, light);
    if (how == LightSampling::Area) {
      EXPECT_GT(plain, 0.05);
    }
    RecordProperty(how == LightSampling::Area ? "worst_error_area" : "worst_error_solid_angle",
                   std::to_string(cv) + " (ratio " + std::to_string(ratio) + ", plain " + std::to_string(plain) + ")");
  }
}

// An axis-aligned rectangle [x0, x1] x [z0, z1] at height y.
struct FlatRect {
  double x0, x1, z0, z1, y;
};

// The irradiance at floor point p from the light rectangle `light` that an opaque rectangle
// `occluder` (between them, parallel) leaves visible: seen from p, the occluder covers its
// projection onto the light's plane, an axis-aligned rectangle, so the visible light is the light
// minus its overlap with that projection, both in Lambert's closed form.
double visibleIrradiance(const FlatRect& light, const FlatRect& occluder, Vec3 p, double L) {
  auto polygon = [&](double x0, double x1, double z0, double z1) {
    const float y = float(light.y);
    return std::vector<Vec3>{{float(x0), y, float(z0)}, {float(x1), y, float(z0)},
                             {float(x1), y, float(z1)}, {float(x0), y, float(z1)}};
  };
  const double whole = polygonIrradiance(polygon(light.x0, light.x1, light.z0, light.z1), p, {0, 1, 0}, L);
  const double k = (light.y - p.y) / (occluder.y - p.y);  // p + (o - p) k lies in the light's plane
  const double x0 = std::max(light.x0, p.x + (occluder.x0 - p.x) * k);
  const double x1 = std::min(light.x1, p.x + (occluder.x1 - p.x) * k);
  const double z0 = std::max(light.z0, p.z + (occluder.z0 - p.z) * k);
  const double z1 = std::min(light.z1, p.z + (occluder.z1 - p.z) * k);
  if (x0 >= x1 || z0 >= z1) return whole;
  return whole - polygonIrradiance(polygon(x0, x1, z0, z1), p, {0, 1, 0}, L);
}

// Floor y = 0, a 1 x 1 light at y = 2, an opaque strip at y = 0.5 (|x| <= 0.3, long in z); the
// camera at y = 0.45 looks straight down and sees umbra (|x| < 0.23), penumbrae and fully lit floor
// (|x| > 0.57).
constexpr FlatRect kStripLight{-0.5, 0.5, -0.5, 0.5, 2.0}, kStrip{-0.3, 0.3, -3.0, 3.0, 0.5};
constexpr int kStripSize = 32;
SceneDesc stripScene(AreaLightDesc& a) {
  SceneDesc s = test::baseScene(kStripSize, kStripSize);
  s.camera.position = {0, 0.45f, 0.001f};
  s.camera.fovDeg = 120;
  test::addPlane(s, {0, 0, 0}, {0, 1, 0}, test::addMaterial(s, test::diffuse(kRho)));
  // edge_u x edge_v = (1, 0, 0) x (0, 0, 1) points down.
  a = test::areaLight({-0.5f, 2.0f, -0.5f}, {1, 0, 0}, {0, 0, 1}, Color(kL));
  a.visible = false;
  s.lights.push_back(a);
  s.objects.push_back({RectangleDesc{{-0.3f, 0.5f, -3.0f}, {0.6f, 0, 0}, {0, 0, 6.0f}},
                       test::addMaterial(s, test::diffuse(0.5f))});
  return s;
}

TEST(AnalyticLightTest, ShadowOfAnOccluderMatchesTheVisiblePolygon) {
  // One pixel sample at the pixel's centre, many light samples: each pixel is one point's estimate,
  // compared with the closed form there. Every estimator must converge to it.
  const FlatRect light = kStripLight, occluder = kStrip;
  const int size = kStripSize;
  AreaLightDesc a;
  SceneDesc s = stripScene(a);
  s.render.lightSamples = 1024;
  const Camera cam(s.camera, size, size);
  const double lit = kRho / M_PI * polygonIrradiance(corners(a), {0, 0, 0}, {0, 1, 0}, kL);
  for (DirectEstimator e : {DirectEstimator::Sampled, DirectEstimator::ControlVariate, DirectEstimator::Ratio}) {
    s.render.directEstimator = e;
    const FloatImage img = test::renderScene(s);
    double worst = 0;
    int umbra = 0, penumbra = 0, full = 0;
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) {
        Vec3 p;
        ASSERT_TRUE(planeHit(cam, x, y, p));
        const double whole = polygonIrradiance(corners(a), p, {0, 1, 0}, kL);
        const double visible = visibleIrradiance(light, occluder, p, kL);
        const double expected = kRho / M_PI * visible;
        // Against the unoccluded level: the umbra's expected value is 0.
        const double err = std::fabs(img.at(x, y).x - expected) / lit;
        worst = std::max(worst, err);
        EXPECT_LT(err, 0.005) << "estimator " << int(e) << " pixel " << x << "," << y << " got " << img.at(x, y).x
                             << " expected " << expected;
        if (visible <= 0) ++umbra;
        else if (visible >= whole * (1 - 1e-9)) ++full;
        else ++penumbra;
      }
    EXPECT_GT(umbra, 50);
    EXPECT_GT(penumbra, 200);
    EXPECT_GT(full, 50);
    RecordProperty(e == DirectEstimator::Sampled          ? "worst_error_sampled"
                   : e == DirectEstimator::ControlVariate ? "worst_error_control_variate"
                                                          : "worst_error_ratio",
                   std::to_string(worst));
  }
}

TEST(AnalyticLightTest, RatioEstimatorConvergesOverThePixelsSamples) {
  // One light sample per camera sample, 256 camera samples per pixel spread over the pixel: the
  // ratio is only right if it is taken over the pixel's sums. Taken per sample it is the closed form
  // times that one sample's visibility, whose mean weighs the light's points by the sampling density
  // (by area here) instead of by what they contribute: biased in every penumbra pixel however many
  // samples are taken. Expected: the closed form averaged over the pixel's footprint (8 x 8 points).
  AreaLightDesc a;
  SceneDesc s = stripScene(a);
  s.render.spp = 256;
  s.render.lightSampling = LightSampling::Area;
  s.render.directEstimator = DirectEstimator::Ratio;
  const FloatImage img = test::renderScene(s);
  const Camera cam(s.camera, kStripSize, kStripSize);
  const double lit = kRho / M_PI * polygonIrradiance(corners(a), {0, 0, 0}, {0, 1, 0}, kL);
  double sum = 0, sumSq = 0, worstExact = 0;
  int penumbra = 0;
  for (int y = 0; y < kStripSize; ++y)
    for (int x = 0; x < kStripSize; ++x) {
      double expected = 0, whole = 0;
      for (int j = 0; j < 8; ++j)
        for (int i = 0; i < 8; ++i) {
          Vec3 p;
          ASSERT_TRUE(test::planeHitAt(cam, float(x) + (float(i) + 0.5f) / 8, float(y) + (float(j) + 0.5f) / 8, p));
          expected += kRho / M_PI * visibleIrradiance(kStripLight, kStrip, p, kL) / 64;
          whole += kRho / M_PI * polygonIrradiance(corners(a), p, {0, 1, 0}, kL) / 64;
        }
      const double err = (img.at(x, y).x - expected) / lit;
      if (expected <= 0 || expected >= whole * (1 - 1e-9)) {  // umbra or fully lit: no noise at all
        worstExact = std::max(worstExact, std::fabs(err));
        continue;
      }
      ++penumbra;
      sum += err;
      sumSq += err * err;
    }
  ASSERT_GT(penumbra, 200);
  const double bias = sum / penumbra, rms = std::sqrt(sumSq / penumbra);
  // Measured: bias ~ 1e-4, rms ~ 0.3% of the lit level, worst unshadowed or umbra pixel ~ 1e-4
  // (the footprint's 64 points against the pixel's 256 samples).
  EXPECT_LT(std::fabs(bias), 0.002);
  EXPECT_LT(rms, 0.01);
  EXPECT_LT(worstExact, 0.002);
  RecordProperty("penumbra_bias", std::to_string(bias));
  RecordProperty("penumbra_rms", std::to_string(rms));
  RecordProperty("worst_lit_or_umbra", std::to_string(worstExact));
}

}  // namespace
}  // namespace specula
