#include "core/shading/integrator.h"

#include <algorithm>
#include <limits>
#include <memory>
#include <optional>
#include <type_traits>

#include "core/shading/blinn_phong.h"
#include "core/shading/fresnel.h"
#include "core/shading/rectangle_light_sampler.h"
#include "core/shading/shading_normal.h"

namespace specula {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kShadowTMax = 1.0f - 1e-4f;  // for unnormalised directions ending on a light
constexpr int kMaxShadowCrossings = 64;

}  // namespace

struct Integrator::Shading {
  // ngF, nsF and rho are filled in by shade() once known. The hit is referred to, not held: a
  // struct holding the SurfaceHit made GCC 12 clear all of it with rep stos on every hit.
  Shading(const HitRecord& record, const SurfaceHit& surface, Vec3 towardViewer, const Material& m)
      : rec(record), hit(surface), wo(towardViewer), material(&m) {}
  const HitRecord& rec;  // Embree's hit: the primitive shadow and secondary rays leave
  const SurfaceHit& hit;
  Vec3 ngF;  // geometric normal on the viewer's side
  Vec3 nsF;  // shading normal on the viewer's side (normal-mapped, corrected)
  Vec3 wo;   // towards the viewer, unit
  bool outside;  // the viewer is on the geometric normal's side
  Vec3 shadowP, shadowPError;  // where shadow rays start from, before the offset, and its error bound
  bool lifted;                 // shadowP is not the hit (a smooth mesh)
  Color rho;
  const Material* material;
};

// One light's share of a shading point's direct light, its samples summed in their order.
struct Integrator::LightTally {
  Color acc{0.0f};          // brdf * radiance * cos_s * scale * visibility
  float unshadowed = 0.0f;  // cos_s * scale, when analytic
  float shadowed = 0.0f;    // the same times visibility
  uint32_t count = 1;       // the light's samples at this point
  bool analytic = false;    // the closed form is wanted (and the light has one)
  float closedForm = 0.0f;  // the light's unshadowedCosine at the shading normal, when analytic
  Color radiance{0.0f};     // the light's radiance, when analytic
};

struct Integrator::ShadowQuery {
  Ray ray;
  float tmax;
};

Integrator::Integrator(const PreparedScene& scene) : scene_(scene) {
  // Light samples per shading point, at most; at least one per light, so that it bounds the
  // lights' tallies too.
  int64_t samples = 0;
  scene.lights().forEachType([&](const auto& lights) {
    using Light = typename std::decay_t<decltype(lights)>::value_type;
    samples += int64_t(lights.size()) * (Light::kDelta ? 1 : std::max(1, scene.settings().lightSamples));
  });
  if (samples <= kMaxDeferredSamples) deferred_ = std::make_unique<DeferredLanes>();
}

Color Integrator::radiance(const Ray& ray, const PixelSampler& sampler, TraceStats& stats, RatioTerms* ratio) const {
  return trace(ray, RayKind::Camera, 0, 1.0f, 1, sampler, stats, ratio, nullptr);
}

Color Integrator::radiance(const Ray& ray, const HitRecord* hit, const PixelSampler& sampler, TraceStats& stats,
                           RatioTerms* ratio) const {
  ++stats.rays;
  return shade(ray, hit, 0, 1.0f, 1, sampler, stats, ratio);
}

Color Integrator::trace(const Ray& ray, RayKind kind, int depth, float weight, uint32_t pathId,
                        const PixelSampler& sampler, TraceStats& stats, RatioTerms* ratio,
                        const HitRecord* leaving) const {
  HitRecord rec;
  ++stats.rays;
  const bool hit = scene_.embree().intersect(ray, 0.0f, kInf, kind, rec, leaving);
  return shade(ray, hit ? &rec : nullptr, depth, weight, pathId, sampler, stats, ratio);
}

// Inlined, as shade()'s own code was before it was shared with radiancePacket (a call per hit).
[[gnu::always_inline]] inline void Integrator::orient(Shading& sh, const Material& m) const {
  const Vec3 ng = sh.hit.ng;
  const bool outside = dot(sh.wo, ng) >= 0.0f;
  sh.outside = outside;
  sh.ngF = outside ? ng : -ng;
  Vec3 ns = sh.hit.ns;
  if (m.normalMap >= 0 && sh.hit.hasUV) ns = applyNormalMap(sh.hit, scene_.textures()[m.normalMap].eval(sh.hit.uv));
  sh.nsF = outside ? ns : -ns;
  if (sh.nsF != sh.ngF) sh.nsF = ensureValidReflection(sh.ngF, sh.wo, sh.nsF);
  setShadowOrigin(sh, outside);
  sh.rho = m.color.texture >= 0 ? scene_.textures()[m.color.texture].eval(sh.hit.uv) : m.color.constant;
}

