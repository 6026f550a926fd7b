#pragma once
// Parallelogram corner + s edge_u + t edge_v, (s, t) in [0,1]^2; uv = (s, t).
// Normal = normalize(edge_u x edge_v). Also the shape of area lights.
#include "core/geometry/ray.h"
#include "core/geometry/surface_hit.h"

namespace specula {

// The scene format's "rectangle" object: a corner and two edges.
struct RectangleDesc { Vec3 corner, edgeU, edgeV; };

class Rectangle {
 public:
  using Desc = RectangleDesc;
  static constexpr bool kFlat = true;  // see shape_list.h
  explicit Rectangle(const RectangleDesc& d) : Rectangle(d.corner, d.edgeU, d.edgeV) {}
  Rectangle(Vec3 corner, Vec3 edgeU, Vec3 edgeV);
  Bounds3 bounds() const;
  bool intersect(const Ray& ray, float tmin, float tmax, float& tHit) const;
  // intersect() for n <= RayLanes::kMaxLanes rays at once: hit[i] and tHit[i] as intersect() gives
  // them for ray i, bit for bit (tHit[i] is unspecified where hit[i] is 0). Written without early
  // exits, lane by lane, so that the compiler vectorises it (a camera packet meeting a floor).
  void intersectLanes(const RayLanes& rays, int n, int* hit, float* tHit) const;
  // parametric: uv and dp/du, dp/dv too (what textures and normal maps read; see shape_list.h).
  SurfaceHit surface(const Ray& ray, float tHit, bool parametric = true) const;
  Vec3 corner() const { return corner_; }
  Vec3 edgeU() const { return eu_; }
  Vec3 edgeV() const { return ev_; }
  Vec3 normal() const { return n_; }
  float area() const { return area_; }
  // Point at parameters (s, t).
  Vec3 pointAt(float s, float t) const { return corner_ + eu_ * s + ev_ * t; }

 private:
  Vec3 corner_, eu_, ev_, n_;
  float area_;
  // Plane and (s, t) solve in double: N = eu x ev, k = N.corner, dual basis du = (ev x N)/|N|^2,
  // dv = (N x eu)/|N|^2 so that s = du.(x - corner), t = dv.(x - corner) for any parallelogram.
  double nd_[3], dud_[3], dvd_[3];
  double kd_;
};

}  // namespace specula
