#pragma once
// Embree user-geometry callbacks for the analytic shapes (internal to core/embree). The callbacks
// only find t; shading data is rebuilt later for the closest hit. Ray kind travels in an extended
// intersect context so area-light surfaces can stay invisible to shadow rays.
#include <algorithm>
#include <limits>

#include <embree3/rtcore.h>

#include "core/embree/embree_scene.h"
#include "core/embree/geometry_set.h"
#include "core/embree/tsan_annotations.h"

namespace specula::detail {

struct TraceContext {
  RTCIntersectContext base;  // first member: Embree hands us back a pointer to it
  RayKind kind;
};

inline RayKind rayKindOf(const RTCIntersectContext* ctx) {
  return reinterpret_cast<const TraceContext*>(ctx)->kind;
}

// Embree's BVH works only within |x| <= FLT_LARGE (1.844e18): a primitive whose bounds reach past
// it is never hit (a camera inside a sphere of radius 1e30 saw the background). Bounds are clamped
// into +-kBoundsLimit instead; a box wholly beyond it becomes the flat face of the limit box it lies
// behind, so rays leaving that way still reach the primitive's own (double-precision) intersection,
// which returns the true t, however large.
constexpr float kBoundsLimit = 1e17f;

template <class Shape>
void shapeBounds(const RTCBoundsFunctionArguments* args) {
  const auto* group = static_cast<const ShapeGroup<Shape>*>(args->geometryUserPtr);
  tsanAcquire(group);  // runs on a TBB worker during rtcCommitScene (tsan_annotations.h)
  Bounds3 b = group->shapes[args->primID].bounds();
  for (int i = 0; i < 3; ++i) {
    b.lo[i] = std::clamp(b.lo[i], -kBoundsLimit, kBoundsLimit);
    b.hi[i] = std::clamp(b.hi[i], -kBoundsLimit, kBoundsLimit);
  }
  RTCBounds* o = args->bounds_o;
  o->lower_x = b.lo.x; o->lower_y = b.lo.y; o->lower_z = b.lo.z;
  o->upper_x = b.hi.x; o->upper_y = b.hi.y; o->upper_z = b.hi.z;
  tsanRelease(group);
}

template <class Shape>
inline bool hitOne(const ShapeGroup<Shape>* group, unsigned primID, RTCRayN* ray, unsigned N, unsigned i,
                   float& t) {
  const Ray r{{RTCRayN_org_x(ray, N, i), RTCRayN_org_y(ray, N, i), RTCRayN_org_z(ray, N, i)},
              {RTCRayN_dir_x(ray, N, i), RTCRayN_dir_y(ray, N, i), RTCRayN_dir_z(ray, N, i)}};
  return group->shapes[primID].intersect(r, RTCRayN_tnear(ray, N, i), RTCRayN_tfar(ray, N, i), t);
}

template <class Shape, bool SkipForShadows>
void shapeIntersect(const RTCIntersectFunctionNArguments* args) {
  if (SkipForShadows && rayKindOf(args->context) == RayKind::Shadow) return;
  const auto* group = static_cast<const ShapeGroup<Shape>*>(args->geometryUserPtr);
  RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, args->N);
  RTCHitN* hit = RTCRayHitN_HitN(args->rayhit, args->N);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    float t;
    if (!hitOne(group, args->primID, ray, args->N, i, t)) continue;
    RTCRayN_tfar(ray, args->N, i) = t;
    RTCHitN_Ng_x(hit, args->N, i) = 0;
    RTCHitN_Ng_y(hit, args->N, i) = 0;
    RTCHitN_Ng_z(hit, args->N, i) = 1;
    RTCHitN_u(hit, args->N, i) = 0;
    RTCHitN_v(hit, args->N, i) = 0;
    RTCHitN_primID(hit, args->N, i) = args->primID;
    RTCHitN_geomID(hit, args->N, i) = args->geomID;
    RTCHitN_instID(hit, args->N, i, 0) = args->context->instID[0];
  }
}

template <class Shape, bool SkipForShadows>
void shapeOccluded(const RTCOccludedFunctionNArguments* args) {
  if (SkipForShadows) return;  // lights never block shadow rays; occlusion queries are shadow rays
  const auto* group = static_cast<const ShapeGroup<Shape>*>(args->geometryUserPtr);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    float t;
    if (hitOne(group, args->primID, args->ray, args->N, i, t))
      RTCRayN_tfar(args->ray, args->N, i) = -std::numeric_limits<float>::infinity();
  }
}

}  // namespace specula::detail
