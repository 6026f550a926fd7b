#pragma once
// Sampling a rectangular (parallelogram) light as seen from a shading point x.
// Solid angle: uniform over the spherical rectangle (Urena, Fajardo, King, EGSR 2013), weight
// = solid angle, so an unoccluded light has nearly no variance. Area: uniform over the surface,
// weight = A cos_l / d^2. Parallelograms, tiny solid angles (< 1e-3 sr) and points very close to
// the light's plane use area sampling, where the spherical construction loses precision.
#include "core/geometry/rectangle.h"

namespace specula {

// Uniformly in solid angle (Urena et al. 2013; falls back to area sampling for parallelograms and
// tiny or huge solid angles) or uniformly in area. The scene's "light_sampling" (an addition to
// the contract).
enum class LightSampling { SolidAngle, Area };

class RectangleLightSampler {
 public:
  RectangleLightSampler(const Rectangle& light, bool twoSided, Vec3 x, LightSampling strategy);
  // False when x cannot receive light from it (behind a one-sided light, or in its plane).
  bool lit() const { return lit_; }
  bool usesSolidAngle() const { return solidAngleMode_; }
  double solidAngle() const { return solidAngle_; }  // exact, valid when usesSolidAngle()
  // Point y on the light for u in [0,1)^2 and its weight: the estimator is f L V cos_x * weight.
  // Returns false (weight 0) for samples that carry no light.
  bool sample(Vec2 u, Vec3& y, float& weight) const;

 private:
  bool sampleArea(Vec2 u, Vec3& y, float& weight) const;
  bool sampleSolidAngle(Vec2 u, Vec3& y, float& weight) const;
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
