#pragma once
// Embree user-geometry callbacks for the analytic shapes (internal to core/embree). The callbacks
// only find t; shading data is rebuilt later for the closest hit. Ray kind travels in an extended
// intersect context so area-light surfaces can stay invisible to shadow rays.
#include <algorithm>
#include <limits>
#include <type_traits>

#include <embree3/rtcore.h>

#include "core/embree/embree_scene.h"
#include "core/embree/geometry_set.h"
#include "core/embree/tsan_annotations.h"

namespace specula::detail {

struct TraceContext {
  RTCIntersectContext base;  // first member: Embree hands us back a pointer to it
  RayKind kind;
  // The primitive the ray leaves (EmbreeScene::intersect's and occluded's `leaving`), if any.
  unsigned leavingGeomID = RTC_INVALID_GEOMETRY_ID, leavingPrimID = 0;
  // A packet of shadow rays whose lanes leave different primitives (EmbreeScene::occludedPacket):
  // the primitive each lane leaves, by ray id; null otherwise.
  const unsigned* laneLeavingGeomID = nullptr;
  const unsigned* laneLeavingPrimID = nullptr;
  void leave(unsigned geomID, unsigned primID) {
    leavingGeomID = geomID;
    leavingPrimID = primID;
  }
};

inline const TraceContext& traceContextOf(const RTCIntersectContext* ctx) {
  return *reinterpret_cast<const TraceContext*>(ctx);
}
inline RayKind rayKindOf(const RTCIntersectContext* ctx) { return traceContextOf(ctx).kind; }

// A ray cannot hit again the flat primitive it leaves: an integer compare instead of a plane solve
// whose t the offset origin puts behind the ray (most shadow rays leave a floor or a wall).
template <class Shape>
inline bool leavesPrimitive(const RTCIntersectContext* ctx, unsigned geomID, unsigned primID) {
  if constexpr (!Shape::kFlat) return false;
  const TraceContext& c = traceContextOf(ctx);
  return c.leavingPrimID == primID && c.leavingGeomID == geomID;
}

// The same for one lane of a packet whose lanes leave different primitives.
template <class Shape>
inline bool laneLeavesPrimitive(const RTCIntersectContext* ctx, unsigned id, unsigned geomID, unsigned primID) {
  if constexpr (!Shape::kFlat) return false;
  const TraceContext& c = traceContextOf(ctx);
  return c.laneLeavingGeomID && c.laneLeavingPrimID[id] == primID && c.laneLeavingGeomID[id] == geomID;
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
inline bool hitOne(const Shape& shape, RTCRayN* ray, unsigned N, unsigned i, float& t) {
  const Ray r{{RTCRayN_org_x(ray, N, i), RTCRayN_org_y(ray, N, i), RTCRayN_org_z(ray, N, i)},
              {RTCRayN_dir_x(ray, N, i), RTCRayN_dir_y(ray, N, i), RTCRayN_dir_z(ray, N, i)}};
  return shape.intersect(r, RTCRayN_tnear(ray, N, i), RTCRayN_tfar(ray, N, i), t);
}

// Shapes that also test a whole packet at once (Shape::intersectLanes, e.g. Rectangle).
template <class S, class = void>
struct HasIntersectLanes : std::false_type {};
template <class S>
struct HasIntersectLanes<S, std::void_t<decltype(std::declval<const S&>().intersectLanes(
                                std::declval<const RayLanes&>(), 0, nullptr, nullptr))>> : std::true_type {};

// The callbacks' lane loops with the packet width N a constant where it is one of the widths we
// trace (1 for single rays, EmbreeScene::kPacketSize for camera packets): the SoA field addresses
// are then fixed offsets instead of multiplications by a runtime N, and a shape's packet test can
// run. Any other width (Embree may split or regroup) goes lane by lane with a runtime N.
template <class Lanes>
inline void forPacketWidth(unsigned N, Lanes&& lanes) {
  constexpr unsigned kPacket = unsigned(EmbreeScene::kPacketSize);
  if (N == 1) lanes(std::integral_constant<unsigned, 1>{});
  else if (N == kPacket) lanes(std::integral_constant<unsigned, kPacket>{});
  else lanes(N);
}

// Which of a packet's lanes hit the shape, and where: the shape's packet test where it has one and
// the width is a constant it takes, else intersect() lane by lane.
template <class Shape, class Width>
inline void packetHits(const Shape& shape, RTCRayN* ray, const int* valid, Width width, int* hit, float* t) {
  const unsigned N = width;
  if constexpr (HasIntersectLanes<Shape>::value && Width() > 1u && Width() <= unsigned(RayLanes::kMaxLanes)) {
    const RayLanes lanes{&RTCRayN_org_x(ray, N, 0), &RTCRayN_org_y(ray, N, 0), &RTCRayN_org_z(ray, N, 0),
                         &RTCRayN_dir_x(ray, N, 0), &RTCRayN_dir_y(ray, N, 0), &RTCRayN_dir_z(ray, N, 0),
                         &RTCRayN_tnear(ray, N, 0), &RTCRayN_tfar(ray, N, 0)};
    shape.intersectLanes(lanes, int(N), hit, t);
    for (unsigned i = 0; i < N; ++i) hit[i] &= valid[i] == -1;
  } else {
    for (unsigned i = 0; i < N; ++i) hit[i] = valid[i] == -1 && hitOne(shape, ray, N, i, t[i]);
  }
}

constexpr unsigned kMaxPacketWidth = 16;  // Embree's widest packet (RTCRayHit16)

template <class Shape, bool SkipForShadows>
void shapeIntersect(const RTCIntersectFunctionNArguments* args) {
  if (SkipForShadows && rayKindOf(args->context) == RayKind::Shadow) return;
  if (leavesPrimitive<Shape>(args->context, args->geomID, args->primID)) return;
  const auto* group = static_cast<const ShapeGroup<Shape>*>(args->geometryUserPtr);
  const Shape& shape = group->shapes[args->primID];
  forPacketWidth(args->N, [&](auto width) {
    const unsigned N = width;
    RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, N);
    RTCHitN* h = RTCRayHitN_HitN(args->rayhit, N);
    int hit[kMaxPacketWidth];
    float t[kMaxPacketWidth];
    packetHits(shape, ray, args->valid, width, hit, t);
    for (unsigned i = 0; i < N; ++i) {
      if (!hit[i] || laneLeavesPrimitive<Shape>(args->context, RTCRayN_id(ray, N, i), args->geomID, args->primID))
        continue;
      RTCRayN_tfar(ray, N, i) = t[i];
      RTCHitN_Ng_x(h, N, i) = 0;
      RTCHitN_Ng_y(h, N, i) = 0;
      RTCHitN_Ng_z(h, N, i) = 1;
      RTCHitN_u(h, N, i) = 0;
      RTCHitN_v(h, N, i) = 0;
      RTCHitN_primID(h, N, i) = args->primID;
      RTCHitN_geomID(h, N, i) = args->geomID;
      RTCHitN_instID(h, N, i, 0) = args->context->instID[0];
    }
  });
}

template <class Shape, bool SkipForShadows>
void shapeOccluded(const RTCOccludedFunctionNArguments* args) {
  if (SkipForShadows) return;  // lights never block shadow rays; occlusion queries are shadow rays
  if (leavesPrimitive<Shape>(args->context, args->geomID, args->primID)) return;
  const auto* group = static_cast<const ShapeGroup<Shape>*>(args->geometryUserPtr);
  const Shape& shape = group->shapes[args->primID];
  forPacketWidth(args->N, [&](auto width) {
    const unsigned N = width;
    for (unsigned i = 0; i < N; ++i) {
      float t;
      if (args->valid[i] == -1 &&
          !laneLeavesPrimitive<Shape>(args->context, RTCRayN_id(args->ray, N, i), args->geomID, args->primID) &&
          hitOne(shape, args->ray, N, i, t))
        RTCRayN_tfar(args->ray, N, i) = -std::numeric_limits<float>::infinity();
    }
  });
}

}  // namespace specula::detail
