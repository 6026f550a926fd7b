// Known-answer tests for triangle meshes: Embree's barycentrics rebuilt by triangleSurface against a
// long-double Moller-Trumbore reference, rays leaving the surface, degenerate triangles,
// transformMesh and validateMesh.
#include <embree3/rtcore.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "core/geometry/ray.h"
#include "core/geometry/triangle_mesh.h"
#include "support/long_double.h"

using namespace specula;

namespace {

using test::LD;
using test::LV;
using test::Rng;
constexpr float kInf = std::numeric_limits<float>::infinity();

// One Embree scene holding one triangle mesh (the raw API: these tests check the conventions
// triangleSurface relies on, b1 = Embree u, b2 = Embree v, independent of the engine's wrapper).
class EmbreeMesh {
 public:
  explicit EmbreeMesh(const TriangleMesh& m) {
    device_ = rtcNewDevice("threads=1");
    scene_ = rtcNewScene(device_);
    RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                           3 * sizeof(float), m.positions.size()));
    for (size_t i = 0; i < m.positions.size(); ++i) {
      vb[3 * i] = m.positions[i].x, vb[3 * i + 1] = m.positions[i].y, vb[3 * i + 2] = m.positions[i].z;
    }
    auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                              3 * sizeof(unsigned), m.indices.size()));
    for (size_t i = 0; i < m.indices.size(); ++i)
      for (int k = 0; k < 3; ++k) ib[3 * i + k] = m.indices[i][k];
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene_, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(scene_);
  }
  ~EmbreeMesh() {
    rtcReleaseScene(scene_);
    rtcReleaseDevice(device_);
  }
  EmbreeMesh(const EmbreeMesh&) = delete;
  EmbreeMesh& operator=(const EmbreeMesh&) = delete;

  struct Hit {
    bool hit = false;
    float t = 0, u = 0, v = 0;
    unsigned prim = 0;
  };
  Hit trace(Vec3 o, Vec3 d, float tnear = 0.0f) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh{};
    rh.ray.org_x = o.x, rh.ray.org_y = o.y, rh.ray.org_z = o.z;
    rh.ray.dir_x = d.x, rh.ray.dir_y = d.y, rh.ray.dir_z = d.z;
    rh.ray.tnear = tnear;
    rh.ray.tfar = kInf;
    rh.ray.mask = 0xffffffffu;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene_, &ctx, &rh);
    Hit h;
    h.hit = rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
    h.t = rh.ray.tfar, h.u = rh.hit.u, h.v = rh.hit.v, h.prim = rh.hit.primID;
    return h;
  }

 private:
  RTCDevice device_;
  RTCScene scene_;
};

// Long-double Moller-Trumbore: t and barycentrics of o + t d on the plane of triangle `prim`.
struct TriRef {
  bool inside = false;
  LD t = 0, b1 = 0, b2 = 0;
  LD minBary() const { return std::min({1 - b1 - b2, b1, b2}); }
};
TriRef triRef(const TriangleMesh& m, unsigned prim, LV o, LV d) {
  const LV p0(m.positions[m.indices[prim][0]]), p1(m.positions[m.indices[prim][1]]), p2(m.positions[m.indices[prim][2]]);
  const LV e1 = p1 - p0, e2 = p2 - p0, s = o - p0;
  const LV pv = crossL(d, e2);
  const LD det = dotL(e1, pv);
  TriRef r;
  if (det == 0) return r;
  r.b1 = dotL(s, pv) / det;
  const LV qv = crossL(s, e1);
  r.b2 = dotL(d, qv) / det;
  r.t = dotL(e2, qv) / det;
  r.inside = r.b1 >= 0 && r.b2 >= 0 && r.b1 + r.b2 <= 1;
  return r;
}
// Nearest positive hit over the whole mesh.
bool meshRef(const TriangleMesh& m, LV o, LV d, unsigned& prim, TriRef& best) {
  bool any = false;
  for (unsigned i = 0; i < m.indices.size(); ++i) {
    const TriRef r = triRef(m, i, o, d);
    if (r.inside && r.t > 0 && (!any || r.t < best.t)) {
      any = true;
      best = r;
      prim = i;
    }
  }
  return any;
}

