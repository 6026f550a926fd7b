#pragma once
// Ellipsoid with three mutually orthogonal semi-axis vectors (any orientation): M = R S maps the
// unit sphere to it; the ray goes through M^-1 unnormalised (t unchanged) and meets the unit sphere.
// uv as the sphere, in the ellipsoid's frame (axes[0] = local x, axes[1] = local y = pole, axes[2] = z).
#include "core/geometry/ray.h"
#include "core/geometry/surface_hit.h"
#include "core/math/transform.h"

namespace specula {

// The scene format's "ellipsoid" object: centre and three orthogonal semi-axis vectors.
struct EllipsoidDesc { Vec3 center; Vec3 axes[3]; };

class Ellipsoid {
 public:
  using Desc = EllipsoidDesc;
  static constexpr bool kFlat = false;  // see shape_list.h
  explicit Ellipsoid(const EllipsoidDesc& d) : Ellipsoid(d.center, d.axes[0], d.axes[1], d.axes[2]) {}
  Ellipsoid(Vec3 center, Vec3 axis0, Vec3 axis1, Vec3 axis2);
  Bounds3 bounds() const;
  bool intersect(const Ray& ray, float tmin, float tmax, float& tHit) const;
  // parametric: uv and dp/du, dp/dv too (what textures and normal maps read; see shape_list.h).
  SurfaceHit surface(const Ray& ray, float tHit, bool parametric = true) const;

 private:
  Vec3 center_;
  Vec3 axis_[3];     // semi-axis vectors
  Vec3 invAxis_[3];  // axis_i / |axis_i|^2: local coordinate i of a world vector v is dot(v, invAxis_i)

  // The solve runs in double with the exact inverse of M = [axis0 axis1 axis2] (rows inv_[i]): a
  // float M^-1 (or invAxis_, which assumes exact orthogonality) is only consistent with M to
  // ~eps * axis ratio, which at ratio 1e3 eats the whole ray-offset margin of pError.
  double inv_[3][3];
  bool valid_ = false;  // M invertible and finite
  // The ray in the unit-sphere frame (f = M^-1 (o - c), d = M^-1 dir) and its roots t0 <= t1.
  bool localRoots(const Ray& ray, double f[3], double d[3], double& t0, double& t1) const;
  void toLocalD(const double v[3], double out[3]) const {
    for (int i = 0; i < 3; ++i) out[i] = inv_[i][0] * v[0] + inv_[i][1] * v[1] + inv_[i][2] * v[2];
  }
};

}  // namespace specula
