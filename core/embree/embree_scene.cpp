#include "core/embree/embree_scene.h"

#include <cmath>
#include <cstdio>
#include <limits>

#include "core/embree/embree_device.h"
#include "core/embree/user_geometry.h"

namespace specula {
namespace {

RTCScene asScene(RTCSceneTy* s) { return s; }

// Embree only traces rays whose origin and direction components are within FLT_LARGE = 1.844e18 in
// magnitude (so finite) and whose tnear / tfar are not NaN; anything else fails `ray.valid()`, which
// Debian's build asserts: the whole process aborts (tests/robustness/finite_pixels_test: a light
// direction of 1e-30 normalised in float, a camera at 1e30). Such a ray cannot be traced: it is
// reported as a miss (and as unoccluded) instead of being handed to Embree.
constexpr float kEmbreeLarge = 1.844e18f;
inline bool withinEmbree(float v) { return std::fabs(v) <= kEmbreeLarge; }  // false for NaN
bool traceable(const Ray& r, float tmin, float tmax) {
  // Bitwise &, not &&: six compares without a branch each (every ray passes here).
  return withinEmbree(r.o.x) & withinEmbree(r.o.y) & withinEmbree(r.o.z) & withinEmbree(r.d.x) &
         withinEmbree(r.d.y) & withinEmbree(r.d.z) & (tmin == tmin) & (tmax == tmax) & (tmin >= 0.0f);
}

void setRay(RTCRay& r, const Ray& ray, float tmin, float tmax) {
  r.org_x = ray.o.x; r.org_y = ray.o.y; r.org_z = ray.o.z;
  r.dir_x = ray.d.x; r.dir_y = ray.d.y; r.dir_z = ray.d.z;
  r.tnear = tmin;
  r.tfar = tmax;
  r.time = 0;
  r.mask = 0xffffffffu;
  r.id = 0;
  r.flags = 0;
}

// A packet's closest hits: hits[i] false for a miss or a lane left out (valid[i] == 0).
void readHits(const RTCRayHit8& rh, const int* valid, int count, HitRecord* records, bool* hits) {
  for (int i = 0; i < count; ++i) {
    hits[i] = valid[i] != 0 && rh.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID;
    if (!hits[i]) continue;
    records[i].t = rh.ray.tfar[i];
    records[i].geomID = rh.hit.geomID[i];
    records[i].primID = rh.hit.primID[i];
    records[i].u = rh.hit.u[i];
    records[i].v = rh.hit.v[i];
  }
}

template <class Shape>
SurfaceHit analyticSurface(const void* data, const HitRecord& hit, const Ray& ray, bool tangents, bool uvs) {
  return static_cast<const ShapeGroup<Shape>*>(data)->shapes[hit.primID].surface(ray, hit.t, tangents || uvs);
}

SurfaceHit meshSurface(const void* data, const HitRecord& hit, const Ray&, bool tangents, bool uvs) {
  return triangleSurface(*static_cast<const TriangleMesh*>(data), hit.primID, hit.u, hit.v, tangents, uvs);
}

}  // namespace

EmbreeScene::EmbreeScene(GeometrySet geometry, size_t memoryCapBytes) : geometry_(std::move(geometry)) {
  // The memory monitor is per device and is not told which scene allocates, so a capped scene
  // gets a device of its own: everything that device counts is this scene's.
  if (memoryCapBytes > 0) ownDevice_ = std::make_unique<EmbreeDevice>("", memoryCapBytes);
  device_ = (ownDevice_ ? *ownDevice_ : EmbreeDevice::shared()).get();
  try {
    build();
  } catch (const EmbreeError&) {
    if (scene_) rtcReleaseScene(asScene(scene_));
    scene_ = nullptr;
    if (ownDevice_ && ownDevice_->capExceeded()) {
      char msg[160];
      std::snprintf(msg, sizeof msg, "the scene needs more than %.1f MiB of memory to build (limit %.1f MiB)",
                    double(memoryCapBytes) / (1 << 20), double(memoryCapBytes) / (1 << 20));
      throw SceneMemoryLimitError(msg);
    }
    throw;
  }
}

void EmbreeScene::build() {
  scene_ = rtcNewScene(device_);
  rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
  rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST);
  for (int i = 0; i < int(geometry_.meshes.size()); ++i) {
    // Embree reads vertex buffers 16 bytes at a time: keep one vertex of spare capacity behind
    // the last so that read stays inside our allocation.
    auto& positions = geometry_.meshes[i].positions;
    if (positions.empty()) continue;
    positions.push_back(positions.back());
    positions.pop_back();
    attachMesh(i);
  }
  std::vector<const void*> groups;  // handed to the bounds callbacks (tsan_annotations.h)
  geometry_.forEachGroup([&](const auto& group) {
    attachShapes(group, HitTarget::Kind::Object);
    groups.push_back(&group);
  });
  attachShapes(geometry_.areaLights, HitTarget::Kind::AreaLight);
  groups.push_back(&geometry_.areaLights);
  for (const void* g : groups) detail::tsanRelease(g);
  rtcCommitScene(scene_);
  for (const void* g : groups) detail::tsanAcquire(g);
}

