// Pinhole camera: the fov spans the chosen axis exactly and the other follows the aspect.
#include <gtest/gtest.h>

#include <cmath>

#include "core/render/camera.h"

namespace specula {
namespace {

float angleDeg(Vec3 a, Vec3 b) { return std::acos(std::clamp(dot(normalize(a), normalize(b)), -1.0f, 1.0f)) * 180 / kPi; }

TEST(CameraTest, VerticalFovSpansTheImageHeight) {
  CameraDesc d;
  d.position = {1, 2, 3};
  d.lookAt = {1, 2, -10};
  d.fovDeg = 50;
  const Camera cam(d, 200, 100);
  const Vec3 top = cam.generate(100, 0).d, bottom = cam.generate(100, 100).d;
  EXPECT_NEAR(angleDeg(top, bottom), 50.0f, 1e-3);
  EXPECT_GT(top.y, 0.0f);  // row 0 is the top of the image
  const Vec3 left = cam.generate(0, 50).d, right = cam.generate(200, 50).d;
  const float expectedH = 2 * std::atan(std::tan(25 * kPi / 180) * 2.0f) * 180 / kPi;
  EXPECT_NEAR(angleDeg(left, right), expectedH, 1e-3);
  EXPECT_LT(left.x, 0.0f);  // right-handed, looking down -z: +x is to the right
  EXPECT_NEAR(length(cam.generate(17.3f, 80.1f).d), 1.0f, 1e-6);
  EXPECT_NEAR(cam.focalPixels(), 50.0f / std::tan(25 * kPi / 180), 1e-3);
}

TEST(CameraTest, HorizontalFovSpansTheImageWidth) {
  CameraDesc d;
  d.position = {0, 0, 0};
  d.lookAt = {0, 0, -1};
  d.fovDeg = 90;
  d.fovAxis = FovAxis::Horizontal;
  const Camera cam(d, 300, 100);
  EXPECT_NEAR(angleDeg(cam.generate(0, 50).d, cam.generate(300, 50).d), 90.0f, 1e-3);
  const float expectedV = 2 * std::atan(1.0f / 3.0f) * 180 / kPi;
  EXPECT_NEAR(angleDeg(cam.generate(150, 0).d, cam.generate(150, 100).d), expectedV, 1e-3);
}

TEST(CameraTest, CentreRayLooksAtTheTarget) {
  CameraDesc d;
  d.position = {3, 4, 5};
  d.lookAt = {-1, 0.5f, 2};
  d.up = {0, 1, 0};
  const Camera cam(d, 64, 48);
  EXPECT_NEAR(angleDeg(cam.generate(32, 24).d, d.lookAt - d.position), 0.0f, 2e-2);
}

}  // namespace
}  // namespace specula
