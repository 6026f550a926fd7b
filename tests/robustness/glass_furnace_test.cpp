// Case 4: glass and mirror furnaces (uniform background B, lossless materials: reflect + transmit = 1,
// diffuse weight 0, exact Fresnel).
//
// Correct answers, from the integrator's rule L = r L(mirror) + t L(refracted) and its depth cut
// (a hit reached at depth max_depth returns its direct term, 0 here):
//  * Camera inside a glass sphere (ior 1.5) at distance a R from the centre: a ray meets the sphere
//    from inside at an incidence it keeps forever (sphere symmetry), F = F(cos_i, 1/1.5) each time:
//      L = B (1 - F^D),  D = max_depth.
//    With a < 1/1.5 no ray can be totally reflected (sin_i <= a), so no pixel is black; with
//    a = 0.9 the rays with sin_i > 1/1.5 are trapped and L = 0 is the right answer (by reciprocity no
//    light from outside reaches them).
//  * Camera outside: a ray meets the sphere at cos_e, enters with 1 - F, and then bounces inside at
//    the refracted angle with the same F (the dielectric F is reciprocal):
//      L = B (F + (1 - F)(1 - F^(D - 1))).
//  * A lossless mirror sphere: L = B exactly after one bounce.
//  * A mixed scene (mirror sphere, two glass spheres, a glass ellipsoid) at max_depth 64: energy is
//    conserved at every interaction, so L <= B (to float rounding, 1e-5) everywhere, and L >= B (1 - 1e-3)
//    away from silhouettes (where grazing Fresnel keeps rays bouncing past the depth cut).
// Per pixel the closed form uses the long-double incidence of the same float camera ray. Tolerance:
// 2e-5 B (float sums over up to D bounces), plus the conditioning near the critical angle, where F
// moves by |dF/dcos| x the float error of cos, which grows with the bounce count (expectPixel): it is
// evaluated per pixel.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "support/robustness_scenes.h"