// A random convex closed mesh: an octahedron with random semi-axes, rotation and translation,
// outward winding, random per-vertex uvs and (perturbed radial) normals.
TriangleMesh randomOctahedron(Rng& rng, LD maxOffsetOverSize, LD& size) {
  TriangleMesh m;
  size = rng.logUni(1e-2, 1e2);
  const Mat3 rot = Mat3::rotationXYZDegrees(Vec3(float(rng.uni(0, 360)), float(rng.uni(0, 360)), float(rng.uni(0, 360))));
  const LV offset = rng.dir() * (size * rng.logUni(1e-3, maxOffsetOverSize));
  const LV axes[6] = {LV(1, 0, 0), LV(-1, 0, 0), LV(0, 1, 0), LV(0, -1, 0), LV(0, 0, 1), LV(0, 0, -1)};
  for (const LV& a : axes) {
    const LV local = a * (size * rng.logUni(0.2, 1));
    m.positions.push_back(toF(LV(rot * toF(local)) + offset));
    m.normals.push_back(toF(normalizeL(LV(rot * toF(a)) + rng.dir() * 0.3)));
    m.uvs.emplace_back(float(rng.uni(-2, 2)), float(rng.uni(-2, 2)));
  }
  // Faces (x, y, z signs): winding (x, y, z) is outward for the +,+,+ octant.
  const uint32_t X[2] = {0, 1}, Y[2] = {2, 3}, Z[2] = {4, 5};
  for (int sx = 0; sx < 2; ++sx)
    for (int sy = 0; sy < 2; ++sy)
      for (int sz = 0; sz < 2; ++sz) {
        const bool flip = (sx + sy + sz) % 2 == 1;
        if (!flip) m.indices.push_back({X[sx], Y[sy], Z[sz]});
        else m.indices.push_back({X[sx], Z[sz], Y[sy]});
      }
  return m;
}

LV centroid(const TriangleMesh& m) {
  LV c;
  for (const Vec3& p : m.positions) c = c + LV(p);
  return c * (LD(1) / m.positions.size());
}

TEST(TriangleTest, OctahedronWindingIsOutward) {
  Rng rng(1);
  LD size;
  const TriangleMesh m = randomOctahedron(rng, 1, size);
  const LV c = centroid(m);
  for (uint32_t i = 0; i < m.indices.size(); ++i) {
    const SurfaceHit h = triangleSurface(m, i, 1.0f / 3, 1.0f / 3);
    EXPECT_GT(dotL(LV(h.ng), LV(h.p) - c), 0) << "triangle " << i;
  }
}

