// Mesh objects: inline arrays, files (OBJ, PLY) inside the asset root, transforms, limits.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "api/scene_loader.h"
#include "support/loader_errors.h"

using namespace specula;
using namespace specula::api;
using json = nlohmann::json;
namespace fs = std::filesystem;

namespace {

using test::issuesOf;
using test::onlyIssue;

const fs::path kDataDir = fs::path(SPECULA_SOURCE_DIR) / "tests/data/loader";

json sceneWith(json objects) {
  json doc = test::minimalScene();
  doc["objects"] = std::move(objects);
  return doc;
}

json mesh(json keys) {
  keys["type"] = "mesh";
  keys["material"] = json::object();
  return keys;
}

json quad() {
  return {{"vertices", {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}}, {"indices", {{0, 1, 2}, {0, 2, 3}}}};
}

LoadOptions dataOptions() {
  LoadOptions o;
  o.assetRoot = kDataDir;
  return o;
}

const TriangleMesh& meshOf(const SceneDesc& s, size_t i) { return std::get<MeshDesc>(s.objects.at(i).shape).mesh; }

void expectNear(Vec3 a, Vec3 b, float tol = 1e-5f) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

}  // namespace

TEST(SceneLoaderMesh, InlineArrays) {
  json keys = quad();
  keys["normals"] = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  keys["uvs"] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  const SceneDesc s = parseScene(sceneWith({mesh(keys)}), {});
  const TriangleMesh& m = meshOf(s, 0);
  ASSERT_EQ(m.positions.size(), 4u);
  EXPECT_EQ(m.positions[2], test::cameraRelative(s, Vec3(1, 1, 0)));
  ASSERT_EQ(m.indices.size(), 2u);
  EXPECT_EQ(m.indices[1], (std::array<uint32_t, 3>{0, 2, 3}));
  ASSERT_EQ(m.normals.size(), 4u);
  EXPECT_EQ(m.normals[0], Vec3(0, 0, 1));
  ASSERT_EQ(m.uvs.size(), 4u);
  EXPECT_EQ(m.uvs[2].x, 1.0f);
  EXPECT_EQ(m.uvs[2].y, 1.0f);
  EXPECT_TRUE(meshOf(parseScene(sceneWith({mesh(quad())}), {}), 0).normals.empty());
}

TEST(SceneLoaderMesh, BadIndexNamesTheExactEntry) {
  json objects = json::array();
  for (int i = 0; i < 4; ++i)
    objects.push_back({{"type", "sphere"}, {"center", {0, 0, 0}}, {"radius", 1}, {"material", json::object()}});
  json keys = quad();
  keys["indices"] = json::array();
  for (int t = 0; t < 8; ++t) keys["indices"].push_back({0, 1, 2});
  keys["indices"][7][2] = 12;
  objects.push_back(mesh(keys));
  EXPECT_TRUE(onlyIssue(sceneWith(objects), "/objects/4/indices/7/2",
                        "vertex index out of range: must be in [0, 3] (the mesh has 4 vertices), got 12"));
  keys["indices"][7][2] = -1;
  objects[4] = mesh(keys);
  EXPECT_TRUE(onlyIssue(sceneWith(objects), "/objects/4/indices/7/2", "got -1"));
  keys["indices"][7][2] = 1.5;
  objects[4] = mesh(keys);
  EXPECT_TRUE(onlyIssue(sceneWith(objects), "/objects/4/indices/7/2", "must be an integer, got 1.5"));
  keys["indices"][7] = {0, 1};
  objects[4] = mesh(keys);
  EXPECT_TRUE(onlyIssue(sceneWith(objects), "/objects/4/indices/7", "must be an array of 3 vertex indices"));
  keys["indices"][7] = {0, 1, 2.0};  // an integral float is an index
  objects[4] = mesh(keys);
  EXPECT_NO_THROW(parseScene(sceneWith(objects), {}));
}