[[gnu::always_inline]] inline const Material* Integrator::objectMaterial(const Ray& ray, const HitRecord* hit,
                                                                        Color& seen) const {
  if (!hit) {
    seen = scene_.background();
    return nullptr;
  }
  const HitTarget target = scene_.embree().target(*hit);
  if (target.kind == HitTarget::Kind::AreaLight) {
    seen = scene_.areaLights()[target.index].emitted(ray.d);
    return nullptr;
  }
  return &scene_.materials()[scene_.objectMaterials()[target.index]];
}

[[gnu::always_inline]] inline SurfaceHit Integrator::surfaceFor(const HitRecord& rec, const Ray& ray,
                                                                const Material& m) const {
  const bool uvs = m.normalMap >= 0 || m.color.texture >= 0;  // only textures read uv
  return scene_.embree().surface(rec, ray, m.normalMap >= 0, uvs);
}

Color Integrator::shade(const Ray& ray, const HitRecord* hit, int depth, float weight, uint32_t pathId,
                        const PixelSampler& sampler, TraceStats& stats, RatioTerms* ratio) const {
  Color seen;
  const Material* object = objectMaterial(ray, hit, seen);
  if (!object) return seen;
  const Material& m = *object;
  const HitRecord& rec = *hit;
  // Built in place and referred to by Shading (see there).
  const SurfaceHit surface = surfaceFor(rec, ray, m);
  Shading sh(rec, surface, -ray.d, m);
  orient(sh, m);

  Color result(0.0f);
  const float diffuseWeight = 1.0f - m.reflect - m.transmit;
  if (diffuseWeight > 0.0f) result += direct(sh, pathId, sampler, stats, weight * diffuseWeight, ratio) * diffuseWeight;
  if (depth >= scene_.settings().maxDepth) return result;
  addSecondary(sh, depth, weight, pathId, sampler, stats, ratio, result);
  return result;
}

[[gnu::always_inline]] inline void Integrator::addSecondary(const Shading& sh, int depth, float weight, uint32_t pathId,
                              const PixelSampler& sampler, TraceStats& stats, RatioTerms* ratio,
                              Color& result) const {
  const Material& m = *sh.material;
  const bool outside = sh.outside;
  float reflectW = m.reflect, transmitW = 0.0f;
  Vec3 wt;
  if (m.transmit > 0.0f) {
    const float eta = outside ? m.ior : 1.0f / m.ior;
    Vec3 n = sh.nsF;
    bool refracted = refractDirection(sh.wo, n, eta, wt);
    if (refracted && dot(wt, sh.ngF) >= 0.0f) {  // the shading normal bent it out: use the true one
      n = sh.ngF;
      refracted = refractDirection(sh.wo, n, eta, wt);
    }
    if (!refracted) {
      reflectW += m.transmit;  // total internal reflection
    } else if (m.fresnel) {
      const float f = fresnelDielectric(dot(n, sh.wo), eta);
      reflectW += m.transmit * f;
      transmitW = m.transmit * (1.0f - f);
    } else {
      transmitW = m.transmit;
    }
  }
  const float minWeight = scene_.settings().minWeight;
  if (reflectW > 0.0f && weight * reflectW >= minWeight) {
    const Vec3 wr = reflect(sh.wo, sh.nsF);
    const Ray r{offsetRayOrigin(sh.hit.p, sh.hit.pError, sh.hit.ng, wr), wr};
    result +=
        trace(r, RayKind::Secondary, depth + 1, weight * reflectW, pathId * 2, sampler, stats, ratio, &sh.rec) * reflectW;
  }
  if (transmitW > 0.0f && weight * transmitW >= minWeight) {
    const Ray r{offsetRayOrigin(sh.hit.p, sh.hit.pError, sh.hit.ng, wt), wt};
    result += trace(r, RayKind::Secondary, depth + 1, weight * transmitW, pathId * 2 + 1, sampler, stats, ratio,
                    &sh.rec) *
              transmitW;
  }
}

