#pragma once
// Infinite plane. Embree drops primitives whose bounds are not finite, so bounds() returns a huge
// but finite box (thin along an axis-aligned normal). t = (k - n.o) / (n.d); n.d == 0 is a miss.
// uv: world units along u_axis and along normal x u_axis, times uv_scale.
#include "core/geometry/ray.h"
#include "core/geometry/surface_hit.h"

namespace specula {

// The scene format's "plane" object (uAxis zero: not given).
struct PlaneDesc { Vec3 point, normal{0, 1, 0}, uAxis{0, 0, 0}; Vec2 uvScale{1, 1}; };

class Plane {
 public:
  using Desc = PlaneDesc;
  static constexpr bool kFlat = true;  // see shape_list.h
  explicit Plane(const PlaneDesc& d) : Plane(d.point, d.normal, d.uAxis, d.uvScale) {}
  // uAxis may be zero: a default axis perpendicular to the normal is chosen.
  Plane(Vec3 point, Vec3 normal, Vec3 uAxis, Vec2 uvScale);
  Bounds3 bounds() const;
  bool intersect(const Ray& ray, float tmin, float tmax, float& tHit) const;
  // parametric: uv and dp/du, dp/dv too (what textures and normal maps read; see shape_list.h).
  SurfaceHit surface(const Ray& ray, float tHit, bool parametric = true) const;
  Vec3 normal() const { return n_; }

 private:
  Vec3 point_, n_, u_, v_;
  Vec2 uvScale_;
  float k_;  // dot(n, point)
  // The intersection runs in double on the normal exactly as given (not the rounded unit n_), so
  // t is correct to double precision even for grazing rays far away.
  Vec3 rawN_;     // normal as given (n_ when the given one was unusable)
  double kd_;     // dot(rawN_, point_) in double
  double invLenN_;  // 1 / |rawN_| in double
};

}  // namespace specula