TEST(TriangleTest, RandomRaysMatchLongDoubleReference) {
  Rng rng(9);
  int hits = 0, misses = 0, disagreements = 0, primSwaps = 0;
  LD maxRelT = 0, maxP = 0, maxN = 0, maxNs = 0, maxUV = 0, maxD = 0, maxDistOverBound = 0;
  for (int s = 0; s < 200; ++s) {
    LD size;
    const TriangleMesh m = randomOctahedron(rng, 1e2, size);
    ASSERT_EQ(validateMesh(m), "");
    const EmbreeMesh em(m);
    const LV c = centroid(m);
    for (int r = 0; r < 100; ++r) {
      const Vec3 of = toF(c + rng.dir() * (size * rng.logUni(1.5, 20)));
      const Vec3 df = toF((c + rng.dir() * (size * rng.uni(0, 1.2)) - LV(of)) * rng.logUni(1e-2, 1e2));
      const EmbreeMesh::Hit eh = em.trace(of, df);
      unsigned refPrim = 0;
      TriRef ref;
      const bool refHit = meshRef(m, LV(of), LV(df), refPrim, ref);
      if (eh.hit != refHit) {
        ++disagreements;
        EXPECT_LT(ref.minBary(), 1e-5L) << "hit/miss disagreement away from an edge";
        continue;
      }
      if (!refHit) {
        ++misses;
        continue;
      }
      ++hits;
      const LD relT = std::fabs(eh.t - ref.t) / ref.t;
      maxRelT = std::max(maxRelT, relT);
      EXPECT_LT(relT, 1e-5L);
      if (eh.prim != refPrim) {  // the neighbour across an edge
        ++primSwaps;
        EXPECT_LT(ref.minBary(), 1e-5L);
        continue;
      }
      const SurfaceHit h = triangleSurface(m, eh.prim, eh.u, eh.v);
      const auto& tri = m.indices[eh.prim];
      const LV p0(m.positions[tri[0]]), p1(m.positions[tri[1]]), p2(m.positions[tri[2]]);
      const LV pRef = LV(of) + LV(df) * ref.t;
      const LD scale = lengthL(absL(p0) + absL(p1) + absL(p2));
      maxP = std::max(maxP, diffL(h.p, pRef) / scale);
      EXPECT_LT(diffL(h.p, pRef) / scale, 1e-5L);
      const LV nRef = normalizeL(crossL(p1 - p0, p2 - p0));
      maxN = std::max(maxN, diffL(h.ng, nRef));
      EXPECT_LT(diffL(h.ng, nRef), 1e-6L);
      // On the triangle's plane within the error box.
      const LD dist = std::fabs(dotL(nRef, LV(h.p) - p0)), bound = dotL(absL(LV(h.ng)), LV(h.pError));
      maxDistOverBound = std::max(maxDistOverBound, dist / bound);
      EXPECT_LE(dist, bound);
      // Shading normal and uv at Embree's barycentrics (exact interpolation in long double).
      const LD b1 = eh.u, b2 = eh.v, b0 = 1 - b1 - b2;
      LV nsRef = normalizeL(LV(m.normals[tri[0]]) * b0 + LV(m.normals[tri[1]]) * b1 + LV(m.normals[tri[2]]) * b2);
      if (dotL(nsRef, nRef) < 0) nsRef = nsRef * -1;
      maxNs = std::max(maxNs, diffL(h.ns, nsRef));
      EXPECT_LT(diffL(h.ns, nsRef), 1e-6L);
      ASSERT_TRUE(h.hasUV);
      const LV uv0(m.uvs[tri[0]].x, m.uvs[tri[0]].y, 0), uv1(m.uvs[tri[1]].x, m.uvs[tri[1]].y, 0),
          uv2(m.uvs[tri[2]].x, m.uvs[tri[2]].y, 0);
      const LV uvRef = uv0 * b0 + uv1 * b1 + uv2 * b2;
      const LD errUV = std::max(std::fabs(h.uv.x - uvRef.x), std::fabs(h.uv.y - uvRef.y));
      maxUV = std::max(maxUV, errUV);
      EXPECT_LT(errUV, 1e-5L);
      // dp/du, dp/dv against central differences of P(u, v): invert uv -> barycentrics exactly.
      const LD a11 = uv1.x - uv0.x, a12 = uv2.x - uv0.x, a21 = uv1.y - uv0.y, a22 = uv2.y - uv0.y;
      const LD det = a11 * a22 - a12 * a21;
      if (std::fabs(det) < 1e-3L) continue;  // nearly degenerate uv map: derivatives ill-conditioned
      auto P = [&](LD u, LD v) {
        const LD du = u - uv0.x, dv = v - uv0.y;
        const LD c1 = (a22 * du - a12 * dv) / det, c2 = (a11 * dv - a21 * du) / det;
        return p0 * (1 - c1 - c2) + p1 * c1 + p2 * c2;
      };
      const LD e = 1e-4L;
      const LV fdU = (P(uvRef.x + e, uvRef.y) - P(uvRef.x - e, uvRef.y)) * (1 / (2 * e));
      const LV fdV = (P(uvRef.x, uvRef.y + e) - P(uvRef.x, uvRef.y - e)) * (1 / (2 * e));
      const LD errD = std::max(diffL(h.dpdu, fdU) / lengthL(fdU), diffL(h.dpdv, fdV) / lengthL(fdV));
      // The float solve loses ~eps / |det| relative; the uv map conditioning bounds it.
      const LD cond = (std::fabs(a11) + std::fabs(a12)) * (std::fabs(a21) + std::fabs(a22)) / std::fabs(det);
      maxD = std::max(maxD, errD / cond);
      EXPECT_LT(errD, 1e-6L * cond + 1e-6L);
    }
  }
  EXPECT_GT(hits, 5000);
  EXPECT_GT(misses, 5000);
  std::printf("[triangle] hits %d misses %d disagreements %d neighbour swaps %d: max rel t (Embree) %.3Le, "
              "point %.3Le, ng %.3Le, ns %.3Le, uv %.3Le, tangents / uv conditioning %.3Le, distance / pError "
              "bound %.3Lf\n",
              hits, misses, disagreements, primSwaps, maxRelT, maxP, maxN, maxNs, maxUV, maxD, maxDistOverBound);
}

