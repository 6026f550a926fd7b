// Case 7: rays through the edges and vertices of closed triangle meshes (a box, a rotated box, an
// icosphere; at the origin and 1e3 away), through Embree.
//
// Correct answer: a closed mesh has no holes, so every ray that passes through it, in particular
// one aimed exactly at a shared vertex or at a point of a shared edge, hits some triangle; from
// inside, no ray escapes. (The aim point is a float near the edge, so the ray passes within an ulp
// of it: one of the triangles sharing the edge must take it. Vertices are shared by index, so both
// triangles see bit-identical edges.)
//  * Direct: rays from points around the mesh and from its centre aimed at every vertex and at
//    points along every edge: no miss.
//  * Rendered: a camera inside a closed box room / icosphere (unlit black walls, white background),
//    swept over 16 sub-pixel offsets of its view direction so that pixel centres cross edges and
//    the corners at every phase: every pixel is black (no background leaks through a seam).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <random>

#include "core/embree/embree_scene.h"
#include "support/robustness_scenes.h"

namespace specula {
namespace {

using test::LD;
using test::LV;
constexpr float kInf = std::numeric_limits<float>::infinity();

TriangleMesh rotated(TriangleMesh m, Vec3 centre, Vec3 deg) {
  const Mat3 r = Mat3::rotationXYZDegrees(deg);
  for (Vec3& p : m.positions) p = centre + r * (p - centre);
  return m;
}

struct Case {
  std::string name;
  TriangleMesh mesh;
  Vec3 centre;
  float size;
};

std::vector<Case> cases() {
  std::vector<Case> out;
  for (Vec3 c : {Vec3(0, 0, 0), Vec3(1e3f, -700, 300)}) {
    const std::string at = " at " + std::to_string(int(c.x));
    out.push_back({"box" + at, test::boxMesh(c - Vec3(1), c + Vec3(1)), c, 1});
    out.push_back({"rotated box" + at, rotated(test::boxMesh(c - Vec3(1, 0.5f, 2), c + Vec3(1, 0.5f, 2)), c, {17, 33, -49}), c,
                   0.5f});
    out.push_back({"icosphere" + at, test::icosphereMesh(c, 1.5f, 2), c, 1.5f});
  }
  return out;
}

TEST(MeshWatertightTest, RaysAimedAtEdgesAndVerticesAlwaysHit) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> uni(-1, 1);
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    GeometrySet g;
    g.meshes.push_back(c.mesh);
    g.meshObjects.push_back(0);
    const EmbreeScene scene(std::move(g));
    std::map<std::pair<uint32_t, uint32_t>, int> edges;
    for (const auto& tri : c.mesh.indices)
      for (int k = 0; k < 3; ++k) ++edges[{std::min(tri[k], tri[(k + 1) % 3]), std::max(tri[k], tri[(k + 1) % 3])}];
    for (const auto& e : edges) ASSERT_EQ(e.second, 2) << "the mesh is not closed";
    // Faces around each vertex and each edge, with their unit normals (long double).
    std::vector<LV> faceN;
    std::vector<std::vector<int>> vertexFaces(c.mesh.positions.size());
    std::map<std::pair<uint32_t, uint32_t>, std::vector<int>> edgeFaces;
    for (int f = 0; f < int(c.mesh.indices.size()); ++f) {
      const auto& tri = c.mesh.indices[f];
      const LV p0(c.mesh.positions[tri[0]]), p1(c.mesh.positions[tri[1]]), p2(c.mesh.positions[tri[2]]);
      faceN.push_back(test::normalizeL(test::crossL(p1 - p0, p2 - p0)));
      for (int k = 0; k < 3; ++k) {
        vertexFaces[tri[k]].push_back(f);
        edgeFaces[{std::min(tri[k], tri[(k + 1) % 3]), std::max(tri[k], tri[(k + 1) % 3])}].push_back(f);
      }
    }
    // Targets: every vertex, and points along every edge (near its ends, at thirds, random), each
    // with the faces that meet there.
    struct Target {
      Vec3 q;
      std::vector<int> faces;
    };
    std::vector<Target> targets;
    for (size_t v = 0; v < c.mesh.positions.size(); ++v) targets.push_back({c.mesh.positions[v], vertexFaces[v]});
    for (const auto& e : edgeFaces) {
      const Vec3 a = c.mesh.positions[e.first.first], b = c.mesh.positions[e.first.second];
      for (float s : {1e-6f, 1e-3f, 1.0f / 3, 0.5f, 0.999f, float(0.5 + 0.5 * uni(rng))}) {
        // Near an end the float aim point may be the vertex itself (1e-6 of an edge is below an ulp
        // at 1e3): then every face around that vertex is met there.
        std::vector<int> faces = e.second;
        if (s < 0.01f) faces.insert(faces.end(), vertexFaces[e.first.first].begin(), vertexFaces[e.first.first].end());
        if (s > 0.99f) faces.insert(faces.end(), vertexFaces[e.first.second].begin(), vertexFaces[e.first.second].end());
        targets.push_back({a + (b - a) * s, faces});
      }
    }
    // Origins: the centre (rays must not escape) and points around the mesh (rays must not pass).
    std::vector<Vec3> origins = {c.centre};
    for (int i = 0; i < 12; ++i) {
      const Vec3 dir = normalize(Vec3(float(uni(rng)), float(uni(rng)), float(uni(rng))));
      origins.push_back(c.centre + dir * (6 * c.size));
    }
    int rays = 0, misses = 0, silhouettes = 0;
    for (const Vec3& o : origins)
      for (const Target& tg : targets) {
        // A ray that crosses the surface at the edge / vertex sees all the faces there from the same
        // side; if they face both ways the point is on the silhouette and the ray only touches the
        // mesh, where a miss is as right as a hit.
        const LV d = test::normalizeL(LV(tg.q) - LV(o));
        int front = 0, back = 0;
        for (int f : tg.faces) {
          const LD cs = test::dotL(faceN[f], d);
          front += cs < -1e-3L ? 1 : 0;
          back += cs > 1e-3L ? 1 : 0;
        }
        if (front != int(tg.faces.size()) && back != int(tg.faces.size())) {
          ++silhouettes;
          continue;
        }
        const Ray ray{o, tg.q - o};
        HitRecord rec;
        ++rays;
        if (!scene.intersect(ray, 0, kInf, RayKind::Camera, rec)) {
          ++misses;
          if (misses < 6) {
            LD mn = 1;
            for (int f : tg.faces) mn = std::min(mn, std::fabs(test::dotL(faceN[f], d)));
            std::printf("  miss: origin %s, %zu faces, min |cos| %.3Lf, q %.9g %.9g %.9g\n", o == c.centre ? "centre" : "outside",
                        tg.faces.size(), mn, tg.q.x, tg.q.y, tg.q.z);
          }
        }
      }
    std::printf("[%s] %zu vertices, %zu edges: %d rays through edges/vertices (%d silhouette skipped), %d misses\n",
                c.name.c_str(), c.mesh.positions.size(), edges.size(), rays, silhouettes, misses);
    EXPECT_EQ(misses, 0) << "rays leaked through edges or vertices";
  }
}

