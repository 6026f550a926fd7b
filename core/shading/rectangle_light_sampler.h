#pragma once
// Sampling a rectangular (parallelogram) light as seen from a shading point x.
// Solid angle: uniform over the spherical rectangle (Urena, Fajardo, King, EGSR 2013), weight
// = solid angle, so an unoccluded light has nearly no variance. Area: uniform over the surface,
// weight = A cos_l / d^2. Parallelograms, tiny solid angles (< 1e-3 sr) and points very close to
// the light's plane use area sampling, where the spherical construction loses precision.
#include <cmath>

#include "core/geometry/rectangle.h"

namespace specula {

// Uniformly in solid angle (Urena et al. 2013; falls back to area sampling for parallelograms and
// tiny or huge solid angles) or uniformly in area. The scene's "light_sampling" (an addition to
// the contract).
enum class LightSampling { SolidAngle, Area };

class RectangleLightSampler {
 public:
  // Inline up to the strategy: with area sampling (and where x is not lit) that is all the set-up
  // there is, and it runs at every shading point.
  RectangleLightSampler(const Rectangle& light, bool twoSided, Vec3 x, LightSampling strategy)
      : light_(light), x_(x), twoSided_(twoSided) {
    const Vec3 c = light.corner(), n = light.normal();
    // > 0: x is on the emitting side; in double, so that the side is right however near the plane.
    const double side = -((double(c.x) - x.x) * n.x + (double(c.y) - x.y) * n.y + (double(c.z) - x.z) * n.z);
    lit_ = twoSided ? side != 0.0 : side > 0.0;
    if (lit_ && strategy == LightSampling::SolidAngle) setUpSolidAngle(side);
  }
  // False when x cannot receive light from it (behind a one-sided light, or in its plane).
  bool lit() const { return lit_; }
  bool usesSolidAngle() const { return solidAngleMode_; }
  double solidAngle() const { return solidAngle_; }  // exact, valid when usesSolidAngle()
  // Point y on the light for u in [0,1)^2, the unit direction wi from x towards it, and its weight:
  // the estimator is f L V cos_x * weight. Returns false (weight 0) for samples that carry no light.
  bool sample(Vec2 u, Vec3& y, Vec3& wi, float& weight) const {
    if (!lit_) return false;
    return solidAngleMode_ ? sampleSolidAngle(u, y, wi, weight) : sampleArea(u, y, wi, weight);
  }

 private:
  void setUpSolidAngle(double side);  // solidAngleMode_ and the spherical rectangle, where it is sound
  bool sampleArea(Vec2 u, Vec3& y, Vec3& wi, float& weight) const {
    y = light_.pointAt(u.x, u.y);
    const Vec3 toLight = y - x_;
    const float d2 = lengthSquared(toLight);
    if (!(d2 > 0.0f)) return false;
    const float d = std::sqrt(d2);
    float cosL = -dot(toLight, light_.normal()) / d;
    if (twoSided_) cosL = std::fabs(cosL);
    if (!(cosL > 0.0f)) return false;  // also where d2 overflowed
    wi = toLight / d;  // safeNormalize(toLight) bit for bit: d2 is positive and finite here
    weight = cosL * light_.area() / d2;
    return std::isfinite(weight);
  }
  bool sampleSolidAngle(Vec2 u, Vec3& y, Vec3& wi, float& weight) const;  // either precision, then wi
  bool sampleSolidAngleDouble(Vec2 u, Vec3& y, float& weight) const;
  bool sampleSolidAngleFloat(Vec2 u, Vec3& y, float& weight) const;  // large solid angles

  const Rectangle& light_;
  Vec3 x_;
  bool twoSided_;
  bool lit_ = false;
  bool solidAngleMode_ = false;
  // Spherical rectangle in the local frame (ex, ey, ez) at x, all in double.
  double ex_[3], ey_[3], ez_[3];
  double x0_, x1_, y0_, y1_, z0_;
  double b0_, b1_, k_, z0sq_ = 0, oneMinusB0sq_ = 0;
  double solidAngle_ = 0;
  struct {
    float omega, sinK, cosK, b0, b1, oneMinusB0sq, x0, x1, y0, y1, z0, z0sq;
  } f_{};
};

}  // namespace specula