EmbreeScene::~EmbreeScene() {
  if (scene_) rtcReleaseScene(asScene(scene_));
}

void EmbreeScene::attachMesh(int meshIndex) {
  const TriangleMesh& mesh = geometry_.meshes[meshIndex];
  if (mesh.indices.empty()) return;
  RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
  // Shared buffers: Embree reads our arrays in place (Vec3 is 3 packed floats).
  rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, mesh.positions.data(), 0,
                             sizeof(Vec3), mesh.positions.size());
  rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, mesh.indices.data(), 0,
                             sizeof(uint32_t) * 3, mesh.indices.size());
  rtcCommitGeometry(g);
  const unsigned id = rtcAttachGeometry(scene_, g);
  rtcReleaseGeometry(g);
  record(id, {HitTarget::Kind::Object, nullptr, geometry_.meshObjects[meshIndex], meshSurface, &mesh});
}

void EmbreeScene::record(unsigned geomID, const GeomInfo& info) {
  if (geoms_.size() <= geomID) geoms_.resize(geomID + 1);
  geoms_[geomID] = info;
}

template <class Shape>
void EmbreeScene::attachShapes(const ShapeGroup<Shape>& group, HitTarget::Kind kind) {
  if (group.empty()) return;
  const bool skipForShadows = kind == HitTarget::Kind::AreaLight;  // lights cast no shadows
  hasUserGeometry_ = hasUserGeometry_ || !skipForShadows;
  RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_USER);
  rtcSetGeometryUserPrimitiveCount(g, unsigned(group.shapes.size()));
  rtcSetGeometryUserData(g, const_cast<ShapeGroup<Shape>*>(&group));
  rtcSetGeometryBoundsFunction(g, detail::shapeBounds<Shape>, nullptr);
  if (skipForShadows) {
    rtcSetGeometryIntersectFunction(g, detail::shapeIntersect<Shape, true>);
    rtcSetGeometryOccludedFunction(g, detail::shapeOccluded<Shape, true>);
  } else {
    rtcSetGeometryIntersectFunction(g, detail::shapeIntersect<Shape, false>);
    rtcSetGeometryOccludedFunction(g, detail::shapeOccluded<Shape, false>);
  }
  rtcCommitGeometry(g);
  const unsigned id = rtcAttachGeometry(scene_, g);
  rtcReleaseGeometry(g);
  record(id, {kind, group.ids.data(), -1, analyticSurface<Shape>, &group});
}

