#pragma once
// The soft-shadow baseline's tracer: a Whitted ray tracer written directly on Embree, as a bare
// program would be, that traces the rays Specula's integrator traces (core/shading/integrator.cpp)
// for scenes of spheres and rectangles lit by rectangular area lights:
//   - camera rays (given by the caller, one by one or as coherent packets of 8);
//   - per hit on a surface with a diffuse part, light_samples shadow rays per area light, each to a
//     point drawn uniformly on the light's area with Specula's sample dimensions, ending just short
//     of it (t < 1 - 1e-4), skipped where the light is behind the surface or the point behind the
//     light, as Specula skips them;
//   - mirror and refraction rays (exact Fresnel, total internal reflection) up to max_depth, cut
//     below min_weight, as Specula;
//   - in scenes with transmissive materials, shadow rays that walk through them surface by surface
//     with closest-hit queries (each crossing one ray, as Specula counts them).
// Rectangles are two Embree triangles each, spheres the float user geometry of bare_spheres.h,
// visible lights two triangles each (seen by camera and secondary rays; shadow rays end before
// them). Shading is a grey Lambert term (the red channel of each colour): no BRDF, no RGB, no
// texture, no film. Ray origins are offset with Specula's offsetRayOrigin from error bounds of this
// program's own float hit points, so the same rays leave from the same places to within rounding.
#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <variant>
#include <vector>

#include "core/geometry/ray.h"
#include "core/render/sampler.h"
#include "core/scene/scene_desc.h"
#include "bare_packet.h"
#include "bare_spheres.h"

namespace bare {

using specula::gammaBound;
using specula::Ray;
using specula::Vec3;

class WhittedTracer {
 public:
  explicit WhittedTracer(const specula::SceneDesc& d)
      : maxDepth_(d.render.maxDepth),
        minWeight_(d.render.minWeight),
        background_(d.background.x),
        lightSamples_(uint32_t(d.render.lightSamples)) {
    for (const specula::Material& m : d.materials) {
      if (m.color.texture >= 0 || m.normalMap >= 0) throw std::invalid_argument("the baseline has no textures");
      materials_.push_back({m.color.constant.x, m.reflect, m.transmit, m.ior, m.fresnel});
      transparentShadows_ = transparentShadows_ || m.transmit > 0.0f;
    }
    std::vector<float> objVerts, lightVerts;
    for (const specula::ObjectDesc& obj : d.objects) {
      if (const auto* s = std::get_if<specula::SphereDesc>(&obj.shape)) {
        spheres_.push_back({s->center.x, s->center.y, s->center.z, s->radius});
        sphereMaterial_.push_back(obj.material);
      } else if (const auto* r = std::get_if<specula::RectangleDesc>(&obj.shape)) {
        addRectangle(objVerts, r->corner, r->edgeU, r->edgeV);
        triangleNormal_.insert(triangleNormal_.end(), 2, normalize(cross(r->edgeU, r->edgeV)));
        triangleMaterial_.insert(triangleMaterial_.end(), 2, obj.material);
      } else {
        throw std::invalid_argument("the baseline traces spheres and rectangles only");
      }
    }
    for (const specula::LightDesc& ld : d.lights) {
      const auto* a = std::get_if<specula::AreaLightDesc>(&ld);
      if (!a) throw std::invalid_argument("the baseline has rectangular area lights only");
      const Vec3 n = cross(a->edgeU, a->edgeV);
      lights_.push_back({a->corner, a->edgeU, a->edgeV, normalize(n), length(n), a->radiance.x, a->twoSided});
      if (a->visible) {
        addRectangle(lightVerts, a->corner, a->edgeU, a->edgeV);
        lightOfTriangle_.insert(lightOfTriangle_.end(), 2, int(lights_.size()) - 1);
      }
    }
    // The same BVH settings as Specula (core/embree/embree_scene.cpp): high quality, robust.
    rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
    rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST);
    objectVerts_ = objVerts;
    if (!objVerts.empty()) trianglesId_ = attachTriangles(objVerts);
    if (!spheres_.empty()) spheresId_ = attachSpheres(device_, scene_, spheres_);
    if (!lightVerts.empty()) lightsId_ = attachTriangles(lightVerts);
    rtcCommitScene(scene_);
  }
  ~WhittedTracer() {
    rtcReleaseScene(scene_);
    rtcReleaseDevice(device_);
  }
  WhittedTracer(const WhittedTracer&) = delete;
  WhittedTracer& operator=(const WhittedTracer&) = delete;