TEST(SceneLoaderMesh, InlineArrayRules) {
  json keys = quad();
  keys["vertices"][2] = {1, "x", 0};
  EXPECT_TRUE(onlyIssue(sceneWith({mesh(keys)}), "/objects/0/vertices/2/1", "must be a number, got \"x\""));
  keys = quad();
  keys["vertices"] = "none";
  EXPECT_TRUE(onlyIssue(sceneWith({mesh(keys)}), "/objects/0/vertices", "must be an array of [x, y, z] triples"));
  keys = quad();
  keys["normals"] = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  EXPECT_TRUE(onlyIssue(sceneWith({mesh(keys)}), "/objects/0/normals", "must have one entry per vertex (4), got 3"));
  keys["normals"] = {{0, 0, 1}, {0, 0, 1}, {0, 0, 0}, {0, 0, 1}};
  EXPECT_TRUE(onlyIssue(sceneWith({mesh(keys)}), "/objects/0/normals/2", "must be a nonzero vector"));
  keys = quad();
  keys["uvs"] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0, 0}};
  EXPECT_TRUE(onlyIssue(sceneWith({mesh(keys)}), "/objects/0/uvs", "must have one entry per vertex (4), got 5"));
  keys["uvs"] = {{0, 0}, {1, 0}, {1}, {0, 1}};
  EXPECT_TRUE(onlyIssue(sceneWith({mesh(keys)}), "/objects/0/uvs/2", "must be an array of 2 numbers"));
  keys = quad();
  keys["indices"] = json::array();
  EXPECT_TRUE(onlyIssue(sceneWith({mesh(keys)}), "/objects/0/indices", "must contain at least one triangle"));
  keys = quad();
  keys.erase("indices");
  EXPECT_TRUE(onlyIssue(sceneWith({mesh(keys)}), "/objects/0/indices", "required"));
  EXPECT_TRUE(onlyIssue(sceneWith({mesh(json::object())}), "/objects/0", "a mesh needs \"file\""));
  keys = quad();
  keys["file"] = "triangle.obj";
  EXPECT_TRUE(onlyIssue(sceneWith({mesh(keys)}), "/objects/0", "not both", dataOptions()));
}

TEST(SceneLoaderMesh, TransformIsAppliedToVerticesAndNormals) {
  json keys = {{"vertices", {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}},
               {"indices", {{0, 1, 2}}},
               {"normals", {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}},
               {"transform", {{"translate", {1, 2, 3}}, {"rotate_deg", {0, 0, 90}}, {"scale", 2}}}};
  const SceneDesc scene = parseScene(sceneWith({mesh(keys)}), {});
  const TriangleMesh& m = meshOf(scene, 0);
  // p' = T + Rz(90) * (2 p): (1,0,0) -> (0,2,0) + T; (0,1,0) -> (-2,0,0) + T; (0,0,1) -> (0,0,2) + T.
  expectNear(m.positions[0], test::cameraRelative(scene, Vec3(1, 4, 3)));
  expectNear(m.positions[1], test::cameraRelative(scene, Vec3(-1, 2, 3)));
  expectNear(m.positions[2], test::cameraRelative(scene, Vec3(1, 2, 5)));
  // Normals follow the rotation (uniform scale only changes their length).
  expectNear(safeNormalize(m.normals[0], Vec3()), Vec3(0, 1, 0));
  expectNear(safeNormalize(m.normals[1], Vec3()), Vec3(-1, 0, 0));

  // Non-uniform scale, then rotation about x by 90: (1,1,1) -> (1,2,3) -> (1,-3,2).
  keys = {{"vertices", {{1, 1, 1}, {0, 0, 0}, {1, 0, 0}}},
          {"indices", {{0, 1, 2}}},
          {"transform", {{"scale", {1, 2, 3}}, {"rotate_deg", {90, 0, 0}}}}};
  const SceneDesc rotated = parseScene(sceneWith({mesh(keys)}), {});
  expectNear(meshOf(rotated, 0).positions[0], test::cameraRelative(rotated, Vec3(1, -3, 2)));
}

TEST(SceneLoaderMesh, TransformRules) {
  auto withTransform = [](json t) {
    json keys = quad();
    keys["transform"] = std::move(t);
    return sceneWith({mesh(keys)});
  };
  EXPECT_TRUE(onlyIssue(withTransform({{"scale", 0}}), "/objects/0/transform/scale", "must be nonzero, got 0"));
  EXPECT_TRUE(onlyIssue(withTransform({{"scale", {1, 0, 1}}}), "/objects/0/transform/scale/1", "must be nonzero, got 0"));
  EXPECT_TRUE(onlyIssue(withTransform({{"scale", "big"}}), "/objects/0/transform/scale", "a number or an array of 3 numbers"));
  EXPECT_TRUE(onlyIssue(withTransform({{"translate", {1, 2}}}), "/objects/0/transform/translate", "an array of 3 numbers"));
  EXPECT_TRUE(onlyIssue(withTransform({{"rotate", {0, 90, 0}}}), "/objects/0/transform/rotate",
                        "unknown key (did you mean \"rotate_deg\"?)"));
  EXPECT_TRUE(onlyIssue(withTransform(1), "/objects/0/transform", "must be an object"));
  // A scale that overflows single precision is caught after the transform.
  EXPECT_TRUE(onlyIssue(withTransform({{"scale", 3e38}, {"translate", {3e38, 0, 0}}}), "/objects/0",
                        "invalid mesh after the transform"));
}