// From an Embree hit on a closed convex mesh, a ray going inward (origin from offsetRayOrigin)
// must hit the far side at the exact t, never its own triangle; a ray going outward must miss.
TEST(TriangleTest, RaysLeavingTheSurfaceNeverSelfIntersect) {
  Rng rng(12);
  int inward = 0;
  LD maxRel = 0;
  for (int s = 0; s < 300; ++s) {
    LD size;
    const TriangleMesh m = randomOctahedron(rng, 1e4, size);
    const EmbreeMesh em(m);
    const LV c = centroid(m);
    for (int r = 0; r < 20; ++r) {
      const Vec3 of = toF(c + rng.dir() * (size * rng.logUni(1.5, 20)));
      const Vec3 df = toF(c + rng.dir() * (size * rng.uni(0, 0.2)) - LV(of));
      const EmbreeMesh::Hit eh = em.trace(of, df);
      if (!eh.hit) continue;
      // Next to an edge the offset along this face's normal may cross the neighbouring face.
      if (std::min({1 - eh.u - eh.v, eh.u, eh.v}) < 1e-3f) continue;
      const SurfaceHit h = triangleSurface(m, eh.prim, eh.u, eh.v);
      for (int k = 0; k < 4; ++k) {
        LV w = rng.dir();
        if (k >= 2) w = normalizeL(w - LV(h.ng) * (dotL(w, LV(h.ng)) * (1 - 1e-2)));  // grazing
        if (dotL(w, LV(h.ng)) > 0) w = w * -1;
        const Vec3 win = toF(w);
        const Vec3 oin = offsetRayOrigin(h.p, h.pError, h.ng, win);
        const EmbreeMesh::Hit in = em.trace(oin, win);
        unsigned refPrim;
        TriRef ref;
        ASSERT_TRUE(meshRef(m, LV(oin), LV(win), refPrim, ref));
        ASSERT_TRUE(in.hit) << "inward ray escaped";
        EXPECT_NE(in.prim, eh.prim) << "self-hit at t=" << in.t;
        EXPECT_GT(in.t, 0.5 * ref.t) << "self-hit";
        // Embree's float test: t is good to ~eps of the coordinates over the incidence cosine.
        const auto& ft = m.indices[refPrim];
        const LV q0(m.positions[ft[0]]), q1(m.positions[ft[1]]), q2(m.positions[ft[2]]);
        const LD cosFar = std::fabs(dotL(normalizeL(crossL(q1 - q0, q2 - q0)), normalizeL(LV(win))));
        const LD coords = lengthL(LV(oin)) + lengthL(absL(q0) + absL(q1) + absL(q2));
        const LD tol = 1e-6L + 16 * (std::numeric_limits<float>::epsilon() / 2) * coords / (ref.t * lengthL(LV(win)) * cosFar);
        const LD rel = std::fabs(in.t - ref.t) / ref.t;
        maxRel = std::max(maxRel, rel / tol);
        EXPECT_LT(rel, tol);
        ++inward;
        const Vec3 wout = -win;
        const EmbreeMesh::Hit out = em.trace(offsetRayOrigin(h.p, h.pError, h.ng, wout), wout);
        EXPECT_FALSE(out.hit) << "outward ray hit triangle " << out.prim << " at t=" << out.t;
      }
    }
  }
  EXPECT_GT(inward, 10000);
  std::printf("[triangle] leaving rays through Embree: %d inward, far side max rel t / conditioned tol %.3Lf\n", inward, maxRel);
}

