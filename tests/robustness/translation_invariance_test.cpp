// Case 1: translation invariance. One scene (floor plane, a sphere resting on it, a box mesh, a
// zero-thickness wall rectangle, a directional and a point light in front of the wall, a point
// light behind it) rendered at the origin and translated by T = 1e3, 1e5 and 1e6 along (1, 1, -1).
//
// Every coordinate of the scene is a multiple of 1/16, so scene + T is exactly representable for
// |T| + 8 < 2^20 (ulp(2^19..2^20) = 1/16): the translated scene is the same scene, and whatever
// differs comes from the engine. Camera rays are identical (the camera basis depends only on
// look_at - position, an exact difference) and every primary solve is relative to the ray origin,
// so primary hits are the same; what float resolution changes is the shading point p, rounded to a
// coordinate of magnitude |T|, per coordinate by at most
//   ulp / 2 for the analytic shapes (rebuilt in double, rounded once), delta = sqrt(3) ulp / 2,
//   7 ulp for triangles (the float sum b0 p0 + b1 p1 + b2 p2, pbrt's gamma7), delta = sqrt(3) 7 ulp,
// and the shadow-ray origin, pushed off the surface by the error-bound offset h (<= 6 ulp analytic,
// <= 16 ulp triangles; surface_origin_test measures both). Consequences, each asserted:
//   * light leaks: the light behind the wall reaches nothing the camera sees, at every T: each pixel
//     of the back-light-only render is exactly 0.
//   * smooth pixels: the directional light's term does not depend on p at all; the point light's
//     term rho/pi I cos / d^2 does, by at most 3 rho/pi I delta / d^3 (d the light distance,
//     >= kMinLightDistance for every visible point): that is the per-pixel tolerance. At T = 1e6
//     (ulp 1/16) it is 0.023 on analytic surfaces (values ~0.1 .. 0.5); measured 0.002.
//   * shadow edges: an edge on a receiver moves by at most (delta + h) / sin(elevation) in the world,
//     i.e. `band` pixels (12 at 1e6 on analytic receivers); a pixel near an edge of the origin render
//     must lie in the range of the origin render's values within `band`: never brighter than the
//     brightest neighbour (no leak), never darker than the darkest (no acne) - except in a contact
//     seam: a point within 2 (delta + h) of another surface may round onto that surface's plane, and
//     its shadow rays then start on it (3 floor pixels along the box's base at 1e6, none below).
//   Measured at 1e3: identical images. At 1e5: 7 edge pixels moved, by <= 1 px. At 1e6: 46 edge
//   pixels moved, by <= 5 px.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <variant>
#include <vector>

#include "support/robustness_scenes.h"

