// Sphere intersection (stable quadratic, shared/NUMERICS.md) and surface reconstruction.
#include "core/geometry/sphere.h"

#include <cmath>

namespace specula {

namespace {

constexpr float kTwoPi = 2.0f * kPi;

}  // namespace

Bounds3 Sphere::bounds() const {
  // Pad by a few ulps so the float box never cuts off the rounded surface.
  const Vec3 r = Vec3(radius_ * (1.0f + 4.0f * gammaBound(1))) + abs(center_) * gammaBound(2);
  Bounds3 b;
  b.lo = center_ - r;
  b.hi = center_ + r;
  return b;
}

bool Sphere::intersect(const Ray& ray, float tmin, float tmax, float& tHit) const {
  const Vec3 f = ray.o - center_;
  const float a = dot(ray.d, ray.d);
  if (!(a > 0.0f) || !std::isfinite(a)) return false;
  const float bp = dot(f, ray.d);  // b' = b / 2
  const float r2 = radius_ * radius_;
  const float c = dot(f, f) - r2;
  // disc = a (r^2 - |f - (b'/a) d|^2), from the perpendicular distance: no b'^2 - ac cancellation
  // for rays passing near the silhouette. From inside (c < 0) b'^2 - a c is a sum of two
  // non-negative terms, exact to rounding, and guarantees that a ray from inside always hits.
  float disc;
  if (c < 0.0f) {
    disc = bp * bp - a * c;
  } else {
    const Vec3 perp = f - ray.d * (bp / a);
    const float len = length(perp);
    disc = a * (radius_ - len) * (radius_ + len);
  }
  if (!(disc >= 0.0f)) return false;
  const float q = -(bp + std::copysign(std::sqrt(disc), bp));
  float t0 = q / a;
  float t1 = (q != 0.0f) ? c / q : t0;
  if (t0 > t1) std::swap(t0, t1);
  if (t0 > tmin && t0 < tmax) {
    tHit = t0;
    return true;
  }
  if (t1 > tmin && t1 < tmax) {
    tHit = t1;
    return true;
  }
  return false;
}

SurfaceHit Sphere::surface(const Ray& ray, float tHit) const {
  SurfaceHit h;
  // Hit relative to the centre, from (o - c) + t d: never rounded at the scale of |c|.
  Vec3 local = (ray.o - center_) + ray.d * tHit;
  const float len = length(local);
  // Reproject onto the sphere; a degenerate hit (at the centre) falls back to the north pole.
  local = (len > 0.0f && std::isfinite(len)) ? local * (radius_ / len) : Vec3(0.0f, radius_, 0.0f);
  h.p = center_ + local;
  // Reprojection error (pbrt-v4: gamma5 |p| in object space) plus the rounding of center + local.
  h.pError = (abs(local) + abs(h.p)) * gammaBound(5);
  h.ng = safeNormalize(local, Vec3(0.0f, 1.0f, 0.0f));
  h.ns = h.ng;

  // Spherical coordinates about +y: theta from +y, phi = atan2(z, x) in [0, 2 pi).
  const float cosTheta = std::clamp(local.y / radius_, -1.0f, 1.0f);
  const float theta = std::acos(cosTheta);
  float phi = std::atan2(local.z, local.x);
  if (phi < 0.0f) phi += kTwoPi;
  if (phi >= kTwoPi) phi = 0.0f;  // -tiny + 2 pi rounds to 2 pi
  h.uv = Vec2(phi / kTwoPi, theta / kPi);
  h.hasUV = true;

  // p(u, v) = c + r (sin th cos ph, cos th, sin th sin ph), ph = 2 pi u, th = pi v.
  const float rho = std::sqrt(local.x * local.x + local.z * local.z);  // r sin(theta)
  float cosPhi = 1.0f, sinPhi = 0.0f;
  if (rho > 0.0f) {
    cosPhi = local.x / rho;
    sinPhi = local.z / rho;
  }
  h.dpdu = Vec3(-local.z, 0.0f, local.x) * kTwoPi;                        // 2 pi dp/dphi
  h.dpdv = Vec3(local.y * cosPhi, -rho, local.y * sinPhi) * kPi;           // pi dp/dtheta
  return h;
}

}  // namespace specula
