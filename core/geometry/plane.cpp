// Infinite plane: finite bounds for Embree, double-precision intersection, hit snapped onto the plane.
#include "core/geometry/plane.h"

#include <cmath>

namespace specula {

namespace {

inline double dotD(Vec3 a, Vec3 b) {
  return double(a.x) * b.x + double(a.y) * b.y + double(a.z) * b.z;
}

// Default tangent: the world axis least aligned with n, made orthogonal to n and normalised.
Vec3 defaultUAxis(Vec3 n) {
  const Vec3 an = abs(n);
  Vec3 e(1.0f, 0.0f, 0.0f);
  if (an.y < an.x && an.y <= an.z) e = Vec3(0.0f, 1.0f, 0.0f);
  else if (an.z < an.x && an.z < an.y) e = Vec3(0.0f, 0.0f, 1.0f);
  return safeNormalize(e - n * dot(n, e), Vec3(1.0f, 0.0f, 0.0f));
}

constexpr float kPlaneExtent = 1e17f;  // Embree rejects bounds beyond about 1.8e18

}  // namespace

Plane::Plane(Vec3 point, Vec3 normal, Vec3 uAxis, Vec2 uvScale) : point_(point), uvScale_(uvScale) {
  // Normalise in double so tiny or huge (but finite) normals work; unusable ones fall back to +y.
  const double l2 = dotD(normal, normal);
  if (isFinite(normal) && l2 > 0.0 && std::isfinite(l2)) {
    rawN_ = normal;
  } else {
    rawN_ = Vec3(0.0f, 1.0f, 0.0f);
  }
  invLenN_ = 1.0 / std::sqrt(dotD(rawN_, rawN_));
  n_ = Vec3(float(rawN_.x * invLenN_), float(rawN_.y * invLenN_), float(rawN_.z * invLenN_));
  kd_ = dotD(rawN_, point_);
  k_ = float(kd_ * invLenN_);

  u_ = Vec3(0.0f);
  const float uMax = maxComponent(abs(uAxis));
  if (isFinite(uAxis) && uMax > 0.0f) {
    const Vec3 ua = uAxis / uMax;  // scale-free, so huge or tiny axes work
    const Vec3 proj = ua - n_ * dot(ua, n_);
    // Reject an axis (nearly) parallel to the normal: the projection is mostly rounding noise.
    if (lengthSquared(proj) > 1e-10f * lengthSquared(ua)) u_ = normalize(proj);
  }
  if (u_ == Vec3(0.0f)) u_ = defaultUAxis(n_);
  v_ = safeNormalize(cross(n_, u_), Vec3(0.0f, 0.0f, 1.0f));
}

Bounds3 Plane::bounds() const {
  Bounds3 b;
  b.lo = Vec3(-kPlaneExtent);
  b.hi = Vec3(kPlaneExtent);
  // An exactly axis-aligned normal: every point of the plane has that coordinate = point's.
  int axis = -1, zeros = 0;
  for (int i = 0; i < 3; ++i) {
    if (rawN_[i] == 0.0f) ++zeros;
    else axis = i;
  }
  if (zeros == 2) {
    const float c = point_[axis];
    const float m = std::max(1e-3f * std::fabs(c), 1e-6f);
    b.lo[axis] = c - m;
    b.hi[axis] = c + m;
  }
  return b;
}

bool Plane::intersect(const Ray& ray, float tmin, float tmax, float& tHit) const {
  const double denom = dotD(rawN_, ray.d);
  if (denom == 0.0 || !std::isfinite(denom)) return false;
  const double t = (kd_ - dotD(rawN_, ray.o)) / denom;
  if (!std::isfinite(t)) return false;
  const float tf = float(t);
  if (!(tf > tmin && tf < tmax)) return false;
  tHit = tf;
  return true;
}

SurfaceHit Plane::surface(const Ray& ray, float tHit) const {
  SurfaceHit h;
  // Hit in double, snapped onto the plane, rounded once: the error is the final rounding only.
  double p[3];
  for (int i = 0; i < 3; ++i) p[i] = double(ray.o[i]) + double(tHit) * ray.d[i];
  const double dist = (double(rawN_.x) * p[0] + double(rawN_.y) * p[1] + double(rawN_.z) * p[2] - kd_) * invLenN_;
  for (int i = 0; i < 3; ++i) p[i] -= double(rawN_[i]) * invLenN_ * dist;
  h.p = Vec3(float(p[0]), float(p[1]), float(p[2]));
  h.pError = abs(h.p) * gammaBound(3);
  h.ng = n_;
  h.ns = n_;
  const double rel[3] = {p[0] - point_.x, p[1] - point_.y, p[2] - point_.z};
  const double du = rel[0] * u_.x + rel[1] * u_.y + rel[2] * u_.z;
  const double dv = rel[0] * v_.x + rel[1] * v_.y + rel[2] * v_.z;
  h.uv = Vec2(float(du * uvScale_.x), float(dv * uvScale_.y));
  h.dpdu = uvScale_.x != 0.0f ? u_ / uvScale_.x : Vec3(0.0f);
  h.dpdv = uvScale_.y != 0.0f ? v_ / uvScale_.y : Vec3(0.0f);
  h.hasUV = true;
  return h;
}

}  // namespace specula
