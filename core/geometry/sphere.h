#pragma once
// Sphere: stable quadratic (docs/numerics.md, "Sphere"), hit reprojected onto the surface.
// uv: u = phi / (2 pi), v = theta / pi, theta measured from +y, phi = atan2(z, x) in [0, 2 pi).
#include "core/geometry/ray.h"
#include "core/geometry/surface_hit.h"

namespace specula {

// The scene format's "sphere" object, as the loader resolved it.
struct SphereDesc { Vec3 center; float radius = 1; };

class Sphere {
 public:
  using Desc = SphereDesc;
  static constexpr bool kFlat = false;  // see shape_list.h
  explicit Sphere(const SphereDesc& d) : Sphere(d.center, d.radius) {}
  Sphere(Vec3 center, float radius) : center_(center), radius_(radius) {}
  Bounds3 bounds() const;
  // Nearest t in (tmin, tmax) where the ray meets the surface.
  bool intersect(const Ray& ray, float tmin, float tmax, float& tHit) const;
  // parametric: uv and dp/du, dp/dv too (what textures and normal maps read; see shape_list.h).
  SurfaceHit surface(const Ray& ray, float tHit, bool parametric = true) const;
  Vec3 center() const { return center_; }
  float radius() const { return radius_; }

 private:
  Vec3 center_;
  float radius_;
};

}  // namespace specula