bool EmbreeScene::intersect(const Ray& ray, float tmin, float tmax, RayKind kind, HitRecord& hit,
                            const HitRecord* leaving) const {
  if (!traceable(ray, tmin, tmax)) return false;
  detail::TraceContext ctx;
  rtcInitIntersectContext(&ctx.base);
  if (kind == RayKind::Camera) ctx.base.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  ctx.kind = kind;
  if (leaving) ctx.leave(leaving->geomID, leaving->primID);
  RTCRayHit rh;
  setRay(rh.ray, ray, tmin, tmax);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(asScene(scene_), &ctx.base, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
  hit.t = rh.ray.tfar;
  hit.geomID = rh.hit.geomID;
  hit.primID = rh.hit.primID;
  hit.u = rh.hit.u;
  hit.v = rh.hit.v;
  return true;
}

void EmbreeScene::intersectCameraPacket(const Ray* rays, int count, HitRecord* records, bool* hits) const {
  detail::TraceContext ctx;
  rtcInitIntersectContext(&ctx.base);
  ctx.base.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  ctx.kind = RayKind::Camera;
  RTCRayHit8 rh;
  alignas(32) int valid[kPacketSize];
  for (int i = 0; i < kPacketSize; ++i) {
    const bool use = i < count && traceable(rays[i], 0.0f, std::numeric_limits<float>::infinity());
    valid[i] = use ? -1 : 0;
    const Ray& r = rays[i < count ? i : 0];
    rh.ray.org_x[i] = r.o.x; rh.ray.org_y[i] = r.o.y; rh.ray.org_z[i] = r.o.z;
    rh.ray.dir_x[i] = r.d.x; rh.ray.dir_y[i] = r.d.y; rh.ray.dir_z[i] = r.d.z;
    rh.ray.tnear[i] = 0.0f;
    rh.ray.tfar[i] = std::numeric_limits<float>::infinity();
    rh.ray.time[i] = 0.0f;
    rh.ray.mask[i] = 0xffffffffu;
    rh.ray.id[i] = unsigned(i);
    rh.ray.flags[i] = 0;
    rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
  }
  rtcIntersect8(valid, asScene(scene_), &ctx.base, &rh);
  readHits(rh, valid, count, records, hits);
}

bool EmbreeScene::occluded(const Ray& ray, float tmin, float tmax, const HitRecord* leaving) const {
  if (!traceable(ray, tmin, tmax)) return false;
  detail::TraceContext ctx;
  rtcInitIntersectContext(&ctx.base);
  ctx.kind = RayKind::Shadow;
  if (leaving) ctx.leave(leaving->geomID, leaving->primID);
  RTCRay r;
  setRay(r, ray, tmin, tmax);
  rtcOccluded1(asScene(scene_), &ctx.base, &r);
  return r.tfar < 0;  // Embree sets tfar = -inf on any hit
}

namespace {

// A packet of shadow rays, each leaving its own primitive (TraceContext's lane arrays, by ray id).
struct ShadowPacket {
  detail::TraceContext ctx;
  unsigned leavingGeomID[EmbreeScene::kPacketSize], leavingPrimID[EmbreeScene::kPacketSize];
  alignas(32) int valid[EmbreeScene::kPacketSize];

  ShadowPacket(const Ray* rays, const float* tmax, const HitRecord* const* leaving, int count, RTCRay8& r) {
    rtcInitIntersectContext(&ctx.base);
    ctx.kind = RayKind::Shadow;
    ctx.laneLeavingGeomID = leavingGeomID;
    ctx.laneLeavingPrimID = leavingPrimID;
    for (int i = 0; i < EmbreeScene::kPacketSize; ++i) {
      const int k = i < count ? i : 0;  // lanes past count repeat ray 0, masked off
      const bool use = i < count && traceable(rays[k], 0.0f, tmax[k]);
      valid[i] = use ? -1 : 0;
      const Ray& ray = rays[k];
      r.org_x[i] = ray.o.x; r.org_y[i] = ray.o.y; r.org_z[i] = ray.o.z;
      r.dir_x[i] = ray.d.x; r.dir_y[i] = ray.d.y; r.dir_z[i] = ray.d.z;
      r.tnear[i] = 0.0f;
      r.tfar[i] = tmax[k];
      r.time[i] = 0.0f;
      r.mask[i] = 0xffffffffu;
      r.id[i] = unsigned(i);  // the callbacks find the lane's `leaving` by it
      r.flags[i] = 0;
      leavingGeomID[i] = leaving[k] ? leaving[k]->geomID : RTC_INVALID_GEOMETRY_ID;
      leavingPrimID[i] = leaving[k] ? leaving[k]->primID : 0;
    }
  }
};

}  // namespace

void EmbreeScene::occludedPacket(const Ray* rays, const float* tmax, const HitRecord* const* leaving, int count,
                                 bool* occluded) const {
  RTCRay8 r;
  ShadowPacket p(rays, tmax, leaving, count, r);
  rtcOccluded8(p.valid, asScene(scene_), &p.ctx.base, &r);
  for (int i = 0; i < count; ++i) occluded[i] = p.valid[i] != 0 && r.tfar[i] < 0;  // Embree's tfar = -inf
}

void EmbreeScene::intersectShadowPacket(const Ray* rays, const float* tmax, const HitRecord* const* leaving,
                                        int count, HitRecord* records, bool* hits) const {
  RTCRayHit8 rh;
  ShadowPacket p(rays, tmax, leaving, count, rh.ray);
  for (int i = 0; i < kPacketSize; ++i) {
    rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
  }
  rtcIntersect8(p.valid, asScene(scene_), &p.ctx.base, &rh);
  readHits(rh, p.valid, count, records, hits);
}

SurfaceHit EmbreeScene::surface(const HitRecord& hit, const Ray& ray, bool tangents, bool uvs) const {
  const GeomInfo& g = geoms_[hit.geomID];
  return g.surface(g.data, hit, ray, tangents, uvs);
}

}  // namespace specula
