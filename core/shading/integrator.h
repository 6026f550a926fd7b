#pragma once
// The Whitted integrator of the scene format (docs/scene-format.md, "materials"):
//   L = (1 - r - t) direct + r L(mirror) + t L(refracted),
// with exact Fresnel when asked, total internal reflection, transparent shadows (product of the
// transmit weights crossed) and area lights sampled light_samples times per shading point.
#include <cstdint>

#include "core/render/ratio_estimator.h"
#include "core/render/sampler.h"
#include "core/scene/prepared_scene.h"

namespace specula {

struct TraceStats {
  uint64_t rays = 0;  // every ray handed to Embree: camera, shadow and secondary
};

class Integrator {
 public:
  explicit Integrator(const PreparedScene& scene) : scene_(scene) {}
  // Radiance along a camera ray. ratio: where the ratio estimator's terms of the sample go
  // (render.direct_estimator "ratio"; ratio_estimator.h), else null.
  Color radiance(const Ray& ray, const PixelSampler& sampler, TraceStats& stats, RatioTerms* ratio = nullptr) const;
  // The same for a camera ray already traced (in a packet): its closest hit, or null for a miss.
  Color radiance(const Ray& ray, const HitRecord* hit, const PixelSampler& sampler, TraceStats& stats,
                 RatioTerms* ratio = nullptr) const;

 private:
  struct Shading;  // the hit being shaded, oriented towards the viewer
  // weight: the product of the reflect and transmit weights that lead here (what the pixel takes
  // of this ray's radiance). leaving: the hit the ray starts from (EmbreeScene::intersect).
  Color trace(const Ray& ray, RayKind kind, int depth, float weight, uint32_t pathId,
              const PixelSampler& sampler, TraceStats& stats, RatioTerms* ratio,
              const HitRecord* leaving) const;
  Color shade(const Ray& ray, const HitRecord* hit, int depth, float weight, uint32_t pathId,
              const PixelSampler& sampler, TraceStats& stats, RatioTerms* ratio) const;
  // Where the shading point's shadow rays start: the hit, or on a smooth mesh the hit lifted
  // towards the surface the normals describe (SurfaceHit::shadowLift, on the viewer's side).
  static void setShadowOrigin(Shading& sh, bool outside);
  // ratio: adds the terms of this shading point's diffuse light, the pixel taking `weight` of it.
  Color direct(const Shading& sh, uint32_t pathId, const PixelSampler& sampler, TraceStats& stats, float weight,
               RatioTerms* ratio) const;
  // Fraction of light that reaches the shading point from infinitely far along the unit `wi`.
  float visibilityAlong(const Shading& sh, Vec3 wi, TraceStats& stats) const;
  // Fraction of light that reaches the shading point from `target` (a point on a light).
  float visibilityTo(const Shading& sh, Vec3 target, TraceStats& stats) const;
  // Fraction of light that passes along the ray for t in [0, tmax], the ray leaving `leaving`.
  float visibility(const Ray& ray, float tmax, const HitRecord& leaving, TraceStats& stats) const;
  // The same through transparent surfaces. The ray comes in registers: as a struct passed in memory
  // it was read back with wide loads over the caller's narrow stores, which stall (docs/performance.md).
  float transmittance(Vec3 origin, Vec3 direction, float tmax, const HitRecord& leaving, TraceStats& stats) const;

  const PreparedScene& scene_;
};

}  // namespace specula