TEST(MeshWatertightTest, CameraInsideAClosedMeshSeesNoBackground) {
  for (const Case& c : cases()) {
    if (c.name.rfind("rotated", 0) == 0) continue;  // the room and the icosphere are enough here
    SCOPED_TRACE(c.name);
    int leaks = 0;
    for (int sweep = 0; sweep < 16; ++sweep) {
      SceneDesc d = test::baseScene(48, 48);
      d.background = Color(1.0f);
      d.camera.position = c.centre + Vec3(0.1f, -0.05f, 0.2f) * c.size;
      // Look at a corner (a vertex where 6 triangles meet for the box) and sweep sub-pixel steps.
      const float step = 1.0f / 16 * 2 * std::tan(35 * float(M_PI) / 180) / 48;  // 1/16 px at unit distance
      const Vec3 corner = c.mesh.positions[7];
      const Vec3 dir = normalize(corner - d.camera.position);
      d.camera.lookAt = d.camera.position + dir + Vec3(step * sweep, step * sweep * 0.37f, 0);
      d.camera.up = {0, 1, 0};
      d.camera.fovDeg = 70;
      test::addMesh(d, c.mesh, test::addMaterial(d, test::diffuse(0.0f)));
      const FloatImage img = test::renderScene(d);
      for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 48; ++x) leaks += img.at(x, y) == Color(0.0f) ? 0 : 1;
    }
    EXPECT_EQ(leaks, 0) << "background pixels seen from inside a closed mesh";
  }
}

TEST(MeshWatertightTest, PixelCentresExactlyOnAFaceDiagonalSeeTheWall) {
  // The camera sits in the plane x = y of a box room (at its centre, then slid along (1, 1, 0)) and
  // looks along -z at the back wall, whose two triangles share the diagonal from (lo, lo) to (hi, hi):
  // every pixel (i, i) of the square image has d.x = d.y, so its ray lies in the plane x = y and meets
  // the wall exactly on the shared edge. Correct answer: black (the wall), for every pixel and slide.
  for (Vec3 c : {Vec3(0, 0, 0), Vec3(1e3f, -700, 300)}) {
    SCOPED_TRACE("box at " + std::to_string(c.x));
    int leaks = 0, diagonalRays = 0;
    for (int slide = 0; slide < 16; ++slide) {
      SceneDesc d = test::baseScene(64, 64);
      d.background = Color(1.0f);
      const float s = 0.0137f * slide;
      d.camera.position = c + Vec3(s, s, 0);
      d.camera.lookAt = d.camera.position + Vec3(0, 0, -1);
      d.camera.up = {0, 1, 0};
      d.camera.fovDeg = 80;
      test::addMesh(d, test::boxMesh(c - Vec3(1), c + Vec3(1)), test::addMaterial(d, test::diffuse(0.0f)));
      const PreparedScene prepared(d);
      const FloatImage img = test::renderScene(d);
      for (int i = 0; i < 64; ++i) {
        const Ray r = prepared.camera().generate(i + 0.5f, 63 - i + 0.5f);  // rows count down: sx = sy
        diagonalRays += r.d.x == r.d.y ? 1 : 0;
      }
      for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) leaks += img.at(x, y) == Color(0.0f) ? 0 : 1;
    }
    std::printf("[box at %g] %d pixel rays exactly on a face diagonal, %d leaks\n", c.x, diagonalRays, leaks);
    EXPECT_EQ(diagonalRays, 64 * 16);
    EXPECT_EQ(leaks, 0);
  }
}

}  // namespace
}  // namespace specula
