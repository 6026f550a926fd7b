// Radiance against closed forms (docs/numerics.md, "Closed forms the tests use"): a diffuse plane under a point light and a
// directional light, per pixel; an unoccluded rectangular area light over a diffuse plane against
// Lambert's polygon irradiance.
#include <gtest/gtest.h>

#include <cmath>

#include "support/closed_forms.h"
#include "support/scene_builders.h"

namespace specula {
namespace {

using test::planeHit;
using test::polygonIrradiance;
using test::renderScene;

TEST(RadianceTest, DiffusePlaneUnderPointLightMatchesInverseSquareLaw) {
  SceneDesc s = test::baseScene(48, 48);
  const float rho = 0.6f, intensity = 5.0f;
  test::addPlane(s, {0, 0, 0}, {0, 1, 0}, test::addMaterial(s, test::diffuse(rho)));
  const Vec3 lightPos(0.7f, 2.0f, -0.3f);
  s.lights.push_back(PointLightDesc{lightPos, Color(intensity)});
  const FloatImage img = renderScene(s);
  const Camera cam(s.camera, 48, 48);
  int checked = 0;
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 48; ++x) {
      Vec3 p;
      ASSERT_TRUE(planeHit(cam, x, y, p));
      const Vec3 d = lightPos - p;
      const double d2 = lengthSquared(d), cosT = d.y / std::sqrt(d2);
      const double expected = rho / M_PI * intensity * cosT / d2;
      EXPECT_NEAR(img.at(x, y).x, expected, 2e-5 * expected + 1e-7) << x << "," << y;
      ++checked;
    }
  EXPECT_EQ(checked, 48 * 48);
}

TEST(RadianceTest, DiffusePlaneUnderDirectionalLightIsRhoOverPiECos) {
  SceneDesc s = test::baseScene(32, 32);
  const float rho = 0.8f, e = 3.0f;
  test::addPlane(s, {0, 0, 0}, {0, 1, 0}, test::addMaterial(s, test::diffuse(rho)));
  const Vec3 dir = normalize(Vec3(1, -2, 0.5f));
  s.lights.push_back(DirectionalLightDesc{dir, Color(e)});
  const FloatImage img = renderScene(s);
  const double expected = rho / M_PI * e * (-dir.y);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) EXPECT_NEAR(img.at(x, y).y, expected, 1e-5 * expected);
}

TEST(RadianceTest, AreaLightOverDiffusePlaneConvergesToPolygonIrradiance) {
  SceneDesc s = test::baseScene(24, 24);
  s.camera.position = {0, 3, 0.001f};
  const float rho = 0.5f, L = 4.0f;
  test::addPlane(s, {0, 0, 0}, {0, 1, 0}, test::addMaterial(s, test::diffuse(rho)));
  // edge_u x edge_v points down (-y): emits towards the plane.
  AreaLightDesc a = test::areaLight({-0.5f, 1.0f, -0.4f}, {1.0f, 0, 0}, {0, 0, 0.8f}, Color(L));
  a.visible = false;  // keep the camera's view of the plane unobstructed
  s.lights.push_back(a);
  s.render.lightSamples = 1024;
  const FloatImage img = renderScene(s);
  const Camera cam(s.camera, 24, 24);
  const std::vector<Vec3> verts = {a.corner, a.corner + a.edgeU, a.corner + a.edgeU + a.edgeV, a.corner + a.edgeV};
  double worst = 0;
  for (int y = 0; y < 24; ++y)
    for (int x = 0; x < 24; ++x) {
      Vec3 p;
      ASSERT_TRUE(planeHit(cam, x, y, p));
      const double expected = rho / M_PI * polygonIrradiance(verts, p, {0, 1, 0}, L);
      const double rel = std::fabs(img.at(x, y).x - expected) / expected;
      worst = std::max(worst, rel);
      EXPECT_LT(rel, 0.01) << x << "," << y << " got " << img.at(x, y).x << " expected " << expected;
    }
  RecordProperty("worst_relative_error", std::to_string(worst));
}

TEST(RadianceTest, MirrorSphereInUniformBackgroundIsTheBackground) {
  SceneDesc s = test::baseScene(40, 40);
  s.camera.position = {0, 0, 5};
  s.camera.up = {0, 1, 0};
  s.background = Color(0.7f, 0.4f, 0.2f);
  Material mirror;
  mirror.reflect = 1.0f;
  test::addSphere(s, {0, 0, 0}, 1.0f, test::addMaterial(s, mirror));
  s.render.spp = 4;
  const FloatImage img = renderScene(s);
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 40; ++x) {
      const Color c = img.at(x, y);
      EXPECT_NEAR(c.x, 0.7f, 1e-6);
      EXPECT_NEAR(c.y, 0.4f, 1e-6);
      EXPECT_NEAR(c.z, 0.2f, 1e-6);
    }
  // The sphere is really there: a half mirror over black diffuse shows half the background.
  s.materials[0].reflect = 0.5f;
  s.materials[0].color.constant = Color(0.0f);
  EXPECT_NEAR(renderScene(s).at(20, 20).x, 0.35f, 1e-6);
}

TEST(RadianceTest, FresnelGlassSphereInUniformBackgroundIsTheBackground) {
  SceneDesc s = test::baseScene(32, 32);
  s.camera.position = {0, 0, 4};
  s.camera.up = {0, 1, 0};
  s.background = Color(0.5f);
  s.render.maxDepth = 40;
  s.render.minWeight = 1e-5f;  // the Fresnel tree branches at every hit: prune the negligible
  Material glass;
  glass.transmit = 1.0f;
  glass.fresnel = true;
  glass.ior = 1.5f;
  test::addSphere(s, {0, 0, 0}, 1.0f, test::addMaterial(s, glass));
  const FloatImage img = renderScene(s);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) EXPECT_NEAR(img.at(x, y).x, 0.5f, 2e-3) << x << "," << y;
  // The sphere is really there: without Fresnel, half transmission over black loses energy.
  s.materials[0].transmit = 0.5f;
  s.materials[0].fresnel = false;
  s.materials[0].color.constant = Color(0.0f);
  EXPECT_LT(renderScene(s).at(16, 16).x, 0.3f);
}

}  // namespace
}  // namespace specula
