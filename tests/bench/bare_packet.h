#pragma once
// The bare-Embree baselines' ray queries: camera packets (up to 8 rays in one coherent rtcIntersect8,
// as Specula's renderer traces camera rays, EmbreeScene::intersectCameraPacket) and single rays.
#include <embree3/rtcore.h>

#include <cstdint>
#include <limits>

#include "core/geometry/ray.h"

namespace specula::bench {

// Lanes [count, 8) repeat ray 0 and are masked off in `valid`.
inline void loadCameraPacket(const Ray* r, int count, RTCRayHit8& rh, int* valid) {
  for (int i = 0; i < 8; ++i) {
    const Ray& ri = r[i < count ? i : 0];
    valid[i] = i < count ? -1 : 0;
    rh.ray.org_x[i] = ri.o.x; rh.ray.org_y[i] = ri.o.y; rh.ray.org_z[i] = ri.o.z;
    rh.ray.dir_x[i] = ri.d.x; rh.ray.dir_y[i] = ri.d.y; rh.ray.dir_z[i] = ri.d.z;
    rh.ray.tnear[i] = 0.0f; rh.ray.tfar[i] = std::numeric_limits<float>::infinity(); rh.ray.time[i] = 0.0f;
    rh.ray.mask[i] = 0xffffffffu; rh.ray.id[i] = 0; rh.ray.flags[i] = 0;
    rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
  }
}

// The packet traced as one coherent rtcIntersect8; rays counts the `count` rays.
inline void intersectCameraPacket(RTCScene scene, const Ray* r, int count, RTCRayHit8& rh, uint64_t& rays) {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  alignas(32) int valid[8];
  loadCameraPacket(r, count, rh, valid);
  rtcIntersect8(valid, scene, &ctx, &rh);
  rays += unsigned(count);
}

// One ray's closest hit in (0, tmax) (coherent: a camera ray); rays counts it.
inline void intersectOne(RTCScene scene, Vec3 o, Vec3 d, float tmax, bool coherent, RTCRayHit& rh, uint64_t& rays) {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  if (coherent) ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  rh.ray = {o.x, o.y, o.z, 0.0f, d.x, d.y, d.z, 0.0f, tmax, 0xffffffffu, 0, 0};
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene, &ctx, &rh);
  ++rays;
}

}  // namespace specula::bench
