#pragma once
// Closed-form answers that tests compare renders against (in double precision).
#include <cmath>
#include <vector>

#include "core/math/vec.h"
#include "core/render/camera.h"

namespace specula::test {

// Where the camera ray through film position (px, py) meets the plane y = 0; false if it does not.
inline bool planeHitAt(const Camera& cam, float px, float py, Vec3& p) {
  const Ray r = cam.generate(px, py);
  if (r.d.y >= 0) return false;
  const double t = -double(r.o.y) / double(r.d.y);
  p = Vec3(float(r.o.x + t * r.d.x), 0.0f, float(r.o.z + t * r.d.z));
  return true;
}

// The same through pixel centre (x, y).
inline bool planeHit(const Camera& cam, int x, int y, Vec3& p) { return planeHitAt(cam, float(x) + 0.5f, float(y) + 0.5f, p); }

// Lambert: irradiance at x (normal n) from a one-sided polygon of radiance L.
inline double polygonIrradiance(const std::vector<Vec3>& verts, Vec3 x, Vec3 n, double L) {
  double sum = 0;
  for (size_t i = 0; i < verts.size(); ++i) {
    const Vec3 a = verts[i] - x, b = verts[(i + 1) % verts.size()] - x;
    const double ax = a.x, ay = a.y, az = a.z, bx = b.x, by = b.y, bz = b.z;
    const double cx = ay * bz - az * by, cy = az * bx - ax * bz, cz = ax * by - ay * bx;
    const double cl = std::sqrt(cx * cx + cy * cy + cz * cz);
    const double theta = std::atan2(cl, ax * bx + ay * by + az * bz);
    sum += theta * (n.x * cx + n.y * cy + n.z * cz) / cl;
  }
  return 0.5 * L * std::fabs(sum);
}

}  // namespace specula::test
