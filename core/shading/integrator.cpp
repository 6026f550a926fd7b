#include "core/shading/integrator.h"

#include <limits>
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
  Vec3 shadowP, shadowPError;  // where shadow rays start from, before the offset, and its error bound
  bool lifted;                 // shadowP is not the hit (a smooth mesh)
  Color rho;
  const Material* material;
};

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

Color Integrator::shade(const Ray& ray, const HitRecord* hit, int depth, float weight, uint32_t pathId,
                        const PixelSampler& sampler, TraceStats& stats, RatioTerms* ratio) const {
  if (!hit) return scene_.background();
  const EmbreeScene& embree = scene_.embree();
  const HitRecord& rec = *hit;
  const HitTarget target = embree.target(rec);
  if (target.kind == HitTarget::Kind::AreaLight) {
    return scene_.areaLights()[target.index].emitted(ray.d);
  }

  const Material& m = scene_.materials()[scene_.objectMaterials()[target.index]];
  const bool uvs = m.normalMap >= 0 || m.color.texture >= 0;  // only textures read uv
  // Built in place and referred to by Shading (see there).
  const SurfaceHit surface = embree.surface(rec, ray, m.normalMap >= 0, uvs);
  const Vec3 ng = surface.ng;
  Shading sh(rec, surface, -ray.d, m);
  const bool outside = dot(sh.wo, ng) >= 0.0f;
  sh.ngF = outside ? ng : -ng;
  Vec3 ns = surface.ns;
  if (m.normalMap >= 0 && sh.hit.hasUV) ns = applyNormalMap(sh.hit, scene_.textures()[m.normalMap].eval(sh.hit.uv));
  sh.nsF = outside ? ns : -ns;
  if (sh.nsF != sh.ngF) sh.nsF = ensureValidReflection(sh.ngF, sh.wo, sh.nsF);
  setShadowOrigin(sh, outside);
  sh.rho = m.color.texture >= 0 ? scene_.textures()[m.color.texture].eval(sh.hit.uv) : m.color.constant;

  Color result(0.0f);
  const float diffuseWeight = 1.0f - m.reflect - m.transmit;
  if (diffuseWeight > 0.0f) result += direct(sh, pathId, sampler, stats, weight * diffuseWeight, ratio) * diffuseWeight;
  if (depth >= scene_.settings().maxDepth) return result;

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
        trace(r, RayKind::Secondary, depth + 1, weight * reflectW, pathId * 2, sampler, stats, ratio, &rec) * reflectW;
  }
  if (transmitW > 0.0f && weight * transmitW >= minWeight) {
    const Ray r{offsetRayOrigin(sh.hit.p, sh.hit.pError, sh.hit.ng, wt), wt};
    result += trace(r, RayKind::Secondary, depth + 1, weight * transmitW, pathId * 2 + 1, sampler, stats, ratio,
                    &rec) *
              transmitW;
  }
  return result;
}

