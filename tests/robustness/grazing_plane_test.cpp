// Case 6: grazing rays on an infinite plane, hits out to t = 1e6 and beyond.
//
// Correct answers:
//  * A ray from height h with downward component s meets the plane at t = h / s: the engine's t
//    within 1e-6 relative of the long-double value for s down to 1e-7 (t = 1e7), hit points on the
//    plane within their error bound, finite uv. n.d = 0 (exactly parallel) is a miss, never a NaN
//    or a division; an origin exactly on the plane finds no hit in any direction.
//  * Shadow rays from those far hit points towards a light at elevations 0.5 .. 45 degrees never hit
//    the plane itself (zero acne), for a horizontal and a tilted plane, at the origin and offset by
//    1e5.
//  * Rendered: a lit plane (directional light at 2 degrees) seen towards the horizon has exactly one
//    radiance everywhere it is seen, rho/pi E sin(2 deg) within 1e-6 relative (zero acne out to
//    t ~ 1e7), the sky above is exactly the background, and the horizon is where the float camera ray
//    turns upwards: a pixel shows the plane iff its ray has d.y < 0.
//  * A camera exactly on the plane (rays with n.d = 0 and rays starting on the surface): finite
//    pixels, each either the background or the lit plane value.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "core/embree/embree_scene.h"
#include "core/geometry/plane.h"
#include "support/robustness_scenes.h"

