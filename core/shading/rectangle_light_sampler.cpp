#include "core/shading/rectangle_light_sampler.h"

#include <algorithm>
#include <cmath>

namespace specula {
namespace {

constexpr double kMinSolidAngle = 1e-3;  // below: area sampling is as good and better conditioned
constexpr double kTwoPi = 6.283185307179586;
// From this solid angle up, samples are drawn in single precision (sampleSolidAngleFloat): the
// inverse CDF then stays within 1e-5 of the double-precision one in u (measured by
// rectangle_light_sampler_test over 20k random configurations), far below any stratum width.
constexpr double kFloatSolidAngle = 0.05;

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

void RectangleLightSampler::setUpSolidAngle(double side) {
  const Rectangle& light = light_;
  const Vec3 x = x_;
  const D3 eu = d3(light.edgeU()), ev = d3(light.edgeV());
  const D3 d = {double(light.corner().x) - x.x, double(light.corner().y) - x.y, double(light.corner().z) - x.z};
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

  // Normals of the four planes through x and each edge (n0: y = y0 edge, n1: x = x1, n2: y = y1,
  // n3: x = x0), in closed form: n0 = (0, z0, -y0), n1 = (-z0, 0, x1), n2 = (0, -z0, y1),
  // n3 = (z0, 0, -x0), each over its length. Consecutive normals share only their z component in
  // the dot product, so the interior angles are g_i = acos(-n_i.z n_(i+1).z).
  const double zz = z0_ * z0_;
  const double n0z = -y0_ / std::sqrt(zz + y0_ * y0_), n1z = x1_ / std::sqrt(zz + x1_ * x1_);
  const double n2z = y1_ / std::sqrt(zz + y1_ * y1_), n3z = -x0_ / std::sqrt(zz + x0_ * x0_);
  auto angle = [](double c) { return std::acos(std::clamp(c, -1.0, 1.0)); };
  const double g0 = angle(-n0z * n1z), g1 = angle(-n1z * n2z), g2 = angle(-n2z * n3z), g3 = angle(-n3z * n0z);
  b0_ = n0z;
  b1_ = n2z;
  z0sq_ = zz;
  oneMinusB0sq_ = zz / (zz + y0_ * y0_);
  k_ = kTwoPi - g2 - g3;
  solidAngle_ = g0 + g1 - k_;
  solidAngleMode_ = solidAngle_ >= kMinSolidAngle && std::isfinite(solidAngle_);
  // Single-precision copies for sampleSolidAngleFloat; au = k + u Omega is rotated from (sin k,
  // cos k) so that the small angle u Omega keeps its full relative precision.
  f_ = {float(solidAngle_), float(std::sin(k_)), float(std::cos(k_)), float(b0_), float(b1_), float(oneMinusB0sq_),
        float(x0_), float(x1_), float(y0_), float(y1_), float(z0_), float(z0sq_)};
}

bool RectangleLightSampler::sampleSolidAngle(Vec2 u, Vec3& y, Vec3& wi, float& weight) const {
  const bool drawn =
      solidAngle_ >= kFloatSolidAngle ? sampleSolidAngleFloat(u, y, weight) : sampleSolidAngleDouble(u, y, weight);
  wi = safeNormalize(y - x_, Vec3(0.0f));
  return drawn;
}

bool RectangleLightSampler::sampleSolidAngleDouble(Vec2 u, Vec3& y, float& weight) const {
  // Invert the solid angle along x: find the plane through x that cuts off a fraction u.x of it.
  // The paper's cu = sign(fu) / sqrt(fu^2 + b0^2) with fu = (cos(au) b0 - b1) / sin(au), then
  // xu = -cu z0 / sqrt(1 - cu^2), folds into xu = -z0 sin(au) sign(A) / sqrt(A^2 - (1 - b0^2) sin^2)
  // with A = cos(au) b0 - b1 and 1 - b0^2 = z0^2 / (z0^2 + y0^2) precomputed: one square root and
  // one division on the dependency chain instead of two of each, and no cancellation in 1 - cu^2.
  const double au = double(u.x) * solidAngle_ + k_;
  const double sinAu = std::sin(au), cosAu = std::cos(au);  // one sincos
  const double a = cosAu * b0_ - b1_;
  const double q = a * a - oneMinusB0sq_ * sinAu * sinAu;
  double xu = q > 0.0 ? -(z0_ * sinAu) * std::copysign(1.0, a) / std::sqrt(q) : (a * sinAu > 0.0 ? x0_ : x1_);
  xu = std::clamp(xu, x0_, x1_);
  // Then uniformly in the solid angle of the strip at xu, along y.
  const double dd2 = xu * xu + z0sq_;
  const double h0 = y0_ / std::sqrt(dd2 + y0_ * y0_);
  const double h1 = y1_ / std::sqrt(dd2 + y1_ * y1_);
  const double hv = h0 + double(u.y) * (h1 - h0), hv2 = hv * hv;
  const double yv = hv2 < 1.0 - 1e-12 ? hv * std::sqrt(dd2 / (1.0 - hv2)) : y1_;
  const double lx = xu, ly = std::clamp(yv, y0_, y1_), lz = z0_;
  y = Vec3(float(x_.x + lx * ex_[0] + ly * ey_[0] + lz * ez_[0]), float(x_.y + lx * ex_[1] + ly * ey_[1] + lz * ez_[1]),
           float(x_.z + lx * ex_[2] + ly * ey_[2] + lz * ez_[2]));
  weight = float(solidAngle_);
  return true;
}


bool RectangleLightSampler::sampleSolidAngleFloat(Vec2 u, Vec3& y, float& weight) const {
  // sampleSolidAngle in single precision (same steps; see there).
  const float t = u.x * f_.omega;
  const float st = std::sin(t), ct = std::cos(t);  // one sincosf
  const float sinAu = f_.sinK * ct + f_.cosK * st, cosAu = f_.cosK * ct - f_.sinK * st;
  const float a = cosAu * f_.b0 - f_.b1;
  const float q = a * a - f_.oneMinusB0sq * sinAu * sinAu;
  float xu = q > 0.0f ? -(f_.z0 * sinAu) * std::copysign(1.0f, a) / std::sqrt(q) : (a * sinAu > 0.0f ? f_.x0 : f_.x1);
  xu = std::clamp(xu, f_.x0, f_.x1);
  const float dd2 = xu * xu + f_.z0sq;
  const float h0 = f_.y0 / std::sqrt(dd2 + f_.y0 * f_.y0);
  const float h1 = f_.y1 / std::sqrt(dd2 + f_.y1 * f_.y1);
  const float hv = h0 + u.y * (h1 - h0), hv2 = hv * hv;
  const float yv = hv2 < 1.0f - 1e-7f ? hv * std::sqrt(dd2 / (1.0f - hv2)) : f_.y1;
  const float lx = xu, ly = std::clamp(yv, f_.y0, f_.y1), lz = f_.z0;
  y = Vec3(float(x_.x + lx * ex_[0] + ly * ey_[0] + lz * ez_[0]), float(x_.y + lx * ex_[1] + ly * ey_[1] + lz * ez_[1]),
           float(x_.z + lx * ex_[2] + ly * ey_[2] + lz * ez_[2]));
  weight = f_.omega;
  return true;
}

}  // namespace specula