TEST(TriangleTest, DegenerateTrianglesGiveFiniteNormals) {
  TriangleMesh m;
  m.positions = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2},              // collinear
                 {5, 5, 5}, {5, 5, 5}, {5, 5, 5},              // coincident
                 {0, 0, 0}, {1e-30f, 0, 0}, {0, 1e-30f, 0},    // cross product underflows
                 {0, 0, 0}, {1e30f, 0, 0}, {0, 1e30f, 0},      // cross product overflows
                 {0, 0, 0}, {1, 0, 0}, {0, 1, 0}};             // a normal one
  for (uint32_t i = 0; i < 5; ++i) m.indices.push_back({3 * i, 3 * i + 1, 3 * i + 2});
  for (uint32_t i = 0; i < 5; ++i) {
    const SurfaceHit h = triangleSurface(m, i, 0.25f, 0.25f);
    EXPECT_TRUE(isFinite(h.ng) && isFinite(h.ns) && isFinite(h.p) && isFinite(h.pError)) << "triangle " << i;
    EXPECT_NEAR(length(h.ng), 1.0f, 1e-6f) << "triangle " << i;
    EXPECT_FALSE(h.hasUV);
    EXPECT_EQ(h.uv.x, 0.0f);
    EXPECT_EQ(h.dpdu, Vec3(0.0f));
    EXPECT_EQ(h.dpdv, Vec3(0.0f));
  }
  EXPECT_EQ(triangleSurface(m, 2, 0.25f, 0.25f).ng, Vec3(0, 0, 1));
  EXPECT_EQ(triangleSurface(m, 3, 0.25f, 0.25f).ng, Vec3(0, 0, 1));
  EXPECT_EQ(triangleSurface(m, 4, 0.25f, 0.25f).ng, Vec3(0, 0, 1));
  EXPECT_EQ(triangleSurface(m, 4, 0.25f, 0.5f).p, Vec3(0.25f, 0.5f, 0));
  // Degenerate uv mapping (all corners share one uv): uv reported, derivatives left zero.
  m.uvs.assign(m.positions.size(), Vec2(0.5f, 0.5f));
  const SurfaceHit h = triangleSurface(m, 4, 0.2f, 0.3f);
  EXPECT_TRUE(h.hasUV);
  EXPECT_FLOAT_EQ(h.uv.x, 0.5f);
  EXPECT_EQ(h.dpdu, Vec3(0.0f));
  // A proper uv map on the unit right triangle: dp/du = x, dp/dv = y.
  m.uvs[12] = Vec2(0, 0), m.uvs[13] = Vec2(1, 0), m.uvs[14] = Vec2(0, 1);
  const SurfaceHit h2 = triangleSurface(m, 4, 0.2f, 0.3f);
  EXPECT_FLOAT_EQ(h2.uv.x, 0.2f);
  EXPECT_FLOAT_EQ(h2.uv.y, 0.3f);
  EXPECT_LT(length(h2.dpdu - Vec3(1, 0, 0)), 1e-6f);
  EXPECT_LT(length(h2.dpdv - Vec3(0, 1, 0)), 1e-6f);
}

TEST(TriangleTest, ShadingNormalFollowsGeometricHemisphere) {
  TriangleMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.indices = {{0, 1, 2}};
  m.normals = {{0, 0, -1}, {0, 0, -1}, {0, 0, -1}};  // authored against the winding
  SurfaceHit h = triangleSurface(m, 0, 0.3f, 0.3f);
  EXPECT_EQ(h.ng, Vec3(0, 0, 1));
  EXPECT_EQ(h.ns, Vec3(0, 0, 1));
  // Interpolated normals that cancel (n0 = -n1, b0 = b1 = 0.5) fall back to ng.
  m.normals = {{1, 0, 0}, {-1, 0, 0}, {0, 0, 1}};
  h = triangleSurface(m, 0, 0.5f, 0.0f);
  EXPECT_EQ(h.ns, h.ng);
  // Tilted normals are interpolated and normalised.
  m.normals = {{1, 0, 1}, {1, 0, 1}, {1, 0, 1}};
  h = triangleSurface(m, 0, 0.2f, 0.2f);
  EXPECT_LT(length(h.ns - normalize(Vec3(1, 0, 1))), 1e-6f);
}

// The shadow terminator's lift (Hanika 2021): p' = sum b_i (p - min(0, (p - p_i).n_i) n_i), worked out
// by hand for a face of the octahedron inscribed in the unit sphere.
TEST(TriangleTest, ShadowLiftFollowsTheCornersTangentPlanes) {
  TriangleMesh m;
  for (int i = 0; i < 3; ++i) m.positions.push_back(Vec3(i == 0, i == 1, i == 2));
  m.indices.push_back({0, 1, 2});
  // Flat shading: no lift at all, bit for bit (shadow rays start where they always did).
  Rng rng(31);
  for (int i = 0; i < 1000; ++i) {
    const float b1 = float(rng.uni(0, 1)), b2 = float(rng.uni(0, 1 - b1));
    const SurfaceHit h = triangleSurface(m, 0, b1, b2);
    ASSERT_EQ(h.shadowLift[0], Vec3(0.0f));
    ASSERT_EQ(h.shadowLift[1], Vec3(0.0f));
  }
  // Radial normals (a convex surface): at the centroid p = (1,1,1)/3 lies 2/3 below each corner's
  // tangent plane, so p' = p + (2/9)(1,1,1) = (5/9)(1,1,1); nothing moves on the back side.
  for (const Vec3& p : m.positions) m.normals.push_back(p);
  SurfaceHit h = triangleSurface(m, 0, 1.0f / 3, 1.0f / 3);
  EXPECT_LT(test::diffL(h.p + h.shadowLift[0], LV(5, 5, 5) * (1.0L / 9)), 1e-6L);
  EXPECT_EQ(h.shadowLift[1], Vec3(0.0f));
  // At a corner p is on that corner's plane: no lift.
  h = triangleSurface(m, 0, 0.0f, 0.0f);
  EXPECT_EQ(h.shadowLift[0], Vec3(0.0f));
  // Normals leaning towards the centre (a bowl seen from inside, ng's side): p lies above every
  // corner's plane, so the front does not move and the back side is lifted away from ng.
  const Vec3 c = Vec3(1.0f / 3);
  m.normals.clear();
  for (const Vec3& p : m.positions) m.normals.push_back(normalize(h.ng * 2.0f - (p - c)));
  h = triangleSurface(m, 0, 0.25f, 0.4f);
  EXPECT_EQ(h.shadowLift[0], Vec3(0.0f));
  EXPECT_LT(dot(h.shadowLift[1], h.ng), -1e-3f);
}

