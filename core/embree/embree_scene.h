#pragma once
// One Embree scene per job: built and committed once, then traced read-only from every render
// thread. Hits are two-phase: Embree (and our user-geometry callbacks) find only t and the
// primitive; surface() rebuilds p, normals, uv and tangents once, for the closest hit.
#include <atomic>
#include <cstdint>
#include <memory>
#include <vector>

#include "core/embree/geometry_set.h"
#include "core/geometry/ray.h"
#include "core/geometry/surface_hit.h"

struct RTCSceneTy;
struct RTCDeviceTy;

namespace specula {

enum class RayKind : uint8_t { Camera, Secondary, Shadow };

struct HitRecord {
  float t = 0;
  uint32_t geomID = 0, primID = 0;
  float u = 0, v = 0;  // triangle barycentrics
};

struct HitTarget {
  enum class Kind : uint8_t { Object, AreaLight } kind;
  int index;  // object index or light index
};

class EmbreeDevice;

class EmbreeScene {
 public:
  // memoryCapBytes > 0: the scene is built on a device of its own whose memory monitor caps the
  // scene's Embree memory; a build over the cap throws SceneMemoryLimitError. 0: the shared device.
  explicit EmbreeScene(GeometrySet geometry, size_t memoryCapBytes = 0);
  ~EmbreeScene();
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  // Closest hit with t in [tmin, tmax]. Shadow rays never see area lights. `leaving`: the hit the
  // ray starts from, if any; when that primitive is flat (Shape::kFlat) it is skipped, not solved
  // for (the ray's offset origin puts it behind the ray anyway).
  bool intersect(const Ray& ray, float tmin, float tmax, RayKind kind, HitRecord& hit,
                 const HitRecord* leaving = nullptr) const;
  // Closest hits of up to kPacketSize camera rays, t in [0, inf), traced as one coherent packet
  // (rtcIntersect8). hits[i] is false for a miss or an untraceable ray, as intersect() would say.
  static constexpr int kPacketSize = 8;
  void intersectCameraPacket(const Ray* rays, int count, HitRecord* records, bool* hits) const;
  // Any hit in [tmin, tmax] (area lights ignored): opaque visibility.
  bool occluded(const Ray& ray, float tmin, float tmax, const HitRecord* leaving = nullptr) const;
  // occluded(rays[i], 0, tmax[i], leaving[i]) into occluded[i] for count <= kPacketSize rays traced
  // as one packet (rtcOccluded8): the shadow rays of neighbouring pixels' hits.
  void occludedPacket(const Ray* rays, const float* tmax, const HitRecord* const* leaving, int count,
                      bool* occluded) const;
  // intersect(rays[i], 0, tmax[i], RayKind::Shadow, records[i], leaving[i]) into hits[i] and
  // records[i] the same way: the first step of shadow rays' walks through transmissive surfaces.
  void intersectShadowPacket(const Ray* rays, const float* tmax, const HitRecord* const* leaving, int count,
                             HitRecord* records, bool* hits) const;

  // tangents = false lets triangle hits skip dpdu/dpdv, uvs = false their uv too (then hasUV is
  // false); analytic shapes always compute both.
  SurfaceHit surface(const HitRecord& hit, const Ray& ray, bool tangents = true, bool uvs = true) const;
  HitTarget target(const HitRecord& hit) const {  // inline: once per hit
    const GeomInfo& g = geoms_[hit.geomID];
    return {g.kind, g.ids ? g.ids[hit.primID] : g.object};
  }
  const GeometrySet& geometry() const { return geometry_; }
  bool hasUserGeometry() const { return hasUserGeometry_; }

 private:
  // One dispatch record per Embree geometry: what a hit on it is (an object or a visible light,
  // by primitive through `ids`, or `object` for a whole mesh) and how its surface is rebuilt.
  using SurfaceFn = SurfaceHit (*)(const void* data, const HitRecord& hit, const Ray& ray, bool tangents,
                                   bool uvs);
  struct GeomInfo {
    HitTarget::Kind kind = HitTarget::Kind::Object;
    const int* ids = nullptr;
    int object = -1;
    SurfaceFn surface = nullptr;
    const void* data = nullptr;  // the ShapeGroup or the TriangleMesh
  };
  void build();  // creates, fills and commits scene_
  void attachMesh(int meshIndex);
  template <class Shape>
  void attachShapes(const ShapeGroup<Shape>& group, HitTarget::Kind kind);
  void record(unsigned geomID, const GeomInfo& info);

  GeometrySet geometry_;
  std::vector<GeomInfo> geoms_;  // indexed by Embree geomID
  std::unique_ptr<EmbreeDevice> ownDevice_;  // with a memory cap; outlives scene_
  RTCDeviceTy* device_ = nullptr;
  RTCSceneTy* scene_ = nullptr;
  bool hasUserGeometry_ = false;
};

}  // namespace specula
