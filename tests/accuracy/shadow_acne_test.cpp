// No shadow acne or self-intersection at any scale: a lit sphere on a lit plane renders the
// closed-form radiance at every pixel (hit points from a double-precision solve), for scenes of
// size 1e-3 to 1e3 placed at the origin and far from it.
#include <gtest/gtest.h>

#include <cmath>

#include "support/scene_builders.h"

namespace specula {
namespace {

struct Case {
  double scale;   // size of the scene
  Vec3 offset;    // where it is placed
};

TEST(ShadowAcneTest, SphereAndPlaneMatchClosedFormAtEveryScale) {
  const Vec3 l = normalize(Vec3(-0.4f, -1.0f, -0.3f));  // direction the light travels
  for (const Case& c : {Case{1, {0, 0, 0}}, Case{1e-3, {0, 0, 0}}, Case{1e3, {0, 0, 0}}, Case{1, {300, -200, 100}},
                        Case{100, {2e4f, 0, -1e4f}}}) {
    SCOPED_TRACE("scale " + std::to_string(c.scale) + " offset " + std::to_string(c.offset.x));
    const float s = float(c.scale);
    SceneDesc d = test::baseScene(64, 48);
    d.camera.position = c.offset + Vec3(0, 1.5f, 4) * s;
    d.camera.lookAt = c.offset + Vec3(0, 0.6f, 0) * s;
    d.camera.up = {0, 1, 0};
    const float rho = 0.5f;
    const int mat = test::addMaterial(d, test::diffuse(rho));
    test::addPlane(d, c.offset, {0, 1, 0}, mat);
    const Vec3 centre = c.offset + Vec3(0, 1, 0) * s;
    test::addSphere(d, centre, s, mat);
    d.lights.push_back(DirectionalLightDesc{l, Color(float(M_PI))});
    const FloatImage img = test::renderScene(d);
    const Camera cam(d.camera, 64, 48);
    int compared = 0, bad = 0;
    for (int y = 0; y < 48; ++y)
      for (int x = 0; x < 64; ++x) {
        const Ray ray = cam.generate(x + 0.5f, y + 0.5f);
        // Double-precision sphere hit, relative to the centre.
        const double ox = double(ray.o.x) - centre.x, oy = double(ray.o.y) - centre.y, oz = double(ray.o.z) - centre.z;
        const double b = ox * ray.d.x + oy * ray.d.y + oz * ray.d.z;
        const double cc = ox * ox + oy * oy + oz * oz - c.scale * c.scale;
        const double disc = b * b - cc;
        double expected;
        if (disc > 0) {
          const double t = -b - std::sqrt(disc);
          const double nx = (ox + t * ray.d.x) / c.scale, ny = (oy + t * ray.d.y) / c.scale,
                       nz = (oz + t * ray.d.z) / c.scale;
          // Skip pixels within ~1% of the silhouette, where float and double may pick different objects.
          if (disc < 0.02 * c.scale * c.scale) continue;
          expected = std::max(0.0, -(nx * l.x + ny * l.y + nz * l.z)) * rho;
        } else {
          if (ray.d.y >= 0) continue;
          const double t = (double(c.offset.y) - ray.o.y) / ray.d.y;
          const double px = ray.o.x + t * ray.d.x - centre.x, pz = ray.o.z + t * ray.d.z - centre.z;
          // Is the plane point in the sphere's shadow? (ray towards the light meets the sphere)
          const double qx = px, qy = -c.scale, qz = pz;  // plane point relative to the centre
          const double bb = -(qx * l.x + qy * l.y + qz * l.z);
          const double c2 = qx * qx + qy * qy + qz * qz - c.scale * c.scale;
          const double dd = bb * bb - c2;
          const bool shadowed = dd > 0 && (-bb + std::sqrt(dd)) > 0;
          // Skip the penumbra boundary itself (within 1% of the radius).
          if (std::fabs(dd) < 0.02 * c.scale * c.scale) continue;
          expected = shadowed ? 0.0 : -l.y * rho;
        }
        ++compared;
        if (std::fabs(img.at(x, y).x - expected) > 1e-3 + 1e-3 * expected) ++bad;
      }
    EXPECT_GT(compared, 64 * 48 / 2);
    EXPECT_EQ(bad, 0) << "pixels off the closed form (acne or leaks)";
  }
}

}  // namespace
}  // namespace specula
