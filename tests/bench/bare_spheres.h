#pragma once
// Spheres as Embree user geometry, written the way a bare Embree program would: one geometry for
// all spheres, float arithmetic, the textbook quadratic in its numerically careful form. Part of
// the soft-shadow baseline (embree_soft_shadow_baseline.cpp); nothing here is Specula's code.
#include <embree3/rtcore.h>

#include <cmath>
#include <limits>
#include <utility>
#include <vector>

namespace bare {

struct Sphere {
  float cx, cy, cz, r;
};

// The nearer root t of |o + t d - c| = r inside (tnear, tfar), if any. The discriminant is taken
// from the distance between the centre and the ray's line (r^2 - |f - (f.d / d.d) d|^2), which
// keeps its precision for small or distant spheres, and the two roots as c / q and q / a.
inline bool hitSphere(const Sphere& s, float ox, float oy, float oz, float dx, float dy, float dz, float tnear,
                      float tfar, float& t) {
  const float fx = ox - s.cx, fy = oy - s.cy, fz = oz - s.cz;
  const float a = dx * dx + dy * dy + dz * dz;
  const float b = fx * dx + fy * dy + fz * dz;  // half the usual b
  const float k = b / a;
  const float lx = fx - k * dx, ly = fy - k * dy, lz = fz - k * dz;
  const float disc = s.r * s.r - (lx * lx + ly * ly + lz * lz);
  if (disc < 0.0f) return false;
  const float q = -b - std::copysign(std::sqrt(a * disc), b);
  const float c = fx * fx + fy * fy + fz * fz - s.r * s.r;
  float t0 = c / q, t1 = q / a;
  if (t0 > t1) std::swap(t0, t1);
  if (t0 > tnear && t0 < tfar) {
    t = t0;
    return true;
  }
  if (t1 > tnear && t1 < tfar) {
    t = t1;
    return true;
  }
  return false;
}

inline void sphereBounds(const RTCBoundsFunctionArguments* args) {
  const Sphere& s = static_cast<const Sphere*>(args->geometryUserPtr)[args->primID];
  // A little padding: the float box must not cut off the rounded surface.
  const float pad = (s.r + std::fabs(s.cx) + std::fabs(s.cy) + std::fabs(s.cz)) * 1e-6f;
  RTCBounds* b = args->bounds_o;
  b->lower_x = s.cx - s.r - pad; b->lower_y = s.cy - s.r - pad; b->lower_z = s.cz - s.r - pad;
  b->upper_x = s.cx + s.r + pad; b->upper_y = s.cy + s.r + pad; b->upper_z = s.cz + s.r + pad;
}

// Embree hands over N rays (1 for rtcIntersect1, up to 8 for the camera packets) with a mask.
inline void sphereIntersect(const RTCIntersectFunctionNArguments* args) {
  const Sphere& s = static_cast<const Sphere*>(args->geometryUserPtr)[args->primID];
  RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, args->N);
  RTCHitN* hit = RTCRayHitN_HitN(args->rayhit, args->N);
  const unsigned N = args->N;
  for (unsigned i = 0; i < N; ++i) {
    if (args->valid[i] != -1) continue;
    const float ox = RTCRayN_org_x(ray, N, i), oy = RTCRayN_org_y(ray, N, i), oz = RTCRayN_org_z(ray, N, i);
    const float dx = RTCRayN_dir_x(ray, N, i), dy = RTCRayN_dir_y(ray, N, i), dz = RTCRayN_dir_z(ray, N, i);
    float t;
    if (!hitSphere(s, ox, oy, oz, dx, dy, dz, RTCRayN_tnear(ray, N, i), RTCRayN_tfar(ray, N, i), t)) continue;
    RTCRayN_tfar(ray, N, i) = t;
    RTCHitN_Ng_x(hit, N, i) = ox + t * dx - s.cx;  // unnormalised; the tracer rebuilds the hit from t
    RTCHitN_Ng_y(hit, N, i) = oy + t * dy - s.cy;
    RTCHitN_Ng_z(hit, N, i) = oz + t * dz - s.cz;
    RTCHitN_u(hit, N, i) = 0.0f;
    RTCHitN_v(hit, N, i) = 0.0f;
    RTCHitN_primID(hit, N, i) = args->primID;
    RTCHitN_geomID(hit, N, i) = args->geomID;
    RTCHitN_instID(hit, N, i, 0) = args->context->instID[0];
  }
}

inline void sphereOccluded(const RTCOccludedFunctionNArguments* args) {
  const Sphere& s = static_cast<const Sphere*>(args->geometryUserPtr)[args->primID];
  RTCRayN* ray = args->ray;
  const unsigned N = args->N;
  for (unsigned i = 0; i < N; ++i) {
    if (args->valid[i] != -1) continue;
    float t;
    if (hitSphere(s, RTCRayN_org_x(ray, N, i), RTCRayN_org_y(ray, N, i), RTCRayN_org_z(ray, N, i),
                  RTCRayN_dir_x(ray, N, i), RTCRayN_dir_y(ray, N, i), RTCRayN_dir_z(ray, N, i),
                  RTCRayN_tnear(ray, N, i), RTCRayN_tfar(ray, N, i), t))
      RTCRayN_tfar(ray, N, i) = -std::numeric_limits<float>::infinity();  // Embree's "occluded"
  }
}

// Attaches all spheres as one user geometry (primitive i = spheres[i]); the vector must outlive
// the scene. Returns the geometry id.
inline unsigned attachSpheres(RTCDevice device, RTCScene scene, const std::vector<Sphere>& spheres) {
  RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
  rtcSetGeometryUserPrimitiveCount(g, unsigned(spheres.size()));
  rtcSetGeometryUserData(g, const_cast<Sphere*>(spheres.data()));
  rtcSetGeometryBoundsFunction(g, sphereBounds, nullptr);
  rtcSetGeometryIntersectFunction(g, sphereIntersect);
  rtcSetGeometryOccludedFunction(g, sphereOccluded);
  rtcCommitGeometry(g);
  const unsigned id = rtcAttachGeometry(scene, g);
  rtcReleaseGeometry(g);
  return id;
}

}  // namespace bare