namespace specula {
namespace {

using test::LD;
using test::LV;
constexpr float kInf = std::numeric_limits<float>::infinity();

struct PlaneCase {
  Vec3 point, normal;
};

std::vector<PlaneCase> planes() {
  return {{{0, 0, 0}, {0, 1, 0}},
          {{0, 0, 0}, normalize(Vec3(0.05f, 1, -0.1f))},
          {{1e5f, 3, -2e5f}, {0, 1, 0}},
          {{1e5f, 3, -2e5f}, normalize(Vec3(-0.2f, 1, 0.07f))}};
}

TEST(GrazingPlaneTest, GrazingHitsOutToTenMillionMatchTheReference) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> uni(0, 1);
  for (const PlaneCase& pc : planes()) {
    const Plane plane(pc.point, pc.normal, Vec3(0.0f), Vec2(1, 1));
    const LV N = test::normalizeL(LV(pc.normal)), P(pc.point);
    // Tangent frame of the plane (long double).
    const LV U = test::normalizeL(test::crossL(N, LV(0, 0, 1))), V = test::crossL(N, U);
    double worstT = 0;
    int hits = 0, acne = 0;
    for (int i = 0; i < 4000; ++i) {
      const double s = std::pow(10.0, -7 + 6 * uni(rng));  // downward slope 1e-7 .. 1e-1
      const double phi = 2 * M_PI * uni(rng);
      const LV o = P + N * 1.0L + U * LD(50 * uni(rng)) + V * LD(50 * uni(rng));
      const LV dir = U * LD(std::cos(phi)) + V * LD(std::sin(phi)) - N * LD(s);
      const Ray ray{test::toF(o), test::toF(dir)};
      const LD tRef = test::dotL(N, P - LV(ray.o)) / test::dotL(N, LV(ray.d));
      float t;
      const bool hit = plane.intersect(ray, 0, kInf, t);
      ASSERT_EQ(hit, tRef > 0) << "s " << s;
      if (!hit) continue;
      ++hits;
      worstT = std::max(worstT, double(std::fabs(t - tRef) / tRef));
      EXPECT_LT(std::fabs(t - tRef), 1e-6L * tRef) << "s " << s << " t " << double(tRef);
      const SurfaceHit h = plane.surface(ray, t);
      ASSERT_TRUE(isFinite(h.p) && isFinite(h.pError) && std::isfinite(h.uv.x) && std::isfinite(h.uv.y));
      const LD dist = std::fabs(test::dotL(N, LV(h.p) - P));
      EXPECT_LE(dist, test::dotL(LV(abs(h.ng)), LV(h.pError))) << "hit off the plane beyond its bound";
      // Shadow rays towards lights at low and high elevations: never the plane itself.
      for (double elev : {0.5, 5.0, 45.0}) {
        const double e = elev * M_PI / 180;
        const LV l = N * LD(std::sin(e)) + U * LD(std::cos(e) * std::cos(phi + 1)) + V * LD(std::cos(e) * std::sin(phi + 1));
        const Vec3 w = test::toF(l);
        if (dot(w, h.ng) <= 0) continue;
        float ts;
        if (plane.intersect({offsetRayOrigin(h.p, h.pError, h.ng, w), w}, 0, kInf, ts)) ++acne;
      }
    }
    std::printf("plane n=(%.2f,%.2f,%.2f) at x=%g: %d grazing hits, worst relative t error %.2e, acne %d\n",
                pc.normal.x, pc.normal.y, pc.normal.z, pc.point.x, hits, worstT, acne);
    EXPECT_GT(hits, 3000);
    EXPECT_EQ(acne, 0);
  }
}

TEST(GrazingPlaneTest, ParallelRaysAndOriginsOnThePlaneAreCleanMisses) {
  const Plane plane({0, 2, 0}, {0, 1, 0}, Vec3(0.0f), Vec2(1, 1));
  float t = -1;
  // n.d = 0: above, below and on the plane.
  for (float y : {0.0f, 2.0f, 3.0f}) {
    EXPECT_FALSE(plane.intersect({{1, y, 1}, {1, 0, 0}}, 0, kInf, t));
    EXPECT_FALSE(plane.intersect({{1, y, 1}, {0.6f, 0, -0.8f}}, 0, kInf, t));
  }
  // Origin exactly on the plane: no hit in any direction (t = 0 is not > tmin = 0).
  for (Vec3 d : {Vec3(0, -1, 0), Vec3(0, 1, 0), Vec3(1, -1e-6f, 0), Vec3(1, 1e-30f, 0)})
    EXPECT_FALSE(plane.intersect({{5, 2, -3}, d}, 0, kInf, t)) << d.x << "," << d.y;
  // A tilted plane: directions exactly in it (n.d = 0 in double) miss.
  const Plane tilted({0, 0, 0}, {0, 1, 1}, Vec3(0.0f), Vec2(1, 1));
  EXPECT_FALSE(tilted.intersect({{0, 1, 0}, {0, 1, -1}}, 0, kInf, t));
  EXPECT_FALSE(tilted.intersect({{0, 1, 0}, {1, 0, 0}}, 0, kInf, t));
  EXPECT_EQ(t, -1.0f) << "t written on a miss";
}

// Camera at height 1 (optionally 1e5 away from the plane's point), looking just below the horizon
// with a narrow vertical fov, so rows hit at t from ~1e2 to ~1e7.
SceneDesc horizonScene(Vec3 offset, float fov, int w, int h, float down = 1e-3f) {
  SceneDesc d = test::baseScene(w, h);
  d.background = Color(0.1f, 0.2f, 0.9f);
  d.camera.position = offset + Vec3(0, 1, 0);
  d.camera.lookAt = offset + Vec3(0, 1 - down * 300, -300);  // `down` radians below the horizon
  d.camera.up = {0, 1, 0};
  d.camera.fovDeg = fov;
  test::addPlane(d, {0, 0, 0}, {0, 1, 0}, test::addMaterial(d, test::diffuse(0.5f)));
  const double e = 2 * M_PI / 180;
  d.lights.push_back(DirectionalLightDesc{{0.3f, -float(std::sin(e)), -float(std::cos(e))}, Color(float(M_PI))});
  return d;
}

TEST(GrazingPlaneTest, RenderedHorizonIsSmoothAndTheLitPlaneHasNoAcne) {
  // Two views: 0.2 degrees around 1e-3 below the horizon (t ~ 300 .. 3e4), and 2e-4 degrees around
  // 1e-6 below it (rows 5e-8 rad apart: t ~ 4e5 .. 1e8 and the sky).
  struct View {
    float fov, down;
  };
  for (Vec3 offset : {Vec3(0, 0, 0), Vec3(1e5f, 0, -1e5f)})
  for (View v : {View{0.2f, 1e-3f}, View{2e-4f, 1e-6f}}) {
    SCOPED_TRACE("camera offset " + std::to_string(offset.x) + ", fov " + std::to_string(v.fov));
    const SceneDesc d = horizonScene(offset, v.fov, 32, 65, v.down);
    const PreparedScene prepared(d);
    const FloatImage img = test::renderScene(d);
    ASSERT_EQ(test::countNonFinite(img), 0);
    const Vec3 l = normalize(std::get<DirectionalLightDesc>(d.lights[0]).direction);
    const double expected = 0.5 * -double(l.y);  // rho/pi E cos with E = pi
    int plane = 0, sky = 0, wrong = 0;
    double tMax = 0;
    for (int y = 0; y < 65; ++y)
      for (int x = 0; x < 32; ++x) {
        const Ray r = prepared.camera().generate(x + 0.5f, y + 0.5f);
        const Color c = img.at(x, y);
        if (r.d.y < 0) {
          ++plane;
          tMax = std::max(tMax, -1.0 / r.d.y);
          if (std::fabs(c.x - expected) > 1e-6 * expected || c.x != c.z) ++wrong;
        } else {
          ++sky;
          if (c != d.background) ++wrong;
        }
      }
    std::printf("horizon (offset %g): %d plane pixels out to t = %.2e, %d sky pixels, %d wrong\n", offset.x, plane,
                tMax, sky, wrong);
    if (v.down < 1e-5f) {
      EXPECT_GT(tMax, 1e6);
    }
    EXPECT_GT(sky, 100);
    EXPECT_EQ(wrong, 0);
  }
}

TEST(GrazingPlaneTest, CameraOnThePlaneGivesFinitePixels) {
  // 33 rows: the middle row's rays are exactly horizontal (n.d = 0); the camera sits on the plane,
  // so the rows below start on the surface.
  for (float height : {0.0f, 1.0f}) {
    SceneDesc d = horizonScene(Vec3(0.0f), 10.0f, 16, 33);
    d.camera.position = {0, height, 0};
    d.camera.lookAt = {0, height, -1};
    const PreparedScene prepared(d);
    const FloatImage img = test::renderScene(d);
    ASSERT_EQ(test::countNonFinite(img), 0);
    const Ray middle = prepared.camera().generate(8.5f, 16.5f);
    EXPECT_EQ(middle.d.y, 0.0f) << "the middle row should be exactly parallel";
    const Vec3 l = normalize(std::get<DirectionalLightDesc>(d.lights[0]).direction);
    const float lit = 0.5f * -l.y;
    for (int y = 0; y < 33; ++y)
      for (int x = 0; x < 16; ++x) {
        const Color c = img.at(x, y);
        const bool isSky = c == d.background;
        const bool isPlane = std::fabs(c.x - lit) <= 1e-6f * lit && c.x == c.z;
        EXPECT_TRUE(isSky || isPlane) << x << "," << y << ": " << c.x << "," << c.y << "," << c.z;
        if (y == 16) {
          EXPECT_TRUE(isSky) << "a parallel ray hit the plane";
        }
      }
  }
}

}  // namespace
}  // namespace specula
