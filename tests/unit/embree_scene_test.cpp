// The Embree adapter: errors raise, the infinite plane survives Embree's finite-bounds rule,
// visible area lights are seen by camera rays but never block shadow rays, a ray skips the flat
// primitive it leaves and nothing else, and a packet of shadow rays answers as its rays one by one.
#include <gtest/gtest.h>

#include <embree3/rtcore.h>

#include <iterator>
#include <limits>

#include "core/embree/embree_device.h"
#include "core/embree/embree_scene.h"

namespace specula {
namespace {

TEST(EmbreeSceneTest, DeviceErrorsRaise) {
  RTCDevice dev = EmbreeDevice::shared().get();
  EXPECT_THROW(rtcNewGeometry(dev, RTCGeometryType(12345)), EmbreeError);
}

TEST(EmbreeSceneTest, InfinitePlaneIsHitFarAway) {
  GeometrySet g;
  g.group<Plane>().add(Plane({0, -1, 0}, {0, 1, 0}, {0, 0, 0}, {1, 1}), 0);
  const EmbreeScene scene(std::move(g));
  HitRecord hit;
  // Grazing ray that meets the plane 1e6 units away.
  const Ray r{{0, 0, 0}, normalize(Vec3(1, -1e-6f, 0))};
  ASSERT_TRUE(scene.intersect(r, 0, 1e30f, RayKind::Camera, hit));
  EXPECT_NEAR(hit.t, 1e6f, 1e6f * 1e-3f);
  EXPECT_FALSE(scene.intersect({{0, 0, 0}, {0, 1, 0}}, 0, 1e30f, RayKind::Camera, hit));
  EXPECT_TRUE(scene.occluded({{5e5f, 3, -7e5f}, {0, -1, 0}}, 0, 1e30f));
  EXPECT_EQ(scene.target(hit).kind, HitTarget::Kind::Object);
}

TEST(EmbreeSceneTest, AreaLightsAreSeenButNeverBlockShadowRays) {
  GeometrySet g;
  g.areaLights.add(Rectangle({-1, 2, -1}, {2, 0, 0}, {0, 0, 2}), 3);
  g.group<Sphere>().add(Sphere({0, -3, 0}, 1), 0);
  const EmbreeScene scene(std::move(g));
  HitRecord hit;
  const Ray up{{0, 0, 0}, {0, 1, 0}};
  ASSERT_TRUE(scene.intersect(up, 0, 1e30f, RayKind::Camera, hit));
  EXPECT_EQ(scene.target(hit).kind, HitTarget::Kind::AreaLight);
  EXPECT_EQ(scene.target(hit).index, 3);
  EXPECT_NEAR(hit.t, 2.0f, 1e-5);
  EXPECT_FALSE(scene.intersect(up, 0, 1e30f, RayKind::Shadow, hit));
  EXPECT_FALSE(scene.occluded(up, 0, 1e30f));
  EXPECT_TRUE(scene.occluded({{0, 0, 0}, {0, -1, 0}}, 0, 1e30f));
  EXPECT_FALSE(scene.occluded({{0, 0, 0}, {0, -1, 0}}, 0, 1.5f));  // tmax respected
}

// Two floor tiles side by side (A at z in [-1, 1], B at [1, 3]), a ceiling over both at y = 2, and
// a sphere of radius 1 at z = 6.
GeometrySet tilesCeilingAndSphere() {
  GeometrySet g;
  g.group<Rectangle>().add(Rectangle({-1, 0, -1}, {2, 0, 0}, {0, 0, 2}), 0);
  g.group<Rectangle>().add(Rectangle({-1, 0, 1}, {2, 0, 0}, {0, 0, 2}), 1);
  g.group<Rectangle>().add(Rectangle({-1, 2, -1}, {2, 0, 0}, {0, 0, 4}), 2);
  g.group<Sphere>().add(Sphere({0, 0, 6}, 1), 3);
  return g;
}

TEST(EmbreeSceneTest, RayLeavingAFlatPrimitiveSkipsOnlyThatPrimitive) {
  const EmbreeScene scene(tilesCeilingAndSphere());
  HitRecord onA, onSphere, hit;
  ASSERT_TRUE(scene.intersect({{0, 1, 0}, {0, -1, 0}}, 0, 1e30f, RayKind::Camera, onA));
  ASSERT_TRUE(scene.intersect({{0, 0, 3}, {0, 0, 1}}, 0, 1e30f, RayKind::Camera, onSphere));
  // From just below A, upwards: A is in the way unless the ray leaves it; the ceiling never is skipped.
  const Ray up{{0, -1e-3f, 0}, {0, 1, 0}};
  ASSERT_TRUE(scene.intersect(up, 0, 1e30f, RayKind::Secondary, hit));
  EXPECT_EQ(hit.primID, onA.primID);
  ASSERT_TRUE(scene.intersect(up, 0, 1e30f, RayKind::Secondary, hit, &onA));
  EXPECT_NEAR(hit.t, 2.001f, 1e-5);  // the ceiling
  EXPECT_TRUE(scene.occluded(up, 0, 1.0f));
  EXPECT_FALSE(scene.occluded(up, 0, 1.0f, &onA));
  EXPECT_TRUE(scene.occluded(up, 0, 3.0f, &onA));
  // Leaving A does not skip B, a primitive of the same geometry.
  const Ray upB{{0, -1e-3f, 1.5f}, {0, 1, 0}};
  EXPECT_TRUE(scene.occluded(upB, 0, 1.0f, &onA));
  // A sphere is not flat: a ray leaving it inwards still meets its far side.
  const Ray through{{0, 0, 5.001f}, {0, 0, 1}};
  ASSERT_TRUE(scene.intersect(through, 0, 1e30f, RayKind::Secondary, hit, &onSphere));
  EXPECT_EQ(hit.geomID, onSphere.geomID);
  EXPECT_NEAR(hit.t, 1.999f, 1e-4);
  EXPECT_TRUE(scene.occluded(through, 0, 1e30f, &onSphere));
}

TEST(EmbreeSceneTest, ShadowPacketAnswersAsSingleRaysLaneByLane) {
  // Each lane leaves its own primitive (or none), has its own tmax, and some are untraceable: the
  // packets' answers must be occluded()'s and intersect()'s for every lane, whatever its
  // neighbours are.
  const EmbreeScene scene(tilesCeilingAndSphere());
  HitRecord onA, onB, onSphere;
  ASSERT_TRUE(scene.intersect({{0, 1, 0}, {0, -1, 0}}, 0, 1e30f, RayKind::Camera, onA));
  ASSERT_TRUE(scene.intersect({{0, 1, 1.5f}, {0, -1, 0}}, 0, 1e30f, RayKind::Camera, onB));
  ASSERT_TRUE(scene.intersect({{0, 0, 3}, {0, 0, 1}}, 0, 1e30f, RayKind::Camera, onSphere));
  struct Lane {
    Ray ray;
    float tmax;
    const HitRecord* leaving;
  };
  const float inf = std::numeric_limits<float>::infinity();
  const Lane lanes[] = {
      {{{0, -1e-3f, 0}, {0, 1, 0}}, 1.0f, &onA},             // leaves A: free below the ceiling
      {{{0, -1e-3f, 0}, {0, 1, 0}}, 1.0f, nullptr},          // the same ray not leaving A: blocked
      {{{0, -1e-3f, 1.5f}, {0, 1, 0}}, 1.0f, &onA},          // leaving A does not skip B
      {{{0, -1e-3f, 1.5f}, {0, 1, 0}}, 1.0f, &onB},          // leaving B does
      {{{0, -1e-3f, 0}, {0, 1, 0}}, 3.0f, &onA},             // the ceiling within reach
      {{{0, 0, 5.001f}, {0, 0, 1}}, inf, &onSphere},         // a sphere is not flat
      {{{0, 1, 0}, {0, 0, -1}}, inf, nullptr},               // nothing that way
      {{{2e19f, 1, 0}, {0, -1, 0}}, inf, nullptr},           // untraceable: not occluded
  };
  constexpr int n = int(std::size(lanes));
  static_assert(n == EmbreeScene::kPacketSize);
  bool expected[n];
  int blocked = 0;
  for (int i = 0; i < n; ++i) {
    expected[i] = scene.occluded(lanes[i].ray, 0, lanes[i].tmax, lanes[i].leaving);
    blocked += expected[i];
  }
  ASSERT_GT(blocked, 1);
  ASSERT_LT(blocked, n - 1);  // both answers occur, or the comparison proves little
  // Every rotation of the lanes, and every partial packet, gives each ray its own answer.
  for (int shift = 0; shift < n; ++shift) {
    for (int count = 1; count <= n; ++count) {
      Ray rays[n];
      float tmax[n];
      const HitRecord* leaving[n];
      bool occluded[n];
      for (int k = 0; k < count; ++k) {
        const Lane& lane = lanes[(k + shift) % n];
        rays[k] = lane.ray;
        tmax[k] = lane.tmax;
        leaving[k] = lane.leaving;
      }
      scene.occludedPacket(rays, tmax, leaving, count, occluded);
      HitRecord records[n];
      bool hits[n];
      scene.intersectShadowPacket(rays, tmax, leaving, count, records, hits);
      for (int k = 0; k < count; ++k) {
        const Lane& lane = lanes[(k + shift) % n];
        EXPECT_EQ(occluded[k], expected[(k + shift) % n]) << "lane " << k << " of " << count << ", shift " << shift;
        HitRecord single;
        ASSERT_EQ(hits[k], scene.intersect(lane.ray, 0, lane.tmax, RayKind::Shadow, single, lane.leaving))
            << "lane " << k << " of " << count << ", shift " << shift;
        if (!hits[k]) continue;
        EXPECT_EQ(records[k].t, single.t);
        EXPECT_EQ(records[k].geomID, single.geomID);
        EXPECT_EQ(records[k].primID, single.primID);
      }
    }
  }
}

TEST(EmbreeSceneTest, TriangleMeshHitRebuildsTheSurface) {
  GeometrySet g;
  TriangleMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.uvs = {{0, 0}, {1, 0}, {0, 1}};
  m.indices = {{0, 1, 2}};
  g.meshes.push_back(m);
  g.meshObjects.push_back(5);
  const EmbreeScene scene(std::move(g));
  HitRecord hit;
  const Ray r{{0.25f, 0.5f, 2}, {0, 0, -1}};
  ASSERT_TRUE(scene.intersect(r, 0, 1e30f, RayKind::Camera, hit));
  EXPECT_EQ(scene.target(hit).index, 5);
  const SurfaceHit s = scene.surface(hit, r);
  EXPECT_NEAR(s.p.x, 0.25f, 1e-6);
  EXPECT_NEAR(s.p.y, 0.5f, 1e-6);
  EXPECT_NEAR(s.p.z, 0.0f, 1e-6);
  EXPECT_NEAR(s.uv.x, 0.25f, 1e-6);
  EXPECT_NEAR(s.uv.y, 0.5f, 1e-6);
  EXPECT_NEAR(s.ng.z, 1.0f, 1e-6);
}

}  // namespace
}  // namespace specula