TEST(MeshTest, TransformMeshMapsPointsAndNormals) {
  Rng rng(77);
  for (int i = 0; i < 200; ++i) {
    TriangleMesh m;
    const LV p0 = rng.dir(), p1 = rng.dir(), p2 = rng.dir();
    m.positions = {toF(p0), toF(p1), toF(p2)};
    m.indices = {{0, 1, 2}};
    const Vec3 n = triangleSurface(m, 0, 0.3f, 0.3f).ng;
    m.normals = {n, n, n};
    Vec3 scale(float(rng.logUni(0.1, 10)), float(rng.logUni(0.1, 10)), float(rng.logUni(0.1, 10)));
    if (i % 2) scale.x = -scale.x;  // mirroring
    const Affine xf = Affine::trs(toF(rng.dir() * 10), Vec3(float(rng.uni(0, 360)), float(rng.uni(0, 360)),
                                                           float(rng.uni(0, 360))), scale);
    TriangleMesh t = m;
    transformMesh(t, xf);
    ASSERT_EQ(validateMesh(t), "");
    for (size_t k = 0; k < 3; ++k) {
      const Vec3 expect = xf.point(m.positions[k]);
      EXPECT_LT(length(t.positions[k] - expect), 1e-5f * (1 + length(expect)));
    }
    // The transformed normal is the normal of the transformed triangle, and the (possibly swapped)
    // winding still agrees with it.
    const SurfaceHit h = triangleSurface(t, 0, 0.3f, 0.3f);
    EXPECT_NEAR(length(t.normals[0]), 1.0f, 1e-6f);
    EXPECT_GT(dot(h.ng, t.normals[0]), 1 - 1e-4f) << "case " << i << (i % 2 ? " (mirrored)" : "");
    EXPECT_GT(dot(h.ns, h.ng), 1 - 1e-4f);
  }
  // A singular transform leaves finite (zero or unit) normals.
  TriangleMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.indices = {{0, 1, 2}};
  m.normals = {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}};
  transformMesh(m, Affine::trs(Vec3(0.0f), Vec3(0.0f), Vec3(1, 1, 0)));
  for (const Vec3& n : m.normals) EXPECT_TRUE(isFinite(n));
}

TEST(MeshTest, ValidateMeshReportsProblems) {
  TriangleMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  m.indices = {{0, 1, 2}, {1, 3, 2}};
  EXPECT_EQ(validateMesh(m), "");
  TriangleMesh bad = m;
  bad.indices[1][1] = 12;
  const std::string msg = validateMesh(bad);
  EXPECT_NE(msg.find("index 12"), std::string::npos) << msg;
  EXPECT_NE(msg.find("triangle 1"), std::string::npos) << msg;
  EXPECT_NE(msg.find("4 vertices"), std::string::npos) << msg;
  bad = m;
  bad.normals = {{0, 0, 1}};
  EXPECT_NE(validateMesh(bad).find("normals"), std::string::npos);
  bad = m;
  bad.uvs = {{0, 0}, {1, 0}, {0, 1}};
  EXPECT_NE(validateMesh(bad).find("uvs"), std::string::npos);
  bad = m;
  bad.positions[2].y = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(validateMesh(bad).find("vertex 2"), std::string::npos);
  bad = m;
  bad.normals.assign(4, Vec3(0, 0, 1));
  bad.normals[3].z = kInf;
  EXPECT_NE(validateMesh(bad).find("normal 3"), std::string::npos);
  bad = m;
  bad.uvs.assign(4, Vec2(0, 0));
  bad.uvs[0].x = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(validateMesh(bad).find("uv 0"), std::string::npos);
}

}  // namespace