  // Grey radiance along one camera ray; rays counts every ray traced.
  float camera(const Ray& r, const specula::PixelSampler& sampler, uint64_t& rays) const {
    return trace(r.o, r.d, 0, 1.0f, 1, sampler, rays);
  }

  // Up to 8 camera rays as one coherent rtcIntersect8 packet, then each hit shaded on its own.
  void cameraPacket(const Ray* r, const specula::PixelSampler* samplers, int count, float* out,
                    uint64_t& rays) const {
    RTCRayHit8 rh;
    specula::bench::intersectCameraPacket(scene_, r, count, rh, rays);
    for (int i = 0; i < count; ++i) {
      const HitRec h{rh.hit.geomID[i], rh.hit.primID[i], rh.ray.tfar[i], rh.hit.u[i], rh.hit.v[i]};
      out[i] = shade(r[i].o, r[i].d, h, 0, 1.0f, 1, samplers[i], rays);
    }
  }

 private:
  static constexpr float kInf = std::numeric_limits<float>::infinity();
  static constexpr float kShadowTMax = 1.0f - 1e-4f;  // shadow rays stop just short of the light
  static constexpr int kMaxShadowCrossings = 64;
  static constexpr float kInvPi = 0.31830988618f;

  struct Mat {
    float rho, reflect, transmit, ior;
    bool fresnel;
  };
  struct Light {
    Vec3 corner, eu, ev, n;
    float area, radiance;
    bool twoSided;
  };
  struct HitRec {
    unsigned geomID, primID;
    float t, u, v;
  };
  struct Surface {
    Vec3 p, pErr, ng;  // hit point, its error bound, unit geometric normal
    int material;
  };

  static void addRectangle(std::vector<float>& v, Vec3 c, Vec3 eu, Vec3 ev) {
    // Triangles (c, c+eu, c+eu+ev) and (c, c+eu+ev, c+ev): both wind as eu x ev.
    for (Vec3 p : {c, c + eu, c + eu + ev, c, c + eu + ev, c + ev}) v.insert(v.end(), {p.x, p.y, p.z});
  }