bool Integrator::wantsClosedForm(const Shading& sh, const RatioTerms* ratio) const {
  if (isBlack(sh.rho * kInvPi)) return false;
  return scene_.settings().directEstimator == DirectEstimator::ControlVariate || ratio;
}

template <class OnSample, class OnLight>
inline void Integrator::forEachLightSample(const Shading& sh, uint32_t pathId, const PixelSampler& sampler,
                                           bool analytic, OnSample&& onSample, OnLight&& onLight) const {
  const Vec3 p = sh.hit.p;
  const RenderSettings& settings = scene_.settings();
  const LightSampleSettings how{uint32_t(settings.lightSamples), settings.lightSampling};
  int sampledLight = 0;  // among the lights that draw random numbers: picks their sample dimensions
  scene_.lights().forEachType([&](const auto& lights) {
    using Light = typename std::decay_t<decltype(lights)>::value_type;
    for (const Light& light : lights) {
      const int dimension = Light::kDelta ? 0 : sampledLight++;
      const auto at = light.at(p, how);
      if (!at.lit()) continue;
      LightTally t;
      t.count = at.count();
      // The control variate and the ratio estimator: every sample's unshadowed diffuse light counts
      // (also where the cut below drops the sample, so that it is an unbiased estimate of the closed
      // form).
      t.analytic = Light::kAnalytic && analytic;
      for (uint32_t j = 0; j < t.count; ++j) {
        LightSample s;
        const Vec2 u = Light::kDelta ? Vec2(0.5f, 0.5f) : sampler.get2D(lightDimension(dimension, pathId), j, t.count);
        if (!at.sample(u, s)) continue;
        const float cosS = dot(sh.nsF, s.wi);
        if (cosS <= 0.0f) continue;
        const float cosWeight = cosS * s.scale;
        if (t.analytic) t.unshadowed += cosWeight;
        // Light from behind the geometric surface is cut off, except at a lifted shading point of a
        // smooth mesh, where the shadow ray decides (setShadowOrigin).
        if (dot(sh.ngF, s.wi) <= 0.0f && !sh.lifted) continue;
        onSample(t, s, cosWeight);
      }
      if constexpr (Light::kAnalytic) {  // only these samplers have the closed form
        if (t.analytic) {
          t.closedForm = float(at.unshadowedCosine(sh.nsF));
          t.radiance = light.radiance;
        }
      }
      onLight(t);
    }
  });
}

inline void Integrator::accumulate(LightTally& t, const Shading& sh, Vec3 wi, Color radiance, float cosWeight,
                                   float v) {
  if (v <= 0.0f) return;
  const Material& m = *sh.material;
  t.acc += blinnPhong(sh.rho, m.specular, m.shininess, sh.nsF, sh.wo, wi) * radiance * (cosWeight * v);
  if (t.analytic) t.shadowed += cosWeight * v;
}

inline Color Integrator::lightTotal(LightTally& t, const Shading& sh, float weight, RatioTerms* ratio) const {
  if (t.analytic) {
    const Color diffuse = sh.rho * kInvPi;  // blinnPhong's Lambert term
    if (scene_.settings().directEstimator == DirectEstimator::ControlVariate) {
      t.acc += diffuse * t.radiance * (t.closedForm * float(t.count) - t.unshadowed);
    } else {
      const Color seen = diffuse * t.radiance * weight;  // what the pixel takes of it
      const float w = luminance(seen);
      ratio->shadowed += seen * (t.shadowed / float(t.count));
      ratio->unshadowed += w * (t.unshadowed / float(t.count));
      ratio->analytic += w * t.closedForm;
    }
  }
  // x / 1 is x exactly: most scenes take one sample per light (delta lights always) and skip the
  // division's latency.
  if (t.count > 1) t.acc = t.acc / float(t.count);
  return t.acc;
}

inline Integrator::ShadowQuery Integrator::shadowQuery(const Shading& sh, const LightSample& s) {
  if (s.atInfinity) return {Ray{offsetRayOrigin(sh.shadowP, sh.shadowPError, sh.hit.ng, s.wi), s.wi}, kInf};
  const Vec3 origin = offsetRayOrigin(sh.shadowP, sh.shadowPError, sh.hit.ng, s.point - sh.shadowP);
  return {Ray{origin, s.point - origin}, kShadowTMax};
}

