// The shading rules of the scene format, each against a closed form: the Blinn-Phong lobe,
// transparent shadows as the product of transmit weights, max_depth and min_weight, and
// visible area lights seen from front and back.
#include <gtest/gtest.h>

#include <cmath>

#include "support/scene_builders.h"

namespace specula {
namespace {

TEST(IntegratorRulesTest, BlinnPhongLobeMatchesTheNormalisedFormula) {
  SceneDesc s = test::baseScene(32, 32);
  s.camera.position = {0, 3, 3};
  s.camera.lookAt = {0, 0, 0};
  s.camera.up = {0, 1, 0};
  Material m = test::diffuse(0.3f);
  m.specular = Color(0.5f);
  m.shininess = 20;
  test::addPlane(s, {0, 0, 0}, {0, 1, 0}, test::addMaterial(s, m));
  const Vec3 dir = normalize(Vec3(0.2f, -1, -0.9f));
  s.lights.push_back(DirectionalLightDesc{dir, Color(2.0f)});
  const FloatImage img = test::renderScene(s);
  const Camera cam(s.camera, 32, 32);
  for (int y = 0; y < 32; y += 3)
    for (int x = 0; x < 32; x += 3) {
      const Ray r = cam.generate(x + 0.5f, y + 0.5f);
      const double t = -double(r.o.y) / r.d.y;
      ASSERT_GT(t, 0);
      const Vec3 wo = -r.d, wi = -dir, h = normalize(wo + wi);
      const double nh = h.y;
      const double f = 0.3 / M_PI + 0.5 * (20 + 8) / (8 * M_PI) * std::pow(nh, 20);
      const double expected = f * 2.0 * wi.y;
      EXPECT_NEAR(img.at(x, y).x, expected, 1e-4 * expected) << x << "," << y;
    }
}

// A plane lit from straight above with blockers between: the shadow is the product of the
// transmit weights of every surface the shadow ray crosses.
double shadowedRadiance(const std::vector<float>& transmits, bool sphere) {
  SceneDesc s = test::baseScene(9, 9);
  test::addPlane(s, {0, 0, 0}, {0, 1, 0}, test::addMaterial(s, test::diffuse(1.0f)));
  float height = 1.0f;
  for (float t : transmits) {
    Material m = test::diffuse(0.0f);
    m.transmit = t;
    m.ior = 1.0f;
    const int mat = test::addMaterial(s, m);
    if (sphere) {
      test::addSphere(s, {0, height + 2, 0}, 1.5f, mat);
    } else {
      s.objects.push_back({RectangleDesc{{-3, height, 3}, {6, 0, 0}, {0, 0, -6}}, mat});
    }
    height += 4;
  }
  s.lights.push_back(DirectionalLightDesc{{0, -1, 0}, Color(M_PI)});
  s.camera.position = {0, 0.5f, 0.001f};  // below the blockers, looking down at the plane
  s.camera.fovDeg = 10;
  return test::renderScene(s).at(4, 4).x;
}

TEST(IntegratorRulesTest, TransparentShadowsMultiplyTransmitWeights) {
  EXPECT_NEAR(shadowedRadiance({}, false), 1.0, 1e-5);
  EXPECT_NEAR(shadowedRadiance({0.5f}, false), 0.5, 1e-5);
  EXPECT_NEAR(shadowedRadiance({0.5f, 0.4f}, false), 0.2, 1e-5);
  EXPECT_NEAR(shadowedRadiance({0.0f}, false), 0.0, 1e-7);
  // A sphere is crossed twice: t^2.
  EXPECT_NEAR(shadowedRadiance({0.6f}, true), 0.36, 1e-5);
}

SceneDesc mirrorSphere(float reflect, int maxDepth, float minWeight) {
  SceneDesc s = test::baseScene(16, 16);
  s.camera.position = {0, 0, 5};
  s.camera.up = {0, 1, 0};
  s.camera.fovDeg = 10;  // the sphere fills the view
  s.background = Color(0.8f);
  Material m = test::diffuse(0.0f);
  m.reflect = reflect;
  test::addSphere(s, {0, 0, 0}, 1.0f, test::addMaterial(s, m));
  s.render.maxDepth = maxDepth;
  s.render.minWeight = minWeight;
  return s;
}

TEST(IntegratorRulesTest, MaxDepthAndMinWeightStopSecondaryRays) {
  EXPECT_NEAR(test::renderScene(mirrorSphere(1.0f, 0, 0.001f)).at(8, 8).x, 0.0f, 1e-7);  // no bounce allowed
  EXPECT_NEAR(test::renderScene(mirrorSphere(1.0f, 1, 0.001f)).at(8, 8).x, 0.8f, 1e-6);
  EXPECT_NEAR(test::renderScene(mirrorSphere(0.5f, 1, 0.6f)).at(8, 8).x, 0.0f, 1e-7);   // weight 0.5 < 0.6
  EXPECT_NEAR(test::renderScene(mirrorSphere(0.5f, 1, 0.4f)).at(8, 8).x, 0.4f, 1e-6);
}

TEST(IntegratorRulesTest, VisibleAreaLightShowsRadianceFromTheFrontOnly) {
  for (bool twoSided : {false, true}) {
    SceneDesc s = test::baseScene(8, 8);
    s.camera.position = {0, 0, 3};
    s.camera.up = {0, 1, 0};
    s.camera.fovDeg = 10;
    s.background = Color(0.1f);
    // Normal +z: faces the camera.
    AreaLightDesc a = test::areaLight({-2, -2, 0}, {4, 0, 0}, {0, 4, 0}, Color(3.0f));
    a.twoSided = twoSided;
    s.lights.push_back(a);
    EXPECT_NEAR(test::renderScene(s).at(4, 4).x, 3.0f, 1e-6);
    s.camera.position = {0, 0, -3};  // from behind
    EXPECT_NEAR(test::renderScene(s).at(4, 4).x, twoSided ? 3.0f : 0.0f, 1e-6);
    std::get<AreaLightDesc>(s.lights[0]).visible = false;
    EXPECT_NEAR(test::renderScene(s).at(4, 4).x, 0.1f, 1e-6);
  }
}

}  // namespace
}  // namespace specula
