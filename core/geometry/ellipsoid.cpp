// Ellipsoid: the ray goes to the unit-sphere frame through M^-1 (unnormalised, so t is unchanged),
// meets the unit sphere with the stable quadratic, and the hit is reprojected and mapped back.
#include "core/geometry/ellipsoid.h"

#include <cmath>

namespace specula {

namespace {

constexpr float kTwoPi = 2.0f * kPi;

}  // namespace

Ellipsoid::Ellipsoid(Vec3 center, Vec3 axis0, Vec3 axis1, Vec3 axis2) : center_(center) {
  axis_[0] = axis0;
  axis_[1] = axis1;
  axis_[2] = axis2;
  for (int i = 0; i < 3; ++i) {
    const float l2 = lengthSquared(axis_[i]);
    invAxis_[i] = (l2 > 0.0f) ? axis_[i] / l2 : Vec3(0.0f);
  }
}

Bounds3 Ellipsoid::bounds() const {
  // Support of the ellipsoid along world axis j: |M^T e_j| = sqrt(sum_i a_i[j]^2).
  Vec3 half;
  for (int j = 0; j < 3; ++j) {
    const float s = axis_[0][j] * axis_[0][j] + axis_[1][j] * axis_[1][j] + axis_[2][j] * axis_[2][j];
    half[j] = std::sqrt(s);
  }
  half = half * (1.0f + 8.0f * gammaBound(1)) + abs(center_) * gammaBound(2);
  Bounds3 b;
  b.lo = center_ - half;
  b.hi = center_ + half;
  return b;
}

bool Ellipsoid::intersect(const Ray& ray, float tmin, float tmax, float& tHit) const {
  const Vec3 fw = ray.o - center_;
  const Vec3 f = toLocal(fw);
  const Vec3 d = toLocal(ray.d);
  const float a = dot(d, d);
  if (!(a > 0.0f) || !std::isfinite(a)) return false;
  const float bp = dot(f, d);
  const float c = dot(f, f) - 1.0f;
  // Stable discriminant as for the sphere: perpendicular-distance form outside, b'^2 - a c
  // (no cancellation, never negative) from inside.
  float disc;
  if (c < 0.0f) {
    disc = bp * bp - a * c;
  } else {
    const Vec3 perp = f - d * (bp / a);
    const float len = length(perp);
    disc = a * (1.0f - len) * (1.0f + len);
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

SurfaceHit Ellipsoid::surface(const Ray& ray, float tHit) const {
  SurfaceHit h;
  // Local hit on the unit sphere, reprojected.
  Vec3 pl = toLocal(ray.o - center_) + toLocal(ray.d) * tHit;
  const float len = length(pl);
  pl = (len > 0.0f && std::isfinite(len)) ? pl / len : Vec3(0.0f, 1.0f, 0.0f);
  const Vec3 t0 = axis_[0] * pl.x, t1 = axis_[1] * pl.y, t2 = axis_[2] * pl.z;
  h.p = center_ + t0 + t1 + t2;
  h.pError = (abs(center_) + abs(t0) + abs(t1) + abs(t2)) * gammaBound(7);
  // Normal = M^-T p' = sum_i p'_i a_i / |a_i|^2.
  const Vec3 n = invAxis_[0] * pl.x + invAxis_[1] * pl.y + invAxis_[2] * pl.z;
  h.ng = safeNormalize(n, safeNormalize(h.p - center_, Vec3(0.0f, 1.0f, 0.0f)));
  h.ns = h.ng;

  const float cosTheta = std::clamp(pl.y, -1.0f, 1.0f);
  const float theta = std::acos(cosTheta);
  float phi = std::atan2(pl.z, pl.x);
  if (phi < 0.0f) phi += kTwoPi;
  if (phi >= kTwoPi) phi = 0.0f;
  h.uv = Vec2(phi / kTwoPi, theta / kPi);
  h.hasUV = true;

  const float rho = std::sqrt(pl.x * pl.x + pl.z * pl.z);
  float cosPhi = 1.0f, sinPhi = 0.0f;
  if (rho > 0.0f) {
    cosPhi = pl.x / rho;
    sinPhi = pl.z / rho;
  }
  const Vec3 du = Vec3(-pl.z, 0.0f, pl.x) * kTwoPi;
  const Vec3 dv = Vec3(pl.y * cosPhi, -rho, pl.y * sinPhi) * kPi;
  h.dpdu = toWorld(du);
  h.dpdv = toWorld(dv);
  return h;
}

}  // namespace specula