Color Integrator::direct(const Shading& sh, uint32_t pathId, const PixelSampler& sampler, TraceStats& stats,
                         float weight, RatioTerms* ratio) const {
  const Material& m = *sh.material;
  const Vec3 p = sh.hit.p;
  const RenderSettings& settings = scene_.settings();
  const LightSampleSettings how{uint32_t(settings.lightSamples), settings.lightSampling};
  auto brdf = [&](Vec3 wi) { return blinnPhong(sh.rho, m.specular, m.shininess, sh.nsF, sh.wo, wi); };
  const Color diffuse = sh.rho * kInvPi;  // blinnPhong's Lambert term
  const bool controlVariate = settings.directEstimator == DirectEstimator::ControlVariate && !isBlack(diffuse);
  const bool ratioTerms = ratio && !isBlack(diffuse);
  Color sum(0.0f);
  int sampledLight = 0;  // among the lights that draw random numbers: picks their sample dimensions
  scene_.lights().forEachType([&](const auto& lights) {
    using Light = typename std::decay_t<decltype(lights)>::value_type;
    for (const Light& light : lights) {
      const int dimension = Light::kDelta ? 0 : sampledLight++;
      const auto at = light.at(p, how);
      if (!at.lit()) continue;
      const uint32_t count = at.count();
      // The control variate and the ratio estimator: every sample's unshadowed diffuse light counts
      // (also where the cut below drops the sample, so that it is an unbiased estimate of the closed
      // form).
      const bool analytic = Light::kAnalytic && (controlVariate || ratioTerms);
      Color acc(0.0f);
      float unshadowed = 0.0f;  // sum of cos_s * scale over the samples, when analytic
      float shadowed = 0.0f;    // the same times visibility
      for (uint32_t j = 0; j < count; ++j) {
        LightSample s;
        const Vec2 u = Light::kDelta ? Vec2(0.5f, 0.5f) : sampler.get2D(lightDimension(dimension, pathId), j, count);
        if (!at.sample(u, s)) continue;
        const Vec3 wi = s.wi;
        const float cosS = dot(sh.nsF, wi);
        if (cosS <= 0.0f) continue;
        const float cosWeight = cosS * s.scale;
        if (analytic) unshadowed += cosWeight;
        // Light from behind the geometric surface is cut off, except at a lifted shading point of a
        // smooth mesh, where the shadow ray decides (setShadowOrigin).
        if (dot(sh.ngF, wi) <= 0.0f && !sh.lifted) continue;
        const float v = s.atInfinity ? visibilityAlong(sh, wi, stats) : visibilityTo(sh, s.point, stats);
        if (v <= 0.0f) continue;
        acc += brdf(wi) * s.radiance * (cosWeight * v);
        if (analytic) shadowed += cosWeight * v;
      }
      if constexpr (Light::kAnalytic) {  // only these samplers have the closed form
        if (analytic) {
          const float closedForm = float(at.unshadowedCosine(sh.nsF));
          if (controlVariate) {
            acc += diffuse * light.radiance * (closedForm * float(count) - unshadowed);
          } else {
            const Color seen = diffuse * light.radiance * weight;  // what the pixel takes of it
            const float w = luminance(seen);
            ratio->shadowed += seen * (shadowed / float(count));
            ratio->unshadowed += w * (unshadowed / float(count));
            ratio->analytic += w * closedForm;
          }
        }
      }
      // x / 1 is x exactly: most scenes take one sample per light (delta lights always) and skip
      // the division's latency.
      if (count > 1) acc = acc / float(count);
      sum += acc;
    }
  });
  return sum;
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

float Integrator::visibilityAlong(const Shading& sh, Vec3 wi, TraceStats& stats) const {
  const Ray ray{offsetRayOrigin(sh.shadowP, sh.shadowPError, sh.hit.ng, wi), wi};
  return visibility(ray, kInf, sh.rec, stats);
}

float Integrator::visibilityTo(const Shading& sh, Vec3 target, TraceStats& stats) const {
  const Vec3 origin = offsetRayOrigin(sh.shadowP, sh.shadowPError, sh.hit.ng, target - sh.shadowP);
  return visibility(Ray{origin, target - origin}, kShadowTMax, sh.rec, stats);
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
  // Shadow rays are not bent: walk the segment surface by surface, multiplying transmit weights.
  const EmbreeScene& embree = scene_.embree();
  Ray ray{origin, direction};
  const Vec3 target = ray.o + ray.d * tmax;
  float t = 1.0f;
  HitRecord from = leaving, rec;
  for (int crossing = 0; crossing < kMaxShadowCrossings; ++crossing) {
    ++stats.rays;
    if (!embree.intersect(ray, 0.0f, tmax, RayKind::Shadow, rec, &from)) return t;
    const HitTarget what = embree.target(rec);
    const Material& m = scene_.materials()[scene_.objectMaterials()[what.index]];
    if (m.transmit <= 0.0f) return 0.0f;
    t *= m.transmit;
    const SurfaceHit hit = embree.surface(rec, ray, false, false);
    ray.o = offsetRayOrigin(hit.p, hit.pError, hit.ng, ray.d);
    if (std::isfinite(tmax)) tmax = dot(target - ray.o, ray.d) / lengthSquared(ray.d);
    if (tmax <= 0.0f) return t;
    from = rec;
  }
  return t;
}

}  // namespace specula