namespace specula {
namespace {

using test::LD;
using test::LV;

constexpr float kB = 0.7f;
constexpr float kIor = 1.5f;
constexpr int kMixed = 48;

SceneDesc furnace(int size, float fov) {
  SceneDesc d = test::baseScene(size, size);
  d.background = Color(kB);
  d.camera.up = {0, 1, 0};
  d.camera.fovDeg = fov;
  d.render.minWeight = 0.0f;
  return d;
}

// L / B inside the sphere for incidence cosine c (from inside) at depth limit D.
LD insideFactor(LD c, int D) { return 1 - std::pow(test::fresnelL(c, 1 / LD(kIor)), LD(D)); }

// L / B for a ray entering from outside at cosine c.
LD outsideFactor(LD c, int D) {
  const LD F = test::fresnelL(c, LD(kIor));
  return F + (1 - F) * (1 - std::pow(F, LD(D - 1)));
}

// Closed form plus its sensitivity to the float error of the incidence cosine (evaluated
// numerically). Each internal bounce starts from an origin pushed off the sphere by the ray offset
// h_o (<= 8 ulp of |p| = 9.5e-7 R, surface_origin_test), which lowers sin(theta) of the next chord
// by h_o sin(theta) / R: over D bounces cos(theta) drifts by up to D h_o tan(theta) / R, on top of
// 2e-7 from the float camera ray. Only near the critical angle, where dF/dcos is unbounded, does
// this matter.
template <class Factor>
void expectPixel(float value, LD cosI, Factor factor, int D, int x, int y, int& bad, double& worst) {
  const LD f = factor(cosI, D);
  const LD tanTheta = std::sqrt(std::max<LD>(0, 1 - cosI * cosI)) / std::max<LD>(cosI, 1e-3L);
  const LD h = 2e-7L + D * 8 * test::ulpOf(1.0) * tanTheta;
  const LD slope = std::max(std::fabs(factor(std::min<LD>(1, cosI + h), D) - f),
                            std::fabs(factor(std::max<LD>(0, cosI - h), D) - f));
  const LD tol = 2e-5L + slope;
  const LD err = std::fabs(LD(value) / kB - f);
  worst = std::max(worst, double(err / tol));
  if (err > tol) {
    ++bad;
    ADD_FAILURE() << "pixel " << x << "," << y << ": L/B " << value / kB << ", expected " << double(f) << " (cos "
                  << double(cosI) << ")";
  }
}

TEST(GlassFurnaceTest, CameraInsideAGlassSphereSeesTheClosedForm) {
  for (double a : {0.0, 0.5, 0.9}) {
    for (int D : {1, 8, 16}) {
      SCOPED_TRACE("a = " + std::to_string(a) + ", max_depth " + std::to_string(D));
      SceneDesc d = furnace(24, 100);
      d.render.maxDepth = D;
      d.camera.position = {float(a * 0.6), float(a * 0.8), 0};  // a R from the centre (R = 1)
      d.camera.lookAt = d.camera.position + Vec3(0.3f, -0.2f, -1);
      test::addSphere(d, {0, 0, 0}, 1.0f, test::addMaterial(d, test::glassMaterial(kIor)));
      const PreparedScene prepared(d);
      const FloatImage img = test::renderScene(d);
      ASSERT_EQ(test::countNonFinite(img), 0);
      int bad = 0, black = 0;
      double worst = 0;
      for (int y = 0; y < 24; ++y)
        for (int x = 0; x < 24; ++x) {
          const Ray r = prepared.camera().generate(x + 0.5f, y + 0.5f);
          LD t0, t1;
          ASSERT_TRUE(test::sphereRootsL(LV(r.o), LV(r.d), LV(0, 0, 0), 1, t0, t1));
          const LV p = LV(r.o) + LV(r.d) * t1;  // from inside: the far root
          const LD cosI = test::dotL(test::normalizeL(p), test::normalizeL(LV(r.d)));
          expectPixel(img.at(x, y).x, cosI, insideFactor, D, x, y, bad, worst);
          black += img.at(x, y).x == 0.0f ? 1 : 0;
        }
      std::printf("inside a=%.1f D=%d: worst error / tolerance %.3f, black pixels %d\n", a, D, worst, black);
      EXPECT_EQ(bad, 0);
      if (a < 1 / kIor) {
        EXPECT_EQ(black, 0);
      }
    }
  }
}

TEST(GlassFurnaceTest, CameraInsideWithDefaultSettingsHasNoBlackPixels) {
  // The defaults (max_depth 8, min_weight 0.001): still L >= B (1 - F) > 0 for every pixel.
  SceneDesc d = furnace(32, 120);
  d.render = RenderSettings{};
  d.render.spp = 1;
  d.camera.position = {0.3f, -0.2f, 0.1f};
  d.camera.lookAt = {1, 0.5f, -1};
  test::addSphere(d, {0, 0, 0}, 1.0f, test::addMaterial(d, test::glassMaterial(kIor)));
  const FloatImage img = test::renderScene(d);
  ASSERT_EQ(test::countNonFinite(img), 0);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      EXPECT_GT(img.at(x, y).x, 0.9f * kB) << x << "," << y;
      EXPECT_LE(img.at(x, y).x, kB * (1 + 1e-5f)) << x << "," << y;
    }
}

TEST(GlassFurnaceTest, GlassSphereFromOutsideReturnsTheBackgroundAtDepth) {
  for (int D : {2, 8, 64}) {
    SCOPED_TRACE("max_depth " + std::to_string(D));
    SceneDesc d = furnace(32, 30);
    d.render.maxDepth = D;
    d.camera.position = {0.5f, 1, 4};
    d.camera.lookAt = {0, 0, 0};
    test::addSphere(d, {0, 0, 0}, 1.0f, test::addMaterial(d, test::glassMaterial(kIor)));
    const PreparedScene prepared(d);
    const FloatImage img = test::renderScene(d);
    ASSERT_EQ(test::countNonFinite(img), 0);
    int bad = 0, hits = 0, farFromB = 0;
    double worst = 0;
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 32; ++x) {
        const Ray r = prepared.camera().generate(x + 0.5f, y + 0.5f);
        LD t0 = 0, t1 = 0;
        const bool line = test::sphereRootsL(LV(r.o), LV(r.d), LV(0, 0, 0), 1, t0, t1);
        if (!line) {
          EXPECT_EQ(img.at(x, y).x, kB) << x << "," << y;
          continue;
        }
        if (t1 - t0 < 1e-3L) continue;  // a tangent ray within 1e-3 of the silhouette
        ++hits;
        const LV p = LV(r.o) + LV(r.d) * t0;
        const LD cosE = -test::dotL(test::normalizeL(p), test::normalizeL(LV(r.d)));
        expectPixel(img.at(x, y).x, cosE, outsideFactor, D, x, y, bad, worst);
        if (std::fabs(img.at(x, y).x - kB) > 1e-3f * kB) ++farFromB;
      }
    std::printf("outside D=%d: %d sphere pixels, worst error / tolerance %.3f, %d pixels off B by > 1e-3\n", D, hits,
                worst, farFromB);
    EXPECT_GT(hits, 100);
    EXPECT_EQ(bad, 0);
  }
}

