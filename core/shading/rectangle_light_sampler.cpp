#include "core/shading/rectangle_light_sampler.h"

#include <algorithm>
#include <cmath>

namespace specula {
namespace {

constexpr double kMinSolidAngle = 1e-3;  // below: area sampling is as good and better conditioned
constexpr double kTwoPi = 6.283185307179586;

struct D3 {
  double x, y, z;
};
D3 d3(Vec3 v) { return {v.x, v.y, v.z}; }
double dotD(const D3& a, const D3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
D3 crossD(const D3& a, const D3& b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
D3 unitD(const D3& a) {
  const double l = std::sqrt(dotD(a, a));
  return l > 0 ? D3{a.x / l, a.y / l, a.z / l} : D3{0, 0, 0};
}

}  // namespace

RectangleLightSampler::RectangleLightSampler(const Rectangle& light, bool twoSided, Vec3 x, LightSampling strategy)
    : light_(light), x_(x), twoSided_(twoSided) {
  const D3 eu = d3(light.edgeU()), ev = d3(light.edgeV()), n = d3(light.normal());
  const D3 d = {double(light.corner().x) - x.x, double(light.corner().y) - x.y, double(light.corner().z) - x.z};
  const double side = -dotD(d, n);  // > 0: x is on the emitting side
  lit_ = twoSided ? side != 0.0 : side > 0.0;
  if (!lit_ || strategy == LightSampling::Area) return;

  const double lu = std::sqrt(dotD(eu, eu)), lv = std::sqrt(dotD(ev, ev));
  if (std::fabs(dotD(eu, ev)) > 1e-4 * lu * lv) return;  // a parallelogram: area sampling
  const double extent = std::max(lu, lv);
  if (std::fabs(side) < 1e-4 * extent) return;  // grazing the light's plane: ill-conditioned

  // Local frame: ex along edge_u, ey along edge_v, ez pointing from the light towards x.
  const D3 ex = unitD(eu), ey = unitD(ev);
  D3 ez = crossD(ex, ey);
  z0_ = dotD(d, ez);
  if (z0_ > 0) {
    ez = {-ez.x, -ez.y, -ez.z};
    z0_ = -z0_;
  }
  x0_ = dotD(d, ex);
  y0_ = dotD(d, ey);
  x1_ = x0_ + lu;
  y1_ = y0_ + lv;
  ex_[0] = ex.x; ex_[1] = ex.y; ex_[2] = ex.z;
  ey_[0] = ey.x; ey_[1] = ey.y; ey_[2] = ey.z;
  ez_[0] = ez.x; ez_[1] = ez.y; ez_[2] = ez.z;

  // Normals of the four planes through x and each edge; the interior angles give the solid angle.
  const D3 v00{x0_, y0_, z0_}, v01{x0_, y1_, z0_}, v10{x1_, y0_, z0_}, v11{x1_, y1_, z0_};
  const D3 n0 = unitD(crossD(v00, v10)), n1 = unitD(crossD(v10, v11));
  const D3 n2 = unitD(crossD(v11, v01)), n3 = unitD(crossD(v01, v00));
  auto angle = [](const D3& a, const D3& b) { return std::acos(std::clamp(-dotD(a, b), -1.0, 1.0)); };
  const double g0 = angle(n0, n1), g1 = angle(n1, n2), g2 = angle(n2, n3), g3 = angle(n3, n0);
  b0_ = n0.z;
  b1_ = n2.z;
  k_ = kTwoPi - g2 - g3;
  solidAngle_ = g0 + g1 - k_;
  solidAngleMode_ = solidAngle_ >= kMinSolidAngle && std::isfinite(solidAngle_);
}

bool RectangleLightSampler::sample(Vec2 u, Vec3& y, float& weight) const {
  if (!lit_) return false;
  return solidAngleMode_ ? sampleSolidAngle(u, y, weight) : sampleArea(u, y, weight);
}

bool RectangleLightSampler::sampleArea(Vec2 u, Vec3& y, float& weight) const {
  y = light_.pointAt(u.x, u.y);
  const Vec3 toLight = y - x_;
  const float d2 = lengthSquared(toLight);
  if (!(d2 > 0.0f)) return false;
  float cosL = -dot(toLight, light_.normal()) / std::sqrt(d2);
  if (twoSided_) cosL = std::fabs(cosL);
  if (!(cosL > 0.0f)) return false;
  weight = cosL * light_.area() / d2;
  return std::isfinite(weight);
}

bool RectangleLightSampler::sampleSolidAngle(Vec2 u, Vec3& y, float& weight) const {
  // Invert the solid angle along x: find the plane through x that cuts off a fraction u.x of it.
  const double au = double(u.x) * solidAngle_ + k_;
  const double fu = (std::cos(au) * b0_ - b1_) / std::sin(au);
  double cu = std::copysign(1.0, fu) / std::sqrt(fu * fu + b0_ * b0_);
  cu = std::clamp(cu, -1.0, 1.0);
  double xu = -(cu * z0_) / std::max(1e-300, std::sqrt(1.0 - cu * cu));
  xu = std::clamp(xu, x0_, x1_);
  // Then uniformly in the solid angle of the strip at xu, along y.
  const double dd = std::sqrt(xu * xu + z0_ * z0_);
  const double h0 = y0_ / std::sqrt(dd * dd + y0_ * y0_);
  const double h1 = y1_ / std::sqrt(dd * dd + y1_ * y1_);
  const double hv = h0 + double(u.y) * (h1 - h0), hv2 = hv * hv;
  const double yv = hv2 < 1.0 - 1e-12 ? (hv * dd) / std::sqrt(1.0 - hv2) : y1_;
  const double lx = xu, ly = std::clamp(yv, y0_, y1_), lz = z0_;
  y = Vec3(float(x_.x + lx * ex_[0] + ly * ey_[0] + lz * ez_[0]), float(x_.y + lx * ex_[1] + ly * ey_[1] + lz * ez_[1]),
           float(x_.z + lx * ex_[2] + ly * ey_[2] + lz * ez_[2]));
  weight = float(solidAngle_);
  return true;
}

}  // namespace specula