Color Integrator::direct(const Shading& sh, uint32_t pathId, const PixelSampler& sampler, TraceStats& stats,
                         float weight, RatioTerms* ratio) const {
  Color sum(0.0f);
  forEachLightSample(
      sh, pathId, sampler, wantsClosedForm(sh, ratio),
      [&](LightTally& t, const LightSample& s, float cosWeight) {
        const ShadowQuery q = shadowQuery(sh, s);
        accumulate(t, sh, s.wi, s.radiance, cosWeight, visibility(q.ray, q.tmax, sh.rec, stats));
      },
      [&](LightTally& t) { sum += lightTotal(t, sh, weight, ratio); });
  return sum;
}

// radiancePacket's lanes, kept from their hits until their shadow rays are back: each lane's surface
// and shading frame, its light samples waiting for their shadow rays, and its lights' tallies.
// Allocated once per Integrator: as locals, their initialisers cleared some 5 KB per packet.
struct Integrator::DeferredLanes {
  struct Sample {
    Vec3 wi;
    Color radiance;
    float cosWeight;
    int tally;  // index into the lane's tallies
  };
  struct Lane {
    SurfaceHit surface;
    std::optional<Shading> shading;  // empty: a miss or a light
    float diffuseWeight;
    Sample samples[kMaxDeferredSamples];
    ShadowQuery queries[kMaxDeferredSamples];
    float visible[kMaxDeferredSamples];  // the fraction of each sample's light that arrives
    LightTally tallies[kMaxDeferredSamples];
    int sampleCount, tallyCount;
  };
  Lane lanes[kPacketSize];
};

Integrator::~Integrator() = default;

void Integrator::radiancePacket(const Ray* rays, const HitRecord* const* hits, const PixelSampler* samplers, int n,
                                TraceStats& stats, RatioTerms* const* ratio, Color* out) {
  if (!deferred_) {
    for (int l = 0; l < n; ++l) out[l] = radiance(rays[l], hits[l], samplers[l], stats, ratio[l]);
    return;
  }
  const EmbreeScene& embree = scene_.embree();
  int maxSamples = 0;
  for (int l = 0; l < n; ++l) {
    DeferredLanes::Lane& lane = deferred_->lanes[l];
    lane.shading.reset();
    lane.sampleCount = lane.tallyCount = 0;
    ++stats.rays;  // the camera ray
    const Material* object = objectMaterial(rays[l], hits[l], out[l]);
    if (!object) continue;
    const Material& m = *object;
    lane.surface = surfaceFor(*hits[l], rays[l], m);
    Shading& sh = lane.shading.emplace(*hits[l], lane.surface, -rays[l].d, m);
    orient(sh, m);
    lane.diffuseWeight = 1.0f - m.reflect - m.transmit;
    if (lane.diffuseWeight <= 0.0f) continue;
    forEachLightSample(
        sh, 1, samplers[l], wantsClosedForm(sh, ratio[l]),
        [&](LightTally&, const LightSample& s, float cosWeight) {
          lane.samples[lane.sampleCount] = {s.wi, s.radiance, cosWeight, lane.tallyCount};
          lane.queries[lane.sampleCount++] = shadowQuery(sh, s);
        },
        [&](LightTally& t) { lane.tallies[lane.tallyCount++] = t; });
    maxSamples = std::max(maxSamples, lane.sampleCount);
  }
  // The lanes' j-th shadow rays as one packet: neighbouring pixels towards the same light sample.
  for (int j = 0; j < maxSamples; ++j) {
    Ray packet[kPacketSize];
    float tmax[kPacketSize];
    const HitRecord* leaving[kPacketSize];
    int laneOf[kPacketSize], count = 0;
    for (int l = 0; l < n; ++l) {
      const DeferredLanes::Lane& lane = deferred_->lanes[l];
      if (j >= lane.sampleCount) continue;
      packet[count] = lane.queries[j].ray;
      tmax[count] = lane.queries[j].tmax;
      leaving[count] = &lane.shading->rec;
      laneOf[count++] = l;
    }
    stats.rays += uint64_t(count);
    if (!scene_.features().transmission) {
      bool occluded[kPacketSize];
      embree.occludedPacket(packet, tmax, leaving, count, occluded);
      for (int k = 0; k < count; ++k) deferred_->lanes[laneOf[k]].visible[j] = occluded[k] ? 0.0f : 1.0f;
    } else {  // the walk's first step as a packet, the rest (through glass) ray by ray
      HitRecord first[kPacketSize];
      bool hit[kPacketSize];
      embree.intersectShadowPacket(packet, tmax, leaving, count, first, hit);
      for (int k = 0; k < count; ++k) {
        deferred_->lanes[laneOf[k]].visible[j] =
            transmittanceAfter(packet[k].o, packet[k].d, tmax[k], hit[k] ? &first[k] : nullptr, stats);
      }
    }
  }
  for (int l = 0; l < n; ++l) {
    DeferredLanes::Lane& lane = deferred_->lanes[l];
    if (!lane.shading) continue;
    const Shading& sh = *lane.shading;
    Color result(0.0f);
    if (lane.diffuseWeight > 0.0f) {  // shade()'s direct(), its shadow rays traced above
      for (int k = 0; k < lane.sampleCount; ++k) {
        const DeferredLanes::Sample& s = lane.samples[k];
        accumulate(lane.tallies[s.tally], sh, s.wi, s.radiance, s.cosWeight, lane.visible[k]);
      }
      Color sum(0.0f);
      for (int k = 0; k < lane.tallyCount; ++k) sum += lightTotal(lane.tallies[k], sh, lane.diffuseWeight, ratio[l]);
      result += sum * lane.diffuseWeight;
    }
    if (0 < scene_.settings().maxDepth) addSecondary(sh, 0, 1.0f, 1, samplers[l], stats, ratio[l], result);
    out[l] = result;
  }
}

