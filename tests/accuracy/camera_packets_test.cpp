// Camera rays traced as coherent packets (rtcIntersect8) give the same image, bit for bit, as
// camera rays traced one by one: on triangle meshes (Embree's own intersector), on analytic
// user geometry (our callbacks, called N-wide) and with rows that do not fill a packet.
#include <gtest/gtest.h>

#include <cmath>

#include "core/scene/prepared_scene.h"
#include "core/shading/integrator.h"
#include "support/scene_builders.h"

namespace specula {
namespace {

std::vector<float> render(const SceneDesc& desc, bool packets, int tileSize, int threads) {
  RenderOptions opt = test::renderOptions(threads, tileSize);
  opt.cameraPackets = packets;
  return test::render(desc, opt).image.rgb;
}

// A bumpy latitude-longitude sphere of 2 * rings * segs triangles, with vertex normals.
MeshDesc bumpySphere(Vec3 c, float radius, int rings, int segs) {
  MeshDesc m;
  for (int i = 0; i <= rings; ++i) {
    const float th = kPi * float(i) / float(rings);
    for (int j = 0; j <= segs; ++j) {
      const float ph = 2.0f * kPi * float(j) / float(segs);
      const Vec3 n(std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph));
      m.mesh.positions.push_back(c + n * (radius * (1.0f + 0.05f * std::sin(7.0f * ph))));
      m.mesh.normals.push_back(n);
    }
  }
  const auto at = [&](int i, int j) { return uint32_t(i * (segs + 1) + j); };
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segs; ++j) {
      m.mesh.indices.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      m.mesh.indices.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  return m;
}

SceneDesc mixedScene() {
  SceneDesc s = test::baseScene(45, 31);  // rows of 45 pixels: packets of 8 and a partial one
  s.camera.position = {0, 2, 5};
  s.camera.lookAt = {0, 0.5f, 0};
  s.camera.up = {0, 1, 0};
  s.render.spp = 3;
  s.render.sampler = SamplerType::Stratified;
  test::addPlane(s, {0, 0, 0}, {0, 1, 0}, test::addMaterial(s, test::diffuse(0.7f)));
  Material mirror;
  mirror.color.constant = Color(0.0f);
  mirror.reflect = 0.9f;
  s.objects.push_back({bumpySphere({-0.7f, 0.7f, 0}, 0.6f, 24, 48), test::addMaterial(s, mirror)});
  test::addSphere(s, {0.8f, 0.5f, 0.2f}, 0.5f, test::addMaterial(s, test::diffuse(0.4f)));
  s.lights.push_back(PointLightDesc{{2, 5, 3}, Color(40.0f)});
  return s;
}

TEST(CameraPacketsTest, SameImageAsSingleRays) {
  const SceneDesc s = mixedScene();
  const auto single = render(s, false, 16, 1);
  double sum = 0;
  for (float v : single) sum += v;
  ASSERT_GT(sum, 0.0) << "the scene must not be black, or the comparison proves nothing";
  EXPECT_EQ(single, render(s, true, 16, 1));
  EXPECT_EQ(single, render(s, true, 7, 2));  // tiles narrower than a packet, two threads
}

TEST(CameraPacketsTest, SameImageAsSingleRaysUnderTheRatioEstimator) {
  // Its per-pixel sums (ratio_estimator.h) go through both tile loops too.
  SceneDesc s = mixedScene();
  s.lights.push_back(test::areaLight({-1, 3, -1}, {2, 0, 0}, {0, 0, 2}, Color(5.0f)));
  s.render.directEstimator = DirectEstimator::Ratio;
  const auto single = render(s, false, 16, 1);
  s.render.directEstimator = DirectEstimator::Sampled;
  ASSERT_NE(single, render(s, false, 16, 1)) << "the estimator must change the image, or this proves nothing";
  s.render.directEstimator = DirectEstimator::Ratio;
  EXPECT_EQ(single, render(s, true, 16, 1));
  EXPECT_EQ(single, render(s, true, 7, 2));
}

// At most Integrator::kMaxDeferredSamples light samples per shading point: the packet path traces
// its hits' shadow rays as packets (Integrator::radiancePacket). Every light type, a smooth mesh
// (lifted shadow origins), rectangles (each lane leaving its own), a mirror after the deferred
// direct light, the closed-form estimators; with glass, shadow rays walk through it.
SceneDesc deferringScene(DirectEstimator estimator, int lightSamples, bool glass = false) {
  SceneDesc s = mixedScene();
  if (glass) {
    Material m;
    m.color.constant = Color(0.1f);
    m.transmit = 0.8f;
    m.ior = 1.5f;
    m.fresnel = true;
    test::addSphere(s, {0.1f, 0.35f, 0.9f}, 0.35f, test::addMaterial(s, m));
  }
  s.objects.push_back({RectangleDesc{{-2, 0.001f, -2}, {0, 0, 4}, {2, 0, 0}}, test::addMaterial(s, test::diffuse(0.5f))});
  s.objects.push_back({RectangleDesc{{0, 0.001f, -2}, {0, 0, 4}, {2, 0, 0}}, test::addMaterial(s, test::diffuse(0.3f))});
  s.lights.push_back(test::areaLight({-1, 3, -1}, {2, 0, 0}, {0, 0, 2}, Color(5.0f)));
  s.lights.push_back(DirectionalLightDesc{{0.3f, -1, 0.2f}, Color(0.8f)});
  s.render.directEstimator = estimator;
  s.render.lightSamples = lightSamples;
  s.render.sampler = SamplerType::Sobol;
  return s;
}

TEST(CameraPacketsTest, DeferredShadowRaysGiveTheSameImage) {
  for (const DirectEstimator e : {DirectEstimator::Sampled, DirectEstimator::ControlVariate, DirectEstimator::Ratio}) {
    for (const int lightSamples : {1, 2}) {  // 3 and 4 samples per point: both within the deferral
      const SceneDesc s = deferringScene(e, lightSamples, lightSamples == 2);
      const PreparedScene prepared(s);
      ASSERT_TRUE(Integrator(prepared).batchesShadowRays()) << "the scene must take the deferred path";
      const auto single = render(s, false, 16, 1);
      EXPECT_EQ(single, render(s, true, 16, 1)) << "estimator " << int(e) << ", light_samples " << lightSamples;
      EXPECT_EQ(single, render(s, true, 7, 2)) << "estimator " << int(e) << ", light_samples " << lightSamples;
    }
  }
  // More samples per point than the deferral holds: the packet path shades lane by lane.
  const SceneDesc many = deferringScene(DirectEstimator::Sampled, 3);
  EXPECT_FALSE(Integrator(PreparedScene(many)).batchesShadowRays());
  EXPECT_EQ(render(many, false, 16, 1), render(many, true, 16, 1));
}

TEST(CameraPacketsTest, UntraceableCameraRaysAreMissesInPackets) {
  SceneDesc s = mixedScene();
  s.camera.position = {0, 2, 1e30f};  // Embree cannot trace from there: every ray is a miss
  s.camera.lookAt = {0, 0.5f, 0};
  s.background = Color(0.25f);
  const auto img = render(s, true, 16, 1);
  EXPECT_EQ(img, render(s, false, 16, 1));
}

}  // namespace
}  // namespace specula
