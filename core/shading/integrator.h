#pragma once
// The Whitted integrator of the scene format (docs/scene-format.md, "materials"):
//   L = (1 - r - t) direct + r L(mirror) + t L(refracted),
// with exact Fresnel when asked, total internal reflection, transparent shadows (product of the
// transmit weights crossed) and area lights sampled light_samples times per shading point.
#include <cstdint>
#include <memory>

#include "core/render/ratio_estimator.h"
#include "core/render/sampler.h"
#include "core/scene/prepared_scene.h"

namespace specula {

struct TraceStats {
  uint64_t rays = 0;  // every ray handed to Embree: camera, shadow and secondary
};

class Integrator {
 public:
  // One per thread: radiancePacket keeps its lanes in the object.
  explicit Integrator(const PreparedScene& scene);
  ~Integrator();
  Integrator(const Integrator&) = delete;
  Integrator& operator=(const Integrator&) = delete;
  // Radiance along a camera ray. ratio: where the ratio estimator's terms of the sample go
  // (render.direct_estimator "ratio"; ratio_estimator.h), else null.
  Color radiance(const Ray& ray, const PixelSampler& sampler, TraceStats& stats, RatioTerms* ratio = nullptr) const;
  // The same for a camera ray already traced (in a packet): its closest hit, or null for a miss.
  Color radiance(const Ray& ray, const HitRecord* hit, const PixelSampler& sampler, TraceStats& stats,
                 RatioTerms* ratio = nullptr) const;
  // radiance(rays[i], hits[i], samplers[i], stats, ratio[i]) into out[i], bit for bit, for n <=
  // kPacketSize camera rays traced as one packet; where the scene lets them wait
  // (batchesShadowRays()), the shadow rays of their first hits are traced together, the lanes' j-th
  // light samples as one packet (EmbreeScene::occludedPacket). ratio[i] may be null.
  static constexpr int kPacketSize = EmbreeScene::kPacketSize;
  void radiancePacket(const Ray* rays, const HitRecord* const* hits, const PixelSampler* samplers, int n,
                      TraceStats& stats, RatioTerms* const* ratio, Color* out);
  // Scenes whose shading points take at most kMaxDeferredSamples light samples.
  static constexpr int kMaxDeferredSamples = 4;
  bool batchesShadowRays() const { return deferred_ != nullptr; }

 private:
  struct Shading;        // the hit being shaded, oriented towards the viewer
  struct LightTally;     // one light's share of a shading point's direct light
  struct ShadowQuery;    // a light sample's shadow ray
  struct DeferredLanes;  // radiancePacket's light samples waiting for their shadow rays
  // weight: the product of the reflect and transmit weights that lead here (what the pixel takes
  // of this ray's radiance). leaving: the hit the ray starts from (EmbreeScene::intersect).
  Color trace(const Ray& ray, RayKind kind, int depth, float weight, uint32_t pathId,
              const PixelSampler& sampler, TraceStats& stats, RatioTerms* ratio,
              const HitRecord* leaving) const;
  Color shade(const Ray& ray, const HitRecord* hit, int depth, float weight, uint32_t pathId,
              const PixelSampler& sampler, TraceStats& stats, RatioTerms* ratio) const;
  // The material of the object a ray met, or null where it met nothing or a light: then `seen`
  // is what it sees (the background, or the light's radiance).
  const Material* objectMaterial(const Ray& ray, const HitRecord* hit, Color& seen) const;
  // The hit's surface, with uv and tangents only where the material's textures read them.
  SurfaceHit surfaceFor(const HitRecord& rec, const Ray& ray, const Material& m) const;
  // Fills in sh's normals on the viewer's side, its shadow-ray origin and its colour.
  void orient(Shading& sh, const Material& m) const;
  // The mirror and refracted light of a shaded hit at `depth`, added to result.
  void addSecondary(const Shading& sh, int depth, float weight, uint32_t pathId,
                    const PixelSampler& sampler, TraceStats& stats, RatioTerms* ratio, Color& result) const;
  // Where the shading point's shadow rays start: the hit, or on a smooth mesh the hit lifted
  // towards the surface the normals describe (SurfaceHit::shadowLift, on the viewer's side).
  static void setShadowOrigin(Shading& sh, bool outside);
  // ratio: adds the terms of this shading point's diffuse light, the pixel taking `weight` of it.
  Color direct(const Shading& sh, uint32_t pathId, const PixelSampler& sampler, TraceStats& stats, float weight,
               RatioTerms* ratio) const;
  // Calls onSample(tally, sample, cos_s * scale) for each light sample whose shadow ray decides its
  // light, in order, and then onLight(tally) for each light that lights the point (analytic: the
  // closed form is wanted, for the control variate or the ratio estimator).
  template <class OnSample, class OnLight>
  void forEachLightSample(const Shading& sh, uint32_t pathId, const PixelSampler& sampler, bool analytic,
                          OnSample&& onSample, OnLight&& onLight) const;
  // A sample's light into its tally, given the fraction v that reaches the point.
  static void accumulate(LightTally& t, const Shading& sh, Vec3 wi, Color radiance, float cosWeight, float v);
  // A light's tally once all its samples are in: its estimate (and its ratio estimator's terms).
  Color lightTotal(LightTally& t, const Shading& sh, float weight, RatioTerms* ratio) const;
  bool wantsClosedForm(const Shading& sh, const RatioTerms* ratio) const;
  // The shadow ray from the shading point to a light sample (at a point, or towards infinity).
  static ShadowQuery shadowQuery(const Shading& sh, const LightSample& s);
  // Fraction of light that passes along the ray for t in [0, tmax], the ray leaving `leaving`.
  float visibility(const Ray& ray, float tmax, const HitRecord& leaving, TraceStats& stats) const;
  // The same through transparent surfaces. The ray comes in registers: as a struct passed in memory
  // it was read back with wide loads over the caller's narrow stores, which stall (docs/performance.md).
  float transmittance(Vec3 origin, Vec3 direction, float tmax, const HitRecord& leaving, TraceStats& stats) const;
  // The same once the walk's first query has answered: what it met, or null.
  float transmittanceAfter(Vec3 origin, Vec3 direction, float tmax, const HitRecord* first, TraceStats& stats) const;

  const PreparedScene& scene_;
  std::unique_ptr<DeferredLanes> deferred_;  // radiancePacket's lanes, where it defers shadow rays
};

}  // namespace specula