TEST(GlassFurnaceTest, MirrorAndGlassSceneConservesTheBackground) {
  // Every glass hit forks into a reflected and a refracted ray, so the ray tree is cut by weight
  // (min_weight 1e-4) as well as depth; each cut branch loses less than 1e-4 of the pixel.
  SceneDesc d = furnace(kMixed, 50);
  d.render.maxDepth = 64;
  d.render.minWeight = 1e-4f;
  d.camera.position = {0, 1.5f, 7};
  d.camera.lookAt = {0, 0, 0};
  const int glass = test::addMaterial(d, test::glassMaterial(kIor));
  const int dense = test::addMaterial(d, test::glassMaterial(2.4f));
  const int mirror = test::addMaterial(d, test::mirrorMaterial());
  test::addSphere(d, {-1.3f, 0, 0}, 1.0f, mirror);
  test::addSphere(d, {1.2f, 0.2f, 0.3f}, 1.1f, glass);
  test::addSphere(d, {0, -0.4f, 1.6f}, 0.5f, dense);
  test::addEllipsoid(d, {0.1f, 1.3f, -0.6f}, {1.2f, 0, 0}, {0, 0.3f, 0}, {0, 0, 0.6f}, glass);
  const FloatImage img = test::renderScene(d);
  ASSERT_EQ(test::countNonFinite(img), 0);
  // Silhouette mask: max_depth 0 renders the objects black and the background B.
  SceneDesc mask = d;
  mask.render.maxDepth = 0;
  const FloatImage m = test::renderScene(mask);
  int interior = 0, offB = 0, above = 0;
  double worstBelow = 0;
  for (int y = 0; y < kMixed; ++y)
    for (int x = 0; x < kMixed; ++x) {
      const float v = img.at(x, y).x;
      if (v > kB * (1 + 1e-5f)) ++above;
      bool uniform = true;
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx) {
          const int xx = std::clamp(x + dx, 0, kMixed - 1), yy = std::clamp(y + dy, 0, kMixed - 1);
          uniform = uniform && m.at(xx, yy).x == m.at(x, y).x;
        }
      if (!uniform || m.at(x, y).x != 0.0f) continue;  // silhouette neighbourhood, or background
      ++interior;
      worstBelow = std::max(worstBelow, double(1 - v / kB));
      if (v < kB * (1 - 1e-3f)) ++offB;
    }
  std::printf("mixed furnace: %d object pixels away from silhouettes, worst deficit %.2e, %d below 1e-3\n", interior,
              worstBelow, offB);
  EXPECT_EQ(above, 0) << "energy gained";
  EXPECT_GT(interior, 200);
  EXPECT_EQ(offB, 0);
}

TEST(GlassFurnaceTest, MirrorSphereIsExactlyTheBackground) {
  SceneDesc d = furnace(16, 20);
  d.camera.position = {0, 0, 5};
  d.camera.lookAt = {0, 0, 0};
  test::addSphere(d, {0, 0, 0}, 1.0f, test::addMaterial(d, test::mirrorMaterial()));
  const FloatImage img = test::renderScene(d);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) EXPECT_EQ(img.at(x, y), Color(kB)) << x << "," << y;
}

}  // namespace
}  // namespace specula
