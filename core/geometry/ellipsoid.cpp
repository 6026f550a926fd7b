// Ellipsoid: the ray goes to the unit-sphere frame through M^-1 (unnormalised, so t is unchanged),
// meets the unit sphere with the stable quadratic, and the hit is reprojected and mapped back.
// Everything runs in double (see ellipsoid.h): thin needles and pancakes stay self-consistent.
#include "core/geometry/ellipsoid.h"

#include <cmath>

#include "core/geometry/sphere_roots.h"

namespace specula {

namespace {

constexpr double kTwoPiD = 6.283185307179586476925286766559;
constexpr double kPiD = 3.141592653589793238462643383279;

}  // namespace

Ellipsoid::Ellipsoid(Vec3 center, Vec3 axis0, Vec3 axis1, Vec3 axis2) : center_(center) {
  axis_[0] = axis0;
  axis_[1] = axis1;
  axis_[2] = axis2;
  for (int i = 0; i < 3; ++i) {
    const float l2 = lengthSquared(axis_[i]);
    invAxis_[i] = (l2 > 0.0f) ? axis_[i] / l2 : Vec3(0.0f);
  }
  // Exact-to-double inverse of M (columns = axes): rows of M^-1 are cross products of columns / det.
  const double c[3][3] = {{axis0.x, axis0.y, axis0.z}, {axis1.x, axis1.y, axis1.z}, {axis2.x, axis2.y, axis2.z}};
  auto crossD = [](const double a[3], const double b[3], double* o) {
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
  };
  crossD(c[1], c[2], inv_[0]);
  crossD(c[2], c[0], inv_[1]);
  crossD(c[0], c[1], inv_[2]);
  const double det = dot3(c[0], inv_[0]);
  valid_ = det != 0.0 && std::isfinite(det);
  for (auto& row : inv_)
    for (double& x : row) x = valid_ ? x / det : 0.0;
  if (valid_)
    for (auto& row : inv_)
      for (double x : row) valid_ = valid_ && std::isfinite(x);
}

Bounds3 Ellipsoid::bounds() const {
  // Support of the ellipsoid along world axis j: |M^T e_j| = sqrt(sum_i a_i[j]^2).
  Vec3 half;
  for (int j = 0; j < 3; ++j) {
    const double s = double(axis_[0][j]) * axis_[0][j] + double(axis_[1][j]) * axis_[1][j] +
                     double(axis_[2][j]) * axis_[2][j];
    half[j] = float(std::sqrt(s));
  }
  half = half * (1.0f + 8.0f * gammaBound(1)) + abs(center_) * gammaBound(2);
  Bounds3 b;
  b.lo = center_ - half;
  b.hi = center_ + half;
  return b;
}

bool Ellipsoid::localRoots(const Ray& ray, double f[3], double d[3], double& t0, double& t1) const {
  if (!valid_) return false;
  const double fw[3] = {double(ray.o.x) - center_.x, double(ray.o.y) - center_.y, double(ray.o.z) - center_.z};
  const double dw[3] = {ray.d.x, ray.d.y, ray.d.z};
  toLocalD(fw, f);
  toLocalD(dw, d);
  return sphereRoots(f, d, 1.0, t0, t1);
}

bool Ellipsoid::intersect(const Ray& ray, float tmin, float tmax, float& tHit) const {
  double f[3], d[3], t0, t1;
  if (!localRoots(ray, f, d, t0, t1)) return false;
  for (double t : {t0, t1}) {
    const float tf = float(t);
    if (tf > tmin && tf < tmax) {
      tHit = tf;
      return true;
    }
  }
  return false;
}

SurfaceHit Ellipsoid::surface(const Ray& ray, float tHit, bool parametric) const {
  SurfaceHit h;
  // Local hit on the unit sphere from the double root nearest the float tHit, reprojected (in
  // double). Re-solving matters far away: f + tHit d with the float tHit is only good to about
  // eps |o - c| along the ray, which tilts the normal by eps D / (axis) (sphere_scale_test, for the
  // sphere). A grazing ray whose double discriminant is negative takes its closest approach.
  double f[3], d[3], t0, t1, t = tHit;
  double pl[3];
  if (localRoots(ray, f, d, t0, t1)) {
    t = std::fabs(t0 - tHit) <= std::fabs(t1 - tHit) ? t0 : t1;
  } else if (valid_) {
    const double a = dot3(d, d);
    if (a > 0.0 && std::isfinite(a)) t = -dot3(f, d) / a;
  }
  if (valid_) {
    for (int i = 0; i < 3; ++i) pl[i] = f[i] + t * d[i];
  } else {
    pl[0] = 0.0, pl[1] = 1.0, pl[2] = 0.0;
  }
  const double len = std::sqrt(dot3(pl, pl));
  if (len > 0.0 && std::isfinite(len)) {
    for (double& x : pl) x /= len;
  } else {
    pl[0] = 0.0, pl[1] = 1.0, pl[2] = 0.0;
  }
  double p[3], n[3];
  for (int j = 0; j < 3; ++j) {
    p[j] = double(center_[j]) + axis_[0][j] * pl[0] + axis_[1][j] * pl[1] + axis_[2][j] * pl[2];
    n[j] = inv_[0][j] * pl[0] + inv_[1][j] * pl[1] + inv_[2][j] * pl[2];  // M^-T p'
  }
  h.p = Vec3(float(p[0]), float(p[1]), float(p[2]));
  // p is exact to double rounding on the ellipsoid and then rounded once to float: half an ulp per
  // coordinate, plus a margin for the double-precision terms (relative 1e-12 of the summands).
  // Tighter than gamma7 (|c| + sum |a_i p'_i|), which matters where a needle's tip is thinner than
  // that box.
  const Vec3 plf{float(pl[0]), float(pl[1]), float(pl[2])};
  h.pError = abs(h.p) * gammaBound(2) +
             (abs(center_) + abs(axis_[0] * plf.x) + abs(axis_[1] * plf.y) + abs(axis_[2] * plf.z)) * 1e-12f;
  const double nl = std::sqrt(dot3(n, n));
  h.ng = (nl > 0.0 && std::isfinite(nl)) ? Vec3(float(n[0] / nl), float(n[1] / nl), float(n[2] / nl))
                                         : safeNormalize(h.p - center_, Vec3(0.0f, 1.0f, 0.0f));
  h.ns = h.ng;
  if (!parametric) return h;

  // uv as the unit sphere in the local frame: theta from local +y (axis 1), phi = atan2(z', x').
  const double theta = std::acos(std::clamp(pl[1], -1.0, 1.0));
  double phi = std::atan2(pl[2], pl[0]);
  if (phi < 0.0) phi += kTwoPiD;
  float u = float(phi / kTwoPiD);
  if (u >= 1.0f) u = 0.0f;
  h.uv = Vec2(u, float(theta / kPiD));
  h.hasUV = true;

  // dp/du = M (2 pi dS/dphi), dp/dv = M (pi dS/dtheta), S the unit-sphere parametrisation.
  const double rho = std::sqrt(pl[0] * pl[0] + pl[2] * pl[2]);
  double cosPhi = 1.0, sinPhi = 0.0;
  if (rho > 0.0) {
    cosPhi = pl[0] / rho;
    sinPhi = pl[2] / rho;
  }
  const double du[3] = {-pl[2] * kTwoPiD, 0.0, pl[0] * kTwoPiD};
  const double dv[3] = {pl[1] * cosPhi * kPiD, -rho * kPiD, pl[1] * sinPhi * kPiD};
  for (int j = 0; j < 3; ++j) {
    h.dpdu[j] = float(axis_[0][j] * du[0] + axis_[1][j] * du[1] + axis_[2][j] * du[2]);
    h.dpdv[j] = float(axis_[0][j] * dv[0] + axis_[1][j] * dv[1] + axis_[2][j] * dv[2]);
  }
  return h;
}

}  // namespace specula