namespace specula {
namespace {

constexpr int kW = 96, kH = 72;
constexpr float kPointIntensity = 10.0f;
const Vec3 kFrontLight{1.5f, 5.0f, 3.0f};
const Vec3 kBackLight{0.5f, 2.0f, -4.0f};
constexpr double kMinLightDistance = 2.5;  // kFrontLight to any visible point is >= 4.0 (box top)
constexpr double kMinElevationSin = 0.5;   // lights above every lit receiver by at least 30 degrees

SceneDesc scene(Vec3 t, bool frontLights, bool backLight) {
  SceneDesc d = test::baseScene(kW, kH);
  d.camera.position = t + Vec3(0, 3, 7);
  d.camera.lookAt = t + Vec3(0, 0.75f, 0);
  d.camera.up = {0, 1, 0};
  d.camera.fovDeg = 40;
  const int floor = test::addMaterial(d, test::diffuse(0.5f));
  const int ball = test::addMaterial(d, test::diffuse(0.6f));
  const int box = test::addMaterial(d, test::diffuse(0.4f));
  const int wall = test::addMaterial(d, test::diffuse(0.7f));
  test::addPlane(d, t, {0, 1, 0}, floor);
  test::addSphere(d, t + Vec3(-1.5f, 1, 0.5f), 1.0f, ball);
  test::addMesh(d, test::boxMesh(t + Vec3(0.5f, 0, -0.5f), t + Vec3(2, 1.5f, 1)), box);
  test::addRectangle(d, t + Vec3(-8, 0, -2), {16, 0, 0}, {0, 6, 0}, wall);  // faces +z, hides all behind it
  if (frontLights) {
    d.lights.push_back(DirectionalLightDesc{normalize(Vec3(0.3f, -0.8f, -0.5f)), Color(2.0f)});
    d.lights.push_back(PointLightDesc{t + kFrontLight, Color(kPointIntensity)});
  }
  if (backLight) d.lights.push_back(PointLightDesc{t + kBackLight, Color(50.0f)});
  return d;
}

struct Diff {
  int smoothBad = 0, bandBad = 0, bandDiffer = 0, maxK = 0, seam = 0;
  double maxSmooth = 0;
};

TEST(TranslationInvarianceTest, BackLightNeverLeaksThroughTheWallAtAnyTranslation) {
  // Correct answer: 0 everywhere. The wall (zero thickness) stands on the floor and hides the
  // light from every visible point; a shadow-ray offset that jumps the wall, or a floor/wall joint
  // that opens by rounding, would show as lit pixels along the wall base.
  for (double T : {0.0, 1e3, 1e5, 1e6}) {
    SCOPED_TRACE("T = " + std::to_string(T));
    const Vec3 t{float(T), float(T), float(-T)};
    const FloatImage img = test::renderScene(scene(t, false, true));
    int lit = 0;
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) lit += img.at(x, y) == Color(0.0f) ? 0 : 1;
    EXPECT_EQ(lit, 0);
    EXPECT_EQ(test::countNonFinite(img), 0);
  }
}

TEST(TranslationInvarianceTest, TranslatedRenderMatchesTheOriginWithinUlpDerivedTolerance) {
  const SceneDesc origin = scene(Vec3(0.0f), true, true);
  const FloatImage ref = test::renderScene(origin);
  ASSERT_EQ(test::countNonFinite(ref), 0);
  // Which surface each pixel shows (the same at every T): triangle hit points carry a wider error.
  const PreparedScene prepared(origin);
  // And how far its point is from every other surface (floor, sphere, box, wall): a contact seam.
  std::vector<uint8_t> onMesh(size_t(kW) * kH, 0);
  std::vector<double> contact(size_t(kW) * kH, 1e30);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      HitRecord rec;
      const Ray r = prepared.camera().generate(x + 0.5f, y + 0.5f);
      if (!prepared.embree().intersect(r, 0, std::numeric_limits<float>::infinity(), RayKind::Camera, rec)) continue;
      const int obj = prepared.embree().target(rec).index;
      onMesh[size_t(y) * kW + x] = std::holds_alternative<MeshDesc>(origin.objects[obj].shape) ? 1 : 0;
      const Vec3 p = prepared.embree().surface(rec, r).p;
      const Vec3 boxLo(0.5f, 0, -0.5f), boxHi(2, 1.5f, 1);
      const Vec3 out = max(max(boxLo - p, p - boxHi), Vec3(0.0f));
      const double boxIn = std::min({p.x - boxLo.x, boxHi.x - p.x, p.y - boxLo.y, boxHi.y - p.y, p.z - boxLo.z, boxHi.z - p.z});
      const double dist[4] = {std::fabs(p.y), std::fabs(length(p - Vec3(-1.5f, 1, 0.5f)) - 1.0),
                              length(out) > 0 ? double(length(out)) : boxIn, std::fabs(p.z + 2)};
      double& c = contact[size_t(y) * kW + x];
      for (int k = 0; k < 4; ++k)
        if (k != obj) c = std::min(c, dist[k]);  // objects: 0 floor, 1 sphere, 2 box, 3 wall
    }
  for (double T : {1e3, 1e5, 1e6}) {
    SCOPED_TRACE("T = " + std::to_string(T));
    const Vec3 t{float(T), float(T), float(-T)};
    const FloatImage img = test::renderScene(scene(t, true, true));
    ASSERT_EQ(test::countNonFinite(img), 0);

    const double ulp = test::ulpOf(T + 8);
    // Per-coordinate error of the shading point: analytic shapes round it once from double (half an
    // ulp); a triangle hit is the float sum b0 p0 + b1 p1 + b2 p2 (pbrt's gamma7 bound, ~7 ulp).
    // The shadow-ray offset h (surface_origin_test measures <= 6 ulp for analytic shapes, <= 11 for
    // triangles; bounded here by 6 and 16).
    const double deltaA = std::sqrt(3.0) * ulp / 2, deltaM = std::sqrt(3.0) * 7 * ulp;
    const double hA = 6 * ulp, hM = 16 * ulp;
    // Point-light term: |d(I cos / d^2)| <= I (|d cos| / d^2 + 2 cos delta / d^3) <= 3 I delta / d^3,
    // times rho / pi (rho <= 0.7). Plus float noise of the shading arithmetic (relative 1e-5).
    auto tolPoint = [&](double delta) {
      return 3.0 * 0.7 / M_PI * kPointIntensity * delta / std::pow(kMinLightDistance, 3);
    };
    // Shadow-edge band: the edge moves (delta + h) / sin(elevation) on the receiver; one pixel spans
    // ~0.08 units there (distance ~8 at 40 degrees over 72 rows).
    const double pixel = 2 * 8.0 * std::tan(20.0 * M_PI / 180) / kH;
    auto bandOf = [&](double delta, double h) { return 1 + int(std::ceil((delta + h) / kMinElevationSin / pixel)); };
    const int bandA = bandOf(deltaA, hA), bandM = bandOf(deltaM, hM);
    Diff diff;
    int bandedMax = 0;
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        const bool mesh = onMesh[size_t(y) * kW + x] != 0;
        const int band = mesh ? bandM : bandA;
        const float a = ref.at(x, y).x, b = img.at(x, y).x;
        const double tol = tolPoint(mesh ? deltaM : deltaA) + 1e-5 * std::fabs(a) + 1e-6;
        // Range of the origin render within k pixels.
        auto range = [&](int k, float& lo, float& hi) {
          lo = hi = a;
          for (int dy = -k; dy <= k; ++dy)
            for (int dx = -k; dx <= k; ++dx) {
              const int xx = x + dx, yy = y + dy;
              if (xx < 0 || yy < 0 || xx >= kW || yy >= kH) continue;
              lo = std::min(lo, ref.at(xx, yy).x);
              hi = std::max(hi, ref.at(xx, yy).x);
            }
        };
        float lo, hi;
        range(band, lo, hi);
        const bool nearEdge = hi - lo > 4 * tol;  // the origin render changes within the band
        if (!nearEdge) {
          diff.maxSmooth = std::max(diff.maxSmooth, double(std::fabs(a - b)));
          if (std::fabs(a - b) > tol) ++diff.smoothBad;
          continue;
        }
        if (b > hi + tol) ++diff.bandBad;  // brighter than any neighbour: a leak
        if (b < lo - tol) {
          // Darker than any neighbour: acne, unless the shading point is within its error of another
          // surface (a contact seam), where it may round onto that surface's plane and its shadow rays
          // start on it.
          if (contact[size_t(y) * kW + x] <= 2 * ((mesh ? deltaM : deltaA) + (mesh ? hM : hA))) ++diff.seam;
          else ++diff.bandBad;
        }
        if (std::fabs(a - b) <= tol) continue;
        ++diff.bandDiffer;
        for (int k = 0; k <= band; ++k) {  // smallest neighbourhood whose range holds b
          range(k, lo, hi);
          if (b >= lo - tol && b <= hi + tol) {
            (mesh ? bandedMax : diff.maxK) = std::max(mesh ? bandedMax : diff.maxK, k);
            break;
          }
        }
      }
    std::printf("T=%g ulp=%g: tolerance %.3g (analytic) / %.3g (mesh), band %d / %d px; smooth max diff %.3g, "
                "%d edge pixels moved, by <= %d px (analytic) / %d px (mesh); %d darker contact-seam pixels\n",
                T, ulp, tolPoint(deltaA), tolPoint(deltaM), bandA, bandM, diff.maxSmooth, diff.bandDiffer, diff.maxK,
                bandedMax, diff.seam);
    EXPECT_EQ(diff.smoothBad, 0) << "pixels off the origin render beyond the ulp-derived tolerance";
    EXPECT_EQ(diff.bandBad, 0) << "shadow-edge pixels outside their neighbourhood's range (acne or leak)";
  }
}

}  // namespace
}  // namespace specula
