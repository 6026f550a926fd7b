// Normal mapping and the mirror-direction correction, against hand-computed frames.
#include <gtest/gtest.h>

#include <cmath>

#include "core/shading/shading_normal.h"

namespace specula {
namespace {

SurfaceHit flatHit() {
  SurfaceHit h;
  h.ng = h.ns = {0, 0, 1};
  h.dpdu = {2, 0, 0};  // u along +x (any length)
  h.dpdv = {0, 3, 0};  // v along +y
  h.hasUV = true;
  return h;
}

void expectNear(Vec3 a, Vec3 b, float tol) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

TEST(ShadingNormalTest, TexelsMapToTheTangentFrame) {
  const SurfaceHit h = flatHit();
  expectNear(applyNormalMap(h, {0.5f, 0.5f, 1.0f}), {0, 0, 1}, 1e-6f);
  const float k = 0.5f + 0.5f * std::sqrt(0.5f);
  expectNear(applyNormalMap(h, {k, 0.5f, k}), normalize(Vec3(1, 0, 1)), 1e-6f);  // towards +u
  expectNear(applyNormalMap(h, {0.5f, k, k}), normalize(Vec3(0, 1, 1)), 1e-6f);  // towards +v
  SurfaceHit flipped = h;
  flipped.dpdv = {0, -3, 0};  // v runs the other way: green still means towards +v
  expectNear(applyNormalMap(flipped, {0.5f, k, k}), normalize(Vec3(0, -1, 1)), 1e-6f);
}

TEST(ShadingNormalTest, DegenerateInputsKeepTheNormal) {
  const SurfaceHit h = flatHit();
  expectNear(applyNormalMap(h, {0.5f, 0.5f, 0.5f}), {0, 0, 1}, 0);  // texel decodes to zero
  SurfaceHit pole = h;
  pole.dpdu = pole.dpdv = {0, 0, 0};  // e.g. a sphere pole: any tangent frame, but finite
  const Vec3 n = applyNormalMap(pole, {0.9f, 0.2f, 0.7f});
  EXPECT_TRUE(isFinite(n));
  EXPECT_NEAR(length(n), 1.0f, 1e-5);
  SurfaceHit along = h;
  along.dpdu = {0, 0, 5};  // tangent parallel to the normal: falls back to dpdv
  EXPECT_TRUE(isFinite(applyNormalMap(along, {0.9f, 0.5f, 0.6f})));
  // A texel pointing into the surface never flips the normal to the other side.
  EXPECT_GT(applyNormalMap(h, {0.5f, 0.5f, 0.0f}).z, 0.0f);
}

TEST(ShadingNormalTest, MirrorDirectionIsKeptAboveTheSurface) {
  const Vec3 ng(0, 0, 1);
  const Vec3 wo = normalize(Vec3(-1, 0, 0.05f));    // grazing view
  const Vec3 tilted = normalize(Vec3(1, 0, 0.6f));  // bent towards the viewer's far side
  ASSERT_LT(dot(reflect(wo, tilted), ng), 0.0f);     // uncorrected: the mirror ray goes below
  const Vec3 n = ensureValidReflection(ng, wo, tilted);
  EXPECT_NEAR(length(n), 1.0f, 1e-5);
  EXPECT_GE(dot(reflect(wo, n), ng), std::min(0.9f * dot(ng, wo), 0.01f) - 1e-4f);
  EXPECT_GT(dot(n, tilted), dot(ng, tilted));  // bent only part of the way
  const Vec3 fine = normalize(Vec3(0.1f, 0, 1));
  expectNear(ensureValidReflection(ng, normalize(Vec3(0, 0.3f, 1)), fine), fine, 0);  // valid: unchanged
}

}  // namespace
}  // namespace specula