void Integrator::setShadowOrigin(Shading& sh, bool outside) {
  // The flag first: the lift is read (and compared, three floats) only where a mesh set it.
  const Vec3 lift = sh.hit.hasShadowLift ? sh.hit.shadowLift[outside ? 0 : 1] : Vec3(0.0f);
  if (lift == Vec3(0.0f)) {  // every shape but a smooth mesh: the hit itself, bit for bit
    sh.shadowP = sh.hit.p;
    sh.shadowPError = sh.hit.pError;
    sh.lifted = false;
    return;
  }
  // The lift is a sum of three products (error gamma4 of its magnitude); adding it rounds once more.
  sh.shadowP = sh.hit.p + lift;
  sh.shadowPError = sh.hit.pError + abs(lift) * gammaBound(4) + abs(sh.shadowP) * gammaBound(1);
  sh.lifted = true;
}

inline float Integrator::visibility(const Ray& ray, float tmax, const HitRecord& leaving, TraceStats& stats) const {
  if (!scene_.features().transmission) {
    ++stats.rays;
    return scene_.embree().occluded(ray, 0.0f, tmax, &leaving) ? 0.0f : 1.0f;
  }
  return transmittance(ray.o, ray.d, tmax, leaving, stats);
}

float Integrator::transmittance(Vec3 origin, Vec3 direction, float tmax, const HitRecord& leaving,
                                TraceStats& stats) const {
  HitRecord rec;
  ++stats.rays;
  const bool hit = scene_.embree().intersect(Ray{origin, direction}, 0.0f, tmax, RayKind::Shadow, rec, &leaving);
  return transmittanceAfter(origin, direction, tmax, hit ? &rec : nullptr, stats);
}

float Integrator::transmittanceAfter(Vec3 origin, Vec3 direction, float tmax, const HitRecord* first,
                                     TraceStats& stats) const {
  // Shadow rays are not bent: walk the segment surface by surface, multiplying transmit weights.
  if (!first) return 1.0f;
  const EmbreeScene& embree = scene_.embree();
  Ray ray{origin, direction};
  const Vec3 target = ray.o + ray.d * tmax;
  float t = 1.0f;
  HitRecord rec = *first;
  for (int crossing = 1;; ++crossing) {
    const HitTarget what = embree.target(rec);
    const Material& m = scene_.materials()[scene_.objectMaterials()[what.index]];
    if (m.transmit <= 0.0f) return 0.0f;
    t *= m.transmit;
    const SurfaceHit hit = embree.surface(rec, ray, false, false);
    ray.o = offsetRayOrigin(hit.p, hit.pError, hit.ng, ray.d);
    if (std::isfinite(tmax)) tmax = dot(target - ray.o, ray.d) / lengthSquared(ray.d);
    if (tmax <= 0.0f || crossing == kMaxShadowCrossings) return t;
    const HitRecord from = rec;
    ++stats.rays;
    if (!embree.intersect(ray, 0.0f, tmax, RayKind::Shadow, rec, &from)) return t;
  }
}

}  // namespace specula
