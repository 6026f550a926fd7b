// The renderer's own error estimate is honest: on a soft-shadow scene its relative RMSE estimate
// is within a factor of 1.5 of the true relative RMSE against a high-spp reference, for random
// sampling and for adaptive renders with every sampler and direct-light estimator; adaptive
// sampling reaches its target with fewer samples.
#include <gtest/gtest.h>

#include <cmath>

#include "support/scene_builders.h"

namespace specula {
namespace {

// A w x h image seen from `position` towards `lookAt`, y up, 45 degrees vertical field of view.
SceneDesc view(int w, int h, Vec3 position, Vec3 lookAt) {
  SceneDesc s = test::baseScene(w, h);
  s.camera.position = position;
  s.camera.lookAt = lookAt;
  s.camera.up = {0, 1, 0};
  s.camera.fovDeg = 45;
  return s;
}

SceneDesc softShadowScene() {
  SceneDesc s = view(48, 36, {0, 2.5f, 6}, {0, 0.7f, 0});
  const int floor = test::addMaterial(s, test::diffuse(0.7f));
  test::addPlane(s, {0, 0, 0}, {0, 1, 0}, floor);
  test::addSphere(s, {-1.1f, 0.8f, 0}, 0.8f, test::addMaterial(s, test::diffuse(0.5f)));
  test::addSphere(s, {1.1f, 0.8f, 0.3f}, 0.8f, test::addMaterial(s, test::diffuse(0.3f)));
  AreaLightDesc a = test::areaLight({-1.5f, 3.5f, -1}, {3, 0, 0}, {0, 0, 2}, Color(4.0f));
  a.visible = false;
  s.lights.push_back(a);
  return s;
}

double trueRelativeRmse(const FloatImage& img, const FloatImage& ref) {
  double se = 0, mean = 0;
  const size_t n = size_t(img.width) * img.height;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const double a = luminance(img.at(x, y)), b = luminance(ref.at(x, y));
      se += (a - b) * (a - b);
      mean += b;
    }
  return std::sqrt(se / n) / (mean / n);
}

const FloatImage& reference() {
  static const FloatImage ref = [] {
    SceneDesc d = softShadowScene();
    d.render.spp = 2048;  // its error adds < 2% (in quadrature) to the 64 spp errors compared
    d.render.sampler = SamplerType::Sobol;
    d.render.seed = 999;
    return test::render(d).image;
  }();
  return ref;
}

TEST(ErrorEstimateTest, RandomSamplingEstimateIsWithinFactorOneAndAHalf) {
  for (int spp : {4, 16, 64}) {
    SceneDesc d = softShadowScene();
    d.render.sampler = SamplerType::Random;
    d.render.spp = spp;
    const test::RenderResult r = test::render(d);
    const double truth = trueRelativeRmse(r.image, reference());
    const double est = r.stats.estimatedRelError;
    EXPECT_GT(est, truth / 1.5) << "spp " << spp << " estimate " << est << " true " << truth;
    EXPECT_LT(est, truth * 1.5) << "spp " << spp << " estimate " << est << " true " << truth;
  }
}

TEST(ErrorEstimateTest, NoEstimateWhereItWouldNotBeHonest) {
  // Halves of one stratified pattern overestimate 2-3x: a plain stratified render reports none.
  SceneDesc d = softShadowScene();
  d.render.spp = 8;
  EXPECT_EQ(test::render(d).stats.estimatedRelError, -1.0);
}

// An adaptive render of the soft-shadow scene (spp 2048 as the cap) with this sampler, estimator
// and target: it stops most pixels early, reports its error within 1.5x of the truth, and the
// image's relative RMSE is at most about the target (each pixel's error is held to the target
// relative to the image's mean luminance; below it where pixels stopped below it).
void expectAdaptiveReachesItsTargetHonestly(SamplerType sampler, DirectEstimator estimator, float target) {
  const int64_t pixels = 48 * 36;
  SceneDesc d = softShadowScene();
  d.render.spp = 2048;
  d.render.sampler = sampler;
  d.render.directEstimator = estimator;
  d.render.targetError = target;
  const test::RenderResult r = test::render(d);
  const double truth = trueRelativeRmse(r.image, reference());
  const double est = r.stats.estimatedRelError;
  const std::string what = "sampler " + std::to_string(int(sampler)) + " estimator " +
                           std::to_string(int(estimator)) + " target " + std::to_string(target) + ": estimate " +
                           std::to_string(est) + " true " + std::to_string(truth) + " samples/pixel " +
                           std::to_string(double(r.stats.samples) / double(pixels));
  SCOPED_TRACE(what);
  EXPECT_LT(r.stats.samples, pixels * 2048 / 2) << "adaptive should stop most pixels early";
  EXPECT_GT(est, truth / 1.5);
  EXPECT_LT(est, truth * 1.5);
  EXPECT_LT(truth, 1.3 * target);
  ::testing::Test::RecordProperty(
      "sampler_" + std::to_string(int(sampler)) + "_estimator_" + std::to_string(int(estimator)) + "_target_" +
          std::to_string(target),
      what);
}

TEST(ErrorEstimateTest, AdaptiveRendersReachTheirTargetWithFewerSamplesAndReportHonestly) {
  for (SamplerType type : {SamplerType::Random, SamplerType::Stratified, SamplerType::Sobol})
    for (float target : {0.1f, 0.05f, 0.02f}) expectAdaptiveReachesItsTargetHonestly(type, DirectEstimator::Sampled, target);
}

// With the diffuse light in closed form (control variate, ratio estimator) a pixel is judged from
// its first 2 samples, one per replicate, instead of 8 (core/render/renderer.cpp, kAdaptiveFloor):
// the estimate must stay as honest, and the image within its target, from there.
TEST(ErrorEstimateTest, ClosedFormAdaptiveRendersAreJudgedFromTwoSamplesAndReportHonestly) {
  const int64_t pixels = 48 * 36;
  for (DirectEstimator e : {DirectEstimator::Sampled, DirectEstimator::ControlVariate, DirectEstimator::Ratio}) {
    SceneDesc d = softShadowScene();
    d.render.spp = 64;
    d.render.sampler = SamplerType::Sobol;
    d.render.directEstimator = e;
    d.render.targetError = 10.0f;  // every pixel converged at the first judgement
    EXPECT_EQ(test::render(d).stats.samples, pixels * (e == DirectEstimator::Sampled ? 8 : 2)) << int(e);
  }
  for (DirectEstimator e : {DirectEstimator::ControlVariate, DirectEstimator::Ratio})
    for (float target : {0.1f, 0.05f, 0.02f}) expectAdaptiveReachesItsTargetHonestly(SamplerType::Sobol, e, target);
}

// Two small spheres on a floor under a square light, most of the image fully lit: the noise is in
// the penumbrae and along the silhouettes, where adaptive sampling exists for (a small version of
// tests/bench/scenes/soft_shadows_large.json).
SceneDesc mostlyLitScene() {
  SceneDesc s = view(96, 72, {0, 5, 8}, {0, 0.4f, 0});
  test::addPlane(s, {0, 0, 0}, {0, 1, 0}, test::addMaterial(s, test::diffuse(0.7f)));
  test::addSphere(s, {-1.1f, 0.7f, 0}, 0.7f, test::addMaterial(s, test::diffuse(0.6f)));
  test::addSphere(s, {1.0f, 0.5f, 0.5f}, 0.5f, test::addMaterial(s, test::diffuse(0.5f)));
  AreaLightDesc a = test::areaLight({-1, 4, -1}, {2, 0, 0}, {0, 0, 2}, Color(8.0f));
  a.visible = false;
  s.lights.push_back(a);
  return s;
}

TEST(ErrorEstimateTest, AdaptiveBeatsUniformSamplingWhereTheNoiseIsLocal) {
  SceneDesc refDesc = mostlyLitScene();
  refDesc.render.spp = 1024;
  refDesc.render.seed = 999;
  const FloatImage ref = test::render(refDesc).image;
  const int64_t pixels = 96 * 72;
  for (DirectEstimator e : {DirectEstimator::Sampled, DirectEstimator::Ratio}) {
    for (float target : {0.1f, 0.04f}) {
      SceneDesc d = mostlyLitScene();
      d.render.spp = 512;
      d.render.targetError = target;
      d.render.directEstimator = e;
      const test::RenderResult r = test::render(d);
      const double truth = trueRelativeRmse(r.image, ref);
      // Uniform sampling with as many samples in all (rounded up), the same estimator.
      SceneDesc f = mostlyLitScene();
      f.render.directEstimator = e;
      f.render.spp = int((r.stats.samples + pixels - 1) / pixels);
      const double fixedTruth = trueRelativeRmse(test::render(f).image, ref);
      const std::string what = "estimator " + std::to_string(int(e)) + " target " + std::to_string(target) +
                               ": adaptive " + std::to_string(truth) + " (estimate " +
                               std::to_string(r.stats.estimatedRelError) + "), fixed " +
                               std::to_string(f.render.spp) + " spp " + std::to_string(fixedTruth);
      SCOPED_TRACE(what);
      EXPECT_LT(truth, 0.75 * fixedTruth);
      EXPECT_GT(r.stats.estimatedRelError, truth / 1.3);
      EXPECT_LT(r.stats.estimatedRelError, truth * 1.3);
      RecordProperty("estimator_" + std::to_string(int(e)) + "_target_" + std::to_string(target), what);
    }
  }
}

}  // namespace
}  // namespace specula