TEST(SceneLoaderMesh, TriangleLimitCountsEveryMesh) {
  LoadOptions options;
  options.limits.maxTriangles = 3;
  EXPECT_NO_THROW(parseScene(sceneWith({mesh(quad())}), options));
  EXPECT_TRUE(onlyIssue(sceneWith({mesh(quad()), mesh(quad())}), "/objects/1/indices",
                        "the scene's meshes would have 4 triangles, over the limit of 3", options));
  options.assetRoot = kDataDir;
  json file = {{"file", "quad.ply"}};
  EXPECT_TRUE(onlyIssue(sceneWith({mesh(quad()), mesh(file)}), "/objects/1/file", "over the limit of 3", options));
}

TEST(SceneLoaderMesh, FilesLoadFromTheAssetRoot) {
  const SceneDesc s = parseScene(
      sceneWith({mesh({{"file", "triangle.obj"}}), mesh({{"file", "quad.ply"}, {"transform", {{"translate", {0, 0, 2}}}}})}),
      dataOptions());
  const TriangleMesh& tri = meshOf(s, 0);
  ASSERT_EQ(tri.indices.size(), 1u);
  ASSERT_EQ(tri.positions.size(), 3u);
  EXPECT_EQ(tri.uvs.size(), 3u);
  const TriangleMesh& q = meshOf(s, 1);
  ASSERT_EQ(q.indices.size(), 2u);
  for (const Vec3& p : q.positions) EXPECT_EQ(p.z, test::cameraRelative(s, Vec3(0, 0, 2)).z);
}

TEST(SceneLoaderMesh, FileRules) {
  const LoadOptions options = dataOptions();
  EXPECT_TRUE(onlyIssue(sceneWith({mesh({{"file", "model.stl"}})}), "/objects/0/file", "must name an .obj or .ply file",
                        options));
  EXPECT_TRUE(onlyIssue(sceneWith({mesh({{"file", "../outside.obj"}})}), "/objects/0/file", "leaves the asset root",
                        options));
  EXPECT_TRUE(onlyIssue(sceneWith({mesh({{"file", (kDataDir / "triangle.obj").string()}})}), "/objects/0/file",
                        "absolute paths are not allowed", options));
  EXPECT_TRUE(onlyIssue(sceneWith({mesh({{"file", "missing.obj"}})}), "/objects/0/file", "file not found", options));
  EXPECT_TRUE(onlyIssue(sceneWith({mesh({{"file", 7}})}), "/objects/0/file", "must be a string", options));
  // Loader errors become issues, and do not reveal where the asset root is.
  const auto issues = issuesOf(sceneWith({mesh({{"file", "broken.ply"}})}), options);
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0].pointer, "/objects/0/file");
  EXPECT_EQ(issues[0].message.rfind("cannot load the mesh: broken.ply: ", 0), 0u) << issues[0].message;
  EXPECT_EQ(issues[0].message.find(kDataDir.string()), std::string::npos) << issues[0].message;
  // No asset root: files are not allowed at all.
  EXPECT_TRUE(onlyIssue(sceneWith({mesh({{"file", "triangle.obj"}})}), "/objects/0/file", "no asset root"));
}

TEST(SceneLoaderMesh, ValidationOnlyChecksFilesWithoutLoadingThem) {
  LoadOptions options = dataOptions();
  options.loadAssets = false;
  const SceneDesc s = parseScene(sceneWith({mesh({{"file", "broken.ply"}})}), options);  // exists: fine
  EXPECT_TRUE(meshOf(s, 0).indices.empty());
  EXPECT_TRUE(onlyIssue(sceneWith({mesh({{"file", "missing.ply"}})}), "/objects/0/file", "file not found", options));
  EXPECT_EQ(meshOf(parseScene(sceneWith({mesh(quad())}), options), 0).indices.size(), 2u);  // inline still parsed
}
