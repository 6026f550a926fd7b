// Infinite plane: finite bounds for Embree, double-precision intersection, hit snapped onto the plane.
#include "core/geometry/plane.h"

#include <cmath>

namespace specula {

namespace {

inline double dotD(Vec3 a, Vec3 b) {
  return double(a.x) * b.x + double(a.y) * b.y + double(a.z) * b.z;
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

  // Tangent frame in double from the double unit normal, so dp/du is exact to float rounding
  // even when u_axis is nearly parallel to the normal.
  const double nd[3] = {rawN_.x * invLenN_, rawN_.y * invLenN_, rawN_.z * invLenN_};
  auto frameAxis = [&](const double a[3], double out[3]) {
    const double k = a[0] * nd[0] + a[1] * nd[1] + a[2] * nd[2];
    for (int i = 0; i < 3; ++i) out[i] = a[i] - k * nd[i];
    const double l = std::sqrt(out[0] * out[0] + out[1] * out[1] + out[2] * out[2]);
    const double la = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    if (!(l > 1e-9 * la) || !std::isfinite(l)) return false;  // (nearly) parallel to n: unusable
    for (int i = 0; i < 3; ++i) out[i] /= l;
    return true;
  };
  double ud[3];
  const double ua[3] = {uAxis.x, uAxis.y, uAxis.z};
  if (!(isFinite(uAxis) && maxComponent(abs(uAxis)) > 0.0f && frameAxis(ua, ud))) {
    // Default: the world axis least aligned with n (ties to the earlier axis).
    const Vec3 an = abs(n_);
    const int axis = (an.x <= an.y && an.x <= an.z) ? 0 : (an.y <= an.z ? 1 : 2);
    double e[3] = {0.0, 0.0, 0.0};
    e[axis] = 1.0;
    frameAxis(e, ud);
  }
  const double vd[3] = {nd[1] * ud[2] - nd[2] * ud[1], nd[2] * ud[0] - nd[0] * ud[2], nd[0] * ud[1] - nd[1] * ud[0]};
  u_ = Vec3(float(ud[0]), float(ud[1]), float(ud[2]));
  v_ = Vec3(float(vd[0]), float(vd[1]), float(vd[2]));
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

SurfaceHit Plane::surface(const Ray& ray, float tHit, bool) const {  // uv is cheap here: always
  SurfaceHit h;
  // Hit in double, snapped onto the plane, rounded once: the error is the final rounding only.
  double p[3];
  for (int i = 0; i < 3; ++i) p[i] = double(ray.o[i]) + double(tHit) * ray.d[i];
  const double dist = (double(rawN_.x) * p[0] + double(rawN_.y) * p[1] + double(rawN_.z) * p[2] - kd_) * invLenN_;
  for (int i = 0; i < 3; ++i) p[i] -= double(rawN_[i]) * invLenN_ * dist;
  h.p = Vec3(float(p[0]), float(p[1]), float(p[2]));
  // Half an ulp per coordinate from the single rounding (gamma1 |p|: a rounding to nearest is off by
  // at most 2^-24 of the value), plus the double-precision residue of the solve and the snap
  // (relative 1e-12 of the magnitudes involved). It was gamma3 |p|: a margin that tripled the ray
  // offsets far from the origin (5.7 ulp measured, now 2.4: tests/robustness/surface_origin_test).
  h.pError = abs(h.p) * gammaBound(1) + (abs(point_) + abs(ray.o) + abs(h.p)) * 1e-12f;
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
