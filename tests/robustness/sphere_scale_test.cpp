// Case 2: spheres of radius 1e-4 and 1e4 seen from D = 1.5 R, 10 R and 1000 R (and far off-centre
// in the frame), lit from the side by a directional light along -x.
//
// Correct answers:
//  * silhouette: a pinhole at distance D sees the sphere inside the cone of half-angle
//    asin(R / D), whose trace on the image plane is the circle of radius
//    r = f R / sqrt(D^2 - R^2) pixels (f the focal length in pixels; docs/numerics.md, "Closed forms the tests use"). A pixel
//    centre at distance rho from the principal point shows the sphere iff rho < r. Asserted: every
//    pixel whose classification (sphere or background) disagrees with that lies within 1e-3 px of
//    the circle, and the views put a ring of pixel centres 3e-3 px inside / outside it. Below
//    1e-3 px it is the float ray direction (relative error ~1e-7, i.e. ~1e-5 px here) that decides.
//    (The requirement asked only for "within a pixel"; the measured worst case is printed.)
//  * shading: L = rho_d / pi * E * max(0, n.l) with n from a long-double solve of the same float
//    ray. Asserted per pixel within 2e-6 absolute (L <= 0.8: a few float roundings of the normal and
//    of the product; measured <= 7e-7 at every scale and distance, since the hit is re-solved in
//    double: see core/geometry/sphere.cpp; before, the float t gave 3e-5 at D = 1000 R), and
//    in particular: the terminator is at n.l = 0 (every pixel with n.l < 0 is exactly 0, every pixel
//    with n.l > 0 is lit: no self-shadowing speckles near the grazing shadow rays of the terminator).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "support/robustness_scenes.h"

namespace specula {
namespace {

using test::LD;
using test::LV;

constexpr int kSize = 48;
// Each view is set up so that the silhouette passes 2e-4 of its radius (3e-3 px) inside or outside
// the pixel centres at (+-11.5, +-11.5) from the principal point: those pixels must still be
// classified right, which bounds the silhouette error well below the required "within a pixel".
const double kCornerRho = std::hypot(11.5, 11.5);
constexpr float kRho = 0.8f;

TEST(SphereScaleTest, SilhouetteAndTerminatorMatchClosedFormsAtEveryScale) {
  for (double R : {1e-4, 1.0, 1e4}) {
    for (double k : {1.5, 10.0, 1000.0})
    for (double kRadiusPx : {kCornerRho * (1 - 2e-4), kCornerRho * (1 + 2e-4)}) {
      const double D = k * R;
      SCOPED_TRACE("R = " + std::to_string(R) + ", D = " + std::to_string(k) + " R, r = " +
                   std::to_string(kRadiusPx) + " px");
      // Focal length giving the silhouette radius kRadiusPx, then the fov that yields it.
      const double fIdeal = kRadiusPx * std::sqrt(D * D - R * R) / R;
      SceneDesc d = test::baseScene(kSize, kSize);
      d.camera.position = {0, 0, float(D)};
      d.camera.lookAt = {0, 0, 0};
      d.camera.up = {0, 1, 0};
      d.camera.fovDeg = float(2 * std::atan(0.5 * kSize / fIdeal) * 180 / M_PI);
      d.background = Color(0, 0, 1);
      Material m;
      m.color.constant = Color(kRho, kRho, 0);
      test::addSphere(d, {0, 0, 0}, float(R), test::addMaterial(d, m));
      d.lights.push_back(DirectionalLightDesc{{-1, 0, 0}, Color(float(M_PI))});  // n.l = n.x
      const PreparedScene prepared(d);
      const FloatImage img = test::renderScene(d);
      ASSERT_EQ(test::countNonFinite(img), 0);

      // The focal length the camera actually uses (from the float fov), for the closed form.
      const double f = prepared.camera().focalPixels();
      const double r = f * R / std::sqrt(D * D - R * R);
      int silhouetteBad = 0, shadeBad = 0, darkLit = 0, litDark = 0, sphereHits = 0;
      double worstMiss = 0, worstShade = 0;
      for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) {
          const Color c = img.at(x, y);
          const bool sphere = c.z == 0.0f;
          if (!sphere) {
            EXPECT_EQ(c, Color(0, 0, 1)) << x << "," << y;
          }
          const double rho = std::hypot(x + 0.5 - 0.5 * kSize, y + 0.5 - 0.5 * kSize);
          if (sphere != (rho < r)) {
            worstMiss = std::max(worstMiss, std::fabs(rho - r));
            if (std::fabs(rho - r) > 1e-3) ++silhouetteBad;
          }
          if (!sphere) continue;
          ++sphereHits;
          // Long-double hit of the same float ray.
          const Ray ray = prepared.camera().generate(x + 0.5f, y + 0.5f);
          LD t0, t1;
          if (!test::sphereRootsL(LV(ray.o), LV(ray.d), LV(0, 0, 0), R, t0, t1)) continue;  // grazing
          const LV n = test::normalizeL(LV(ray.o) + LV(ray.d) * t0);
          const double expected = kRho * std::max<double>(0, n.x);
          const double err = std::fabs(c.x - expected);
          worstShade = std::max(worstShade, err);
          if (err > 2e-6) ++shadeBad;
          if (n.x < 0 && c.x != 0.0f) ++darkLit;
          if (n.x > 1e-6 && c.x == 0.0f) ++litDark;
        }
      std::printf("R=%g D=%gR r=%.4f px: hits=%d worst silhouette miss %.2e px, worst shading error %.2e\n", R, k, r,
                  sphereHits, worstMiss, worstShade);
      EXPECT_GT(sphereHits, 0.9 * M_PI * r * r);
      EXPECT_EQ(silhouetteBad, 0);
      EXPECT_EQ(shadeBad, 0);
      EXPECT_EQ(darkLit, 0) << "light on the dark side of the terminator";
      EXPECT_EQ(litDark, 0) << "self-shadowing speckles on the lit side";
    }
  }
}

}  // namespace
}  // namespace specula