  unsigned attachTriangles(const std::vector<float>& verts) {
    const size_t n = verts.size() / 3;  // vertices, three per triangle
    RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 12, n));
    std::copy(verts.begin(), verts.end(), v);
    auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 12, n / 3));
    for (size_t i = 0; i < n; ++i) idx[i] = unsigned(i);
    rtcCommitGeometry(g);
    const unsigned id = rtcAttachGeometry(scene_, g);
    rtcReleaseGeometry(g);
    return id;
  }

  float trace(Vec3 o, Vec3 d, int depth, float weight, uint32_t pathId, const specula::PixelSampler& sampler,
              uint64_t& rays) const {
    RTCRayHit rh;
    specula::bench::intersectOne(scene_, o, d, kInf, depth == 0, rh, rays);
    const HitRec h{rh.hit.geomID, rh.hit.primID, rh.ray.tfar, rh.hit.u, rh.hit.v};
    return shade(o, d, h, depth, weight, pathId, sampler, rays);
  }

  // The hit point rebuilt in float: from the barycentrics on a triangle (error bound as for any sum
  // of three products), reprojected onto the sphere from t (a few roundings of |c| + r).
  Surface surface(Vec3 o, Vec3 d, const HitRec& h) const {
    Surface s;
    if (h.geomID == spheresId_) {
      const Sphere& sp = spheres_[h.primID];
      const Vec3 c(sp.cx, sp.cy, sp.cz);
      Vec3 local = o + d * h.t - c;
      local = local * (sp.r / length(local));
      s.p = c + local;
      s.pErr = (abs(c) + abs(local)) * gammaBound(5);
      s.ng = local / sp.r;
      s.material = sphereMaterial_[h.primID];
      return s;
    }
    const float* v = &objectVerts_[size_t(h.primID) * 9];
    const Vec3 q0 = Vec3(v[0], v[1], v[2]) * (1.0f - h.u - h.v), q1 = Vec3(v[3], v[4], v[5]) * h.u,
               q2 = Vec3(v[6], v[7], v[8]) * h.v;
    s.p = q0 + q1 + q2;
    s.pErr = (abs(q0) + abs(q1) + abs(q2)) * gammaBound(7);
    s.ng = triangleNormal_[h.primID];
    s.material = triangleMaterial_[h.primID];
    return s;
  }

  float shade(Vec3 o, Vec3 d, const HitRec& h, int depth, float weight, uint32_t pathId,
              const specula::PixelSampler& sampler, uint64_t& rays) const {
    if (h.geomID == RTC_INVALID_GEOMETRY_ID) return background_;
    if (h.geomID == lightsId_) {  // a visible light: it emits from its front (or both sides)
      const Light& l = lights_[lightOfTriangle_[h.primID]];
      return dot(d, l.n) < 0.0f || l.twoSided ? l.radiance : 0.0f;
    }
    const Surface s = surface(o, d, h);
    const Mat& m = materials_[s.material];
    const Vec3 wo = -d;  // camera and secondary directions are unit
    const bool outside = dot(wo, s.ng) >= 0.0f;
    const Vec3 n = outside ? s.ng : -s.ng;  // the normal on the viewer's side
    float L = 0.0f;
    const float diffuseW = 1.0f - m.reflect - m.transmit;
    if (diffuseW > 0.0f) L += diffuseW * direct(s, n, m.rho, pathId, sampler, rays);
    if (depth >= maxDepth_) return L;

    float reflectW = m.reflect, transmitW = 0.0f;
    Vec3 wt;
    if (m.transmit > 0.0f) {
      // Snell's law with eta = n_transmitted / n_incident; Fresnel's unpolarised reflectance.
      const float eta = outside ? m.ior : 1.0f / m.ior;
      const float cosI = dot(n, wo);
      const float sin2T = std::max(0.0f, 1.0f - cosI * cosI) / (eta * eta);
      if (sin2T >= 1.0f) {
        reflectW += m.transmit;  // total internal reflection
      } else {
        const float cosT = std::sqrt(1.0f - sin2T);
        wt = -wo / eta + n * (cosI / eta - cosT);
        float f = 0.0f;
        if (m.fresnel) {
          const float rPar = (eta * cosI - cosT) / (eta * cosI + cosT);
          const float rPerp = (cosI - eta * cosT) / (cosI + eta * cosT);
          f = 0.5f * (rPar * rPar + rPerp * rPerp);
        }
        reflectW += m.transmit * f;
        transmitW = m.transmit * (1.0f - f);
      }
    }
    if (reflectW > 0.0f && weight * reflectW >= minWeight_) {
      const Vec3 wr = 2.0f * dot(wo, n) * n - wo;
      L += reflectW * trace(specula::offsetRayOrigin(s.p, s.pErr, s.ng, wr), wr, depth + 1, weight * reflectW,
                            pathId * 2, sampler, rays);
    }
    if (transmitW > 0.0f && weight * transmitW >= minWeight_) {
      L += transmitW * trace(specula::offsetRayOrigin(s.p, s.pErr, s.ng, wt), wt, depth + 1, weight * transmitW,
                             pathId * 2 + 1, sampler, rays);
    }
    return L;
  }

  // Lambert's diffuse light from the area lights, sampled uniformly over each light's area.
  float direct(const Surface& s, Vec3 n, float rho, uint32_t pathId, const specula::PixelSampler& sampler,
               uint64_t& rays) const {
    float L = 0.0f;
    for (size_t k = 0; k < lights_.size(); ++k) {
      const Light& l = lights_[k];
      const uint32_t count = lightSamples_;
      float sum = 0.0f;
      for (uint32_t j = 0; j < count; ++j) {
        // Specula's sample dimension for light k at this path vertex.
        const specula::Vec2 u = sampler.get2D(specula::lightDimension(int(k), pathId), j, count);
        const Vec3 y = l.corner + l.eu * u.x + l.ev * u.y;
        const Vec3 toL = y - s.p;
        const float d2 = lengthSquared(toL);
        if (!(d2 > 0.0f)) continue;
        const Vec3 wi = toL / std::sqrt(d2);
        float cosL = -dot(wi, l.n);
        if (l.twoSided) cosL = std::fabs(cosL);
        if (!(cosL > 0.0f)) continue;  // the point is behind the light
        const float cosS = dot(n, wi);
        if (cosS <= 0.0f) continue;  // the light is behind the surface
        const Vec3 so = specula::offsetRayOrigin(s.p, s.pErr, s.ng, toL);
        const float v = visibility(so, y - so, rays);
        sum += v * cosS * cosL * l.area / d2;
      }
      L += rho * kInvPi * l.radiance * sum / float(count);
    }
    return L;
  }

  // Fraction of light passing from o to o + dir * kShadowTMax.
  float visibility(Vec3 o, Vec3 dir, uint64_t& rays) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    if (!transparentShadows_) {
      RTCRay r = {o.x, o.y, o.z, 0.0f, dir.x, dir.y, dir.z, 0.0f, kShadowTMax, 0xffffffffu, 0, 0};
      rtcOccluded1(scene_, &ctx, &r);
      ++rays;
      return r.tfar >= 0.0f ? 1.0f : 0.0f;
    }
    // Through transmissive surfaces (not bent): one closest-hit query per surface crossed.
    const Vec3 target = o + dir * kShadowTMax;
    float tmax = kShadowTMax, t = 1.0f;
    for (int crossing = 0; crossing < kMaxShadowCrossings; ++crossing) {
      RTCRayHit rh;
      specula::bench::intersectOne(scene_, o, dir, tmax, false, rh, rays);
      // A light is never in the way: the ray stops before the plane of the light it aims at.
      if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID || rh.hit.geomID == lightsId_) return t;
      const Surface s = surface(o, dir, {rh.hit.geomID, rh.hit.primID, rh.ray.tfar, rh.hit.u, rh.hit.v});
      const float transmit = materials_[s.material].transmit;
      if (transmit <= 0.0f) return 0.0f;
      t *= transmit;
      o = specula::offsetRayOrigin(s.p, s.pErr, s.ng, dir);
      tmax = dot(target - o, dir) / lengthSquared(dir);
      if (tmax <= 0.0f) return t;
    }
    return t;
  }

  RTCDevice device_ = rtcNewDevice(nullptr);
  RTCScene scene_ = rtcNewScene(device_);
  unsigned trianglesId_ = RTC_INVALID_GEOMETRY_ID, spheresId_ = RTC_INVALID_GEOMETRY_ID,
           lightsId_ = RTC_INVALID_GEOMETRY_ID;
  int maxDepth_;
  float minWeight_, background_;
  uint32_t lightSamples_;
  bool transparentShadows_ = false;
  std::vector<Mat> materials_;
  std::vector<Sphere> spheres_;
  std::vector<int> sphereMaterial_;
  std::vector<float> objectVerts_;  // the rectangles' triangles, 9 floats each
  std::vector<Vec3> triangleNormal_;
  std::vector<int> triangleMaterial_;
  std::vector<Light> lights_;
  std::vector<int> lightOfTriangle_;
};

}  // namespace bare
