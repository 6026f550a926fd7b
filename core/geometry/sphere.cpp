// Sphere intersection (stable quadratic, docs/numerics.md, "Sphere") and surface reconstruction.
//
// Both run in double on the ray relative to the centre (as the ellipsoid does). Two reasons, each
// found by tests/robustness:
//  * intersect: r^2 and |o - c|^2 overflow float for radii or distances beyond ~1.8e19 (accepted
//    by the scene format), which made the quadratic return NaN roots: a miss from inside a huge
//    sphere.
//  * surface: the hit rebuilt from the float t as (o - c) + t d carries an absolute error of about
//    eps |o - c|, which reprojection cannot remove along the surface: the normal of a sphere seen
//    from D = 1000 R was off by ~eps D / R = 6e-5 (sphere_scale_test). Re-solving the root in double
//    gives the hit (and the normal) to float rounding at any distance, and the hit is rounded once,
//    so its error bound is half an ulp per coordinate instead of gamma5 (|local| + |p|): ~5x smaller
//    ray offsets far from the origin.
#include "core/geometry/sphere.h"

#include <cmath>

#include "core/geometry/sphere_roots.h"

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
  const double f[3] = {double(ray.o.x) - center_.x, double(ray.o.y) - center_.y, double(ray.o.z) - center_.z};
  const double d[3] = {ray.d.x, ray.d.y, ray.d.z};
  double t0, t1;
  if (!sphereRoots(f, d, radius_, t0, t1)) return false;
  for (double t : {t0, t1}) {
    const float tf = float(t);
    if (tf > tmin && tf < tmax) {
      tHit = tf;
      return true;
    }
  }
  return false;
}

SurfaceHit Sphere::surface(const Ray& ray, float tHit, bool parametric) const {
  SurfaceHit h;
  // Hit relative to the centre, in double, from the root nearest the float tHit (re-solved: the float
  // tHit itself is only good to eps |o - c| along the ray); a grazing ray whose double discriminant
  // is negative takes its closest approach.
  const double f[3] = {double(ray.o.x) - center_.x, double(ray.o.y) - center_.y, double(ray.o.z) - center_.z};
  const double d[3] = {ray.d.x, ray.d.y, ray.d.z};
  double t0, t1, t = tHit;
  if (sphereRoots(f, d, radius_, t0, t1)) {
    t = std::fabs(t0 - tHit) <= std::fabs(t1 - tHit) ? t0 : t1;
  } else {
    const double a = dot3(d, d);
    if (a > 0.0 && std::isfinite(a)) t = -dot3(f, d) / a;
  }
  double ld[3] = {f[0] + t * d[0], f[1] + t * d[1], f[2] + t * d[2]};
  const double len = std::sqrt(dot3(ld, ld));
  // Reproject onto the sphere; a degenerate hit (at the centre) falls back to the north pole.
  if (len > 0.0 && std::isfinite(len)) {
    for (double& x : ld) x *= double(radius_) / len;
  } else {
    ld[0] = 0.0, ld[1] = radius_, ld[2] = 0.0;
  }
  // Built whole, not h.p[i] = ... (h.p read back at once as a vector waits for scalar stores).
  h.p = Vec3(float(double(center_.x) + ld[0]), float(double(center_.y) + ld[1]), float(double(center_.z) + ld[2]));
  const Vec3 local{float(ld[0]), float(ld[1]), float(ld[2])};
  // p is on the sphere to double rounding and rounded once to float: half an ulp per coordinate
  // (gamma1 |p|), plus a relative 1e-12 of the summands for the double-precision residue.
  h.pError = abs(h.p) * gammaBound(1) + (abs(center_) + abs(local)) * 1e-12f;
  const double inv = 1.0 / double(radius_);
  h.ng = safeNormalize(Vec3(float(ld[0] * inv), float(ld[1] * inv), float(ld[2] * inv)), Vec3(0.0f, 1.0f, 0.0f));
  h.ns = h.ng;
  if (!parametric) return h;

  // Spherical coordinates about +y: theta from +y, phi = atan2(z, x) in [0, 2 pi).
  const float cosTheta = std::clamp(float(ld[1] * inv), -1.0f, 1.0f);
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
