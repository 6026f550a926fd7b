#pragma once
// Ellipsoid with three mutually orthogonal semi-axis vectors (any orientation): M = R S maps the
// unit sphere to it; the ray goes through M^-1 unnormalised (t unchanged) and meets the unit sphere.
// uv as the sphere, in the ellipsoid's frame (axes[0] = local x, axes[1] = local y = pole, axes[2] = z).
#include "core/geometry/ray.h"
#include "core/geometry/surface_hit.h"
#include "core/math/transform.h"

namespace specula {

class Ellipsoid {
 public:
  Ellipsoid(Vec3 center, Vec3 axis0, Vec3 axis1, Vec3 axis2);
  Bounds3 bounds() const;
  bool intersect(const Ray& ray, float tmin, float tmax, float& tHit) const;
  SurfaceHit surface(const Ray& ray, float tHit) const;

 private:
  Vec3 center_;
  Vec3 axis_[3];     // semi-axis vectors
  Vec3 invAxis_[3];  // axis_i / |axis_i|^2: local coordinate i of a world vector v is dot(v, invAxis_i)

  Vec3 toLocal(Vec3 v) const { return {dot(v, invAxis_[0]), dot(v, invAxis_[1]), dot(v, invAxis_[2])}; }
  Vec3 toWorld(Vec3 v) const { return axis_[0] * v.x + axis_[1] * v.y + axis_[2] * v.z; }
};

}  // namespace specula
