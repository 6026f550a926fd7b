// How the loader reports problems: JSON Pointers, message wording, collection order, the cap,
// JSON syntax errors, repeated keys, and the SceneError / loadSceneFile surface.
#include <gtest/gtest.h>

#include <filesystem>

#include "api/scene_loader.h"
#include "support/loader_errors.h"

using namespace specula;
using namespace specula::api;
using json = nlohmann::json;

namespace {

using test::issuesOf;
using test::minimalScene;
using test::textIssues;
using test::whatOf;

json sphere(double radius) {
  return {{"type", "sphere"}, {"center", {0, 0, 0}}, {"radius", radius}, {"material", json::object()}};
}

}  // namespace

TEST(SceneLoaderErrors, ContractExampleMessagesVerbatim) {
  json doc = minimalScene();
  doc["objects"] = {sphere(1), sphere(2), sphere(3), sphere(-1)};
  EXPECT_EQ(whatOf(doc), "/objects/3/radius: must be > 0, got -1");

  doc = minimalScene();
  doc["materials"] = {{"glass", {{"refelct", 0.5}}}};
  EXPECT_EQ(whatOf(doc), "/materials/glass/refelct: unknown key (did you mean \"reflect\"?)");

  doc = minimalScene();
  doc["objects"] = {{{"type", "sphre"}, {"material", "x"}}};
  EXPECT_EQ(whatOf(doc),
            "/objects/0/type: unknown object type \"sphre\" (expected one of: sphere, ellipsoid, plane, rectangle, mesh)");
}

TEST(SceneLoaderErrors, UnknownKeysListTheValidOnesWhenNothingIsClose) {
  json doc = minimalScene();
  doc["frobnicate"] = 1;
  const auto issues = issuesOf(doc);
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0].pointer, "/frobnicate");
  EXPECT_EQ(issues[0].message,
            "unknown key (expected one of: version, image, render, camera, background, textures, materials, "
            "objects, lights)");
  doc = minimalScene();
  doc["objetcs"] = json::array();
  doc.erase("objects");
  const auto typo = issuesOf(doc);
  ASSERT_EQ(typo.size(), 2u);
  EXPECT_EQ(typo[0].pointer, "/objects");
  EXPECT_EQ(typo[0].message, "required");
  EXPECT_EQ(typo[1].pointer, "/objetcs");
  EXPECT_EQ(typo[1].message, "unknown key (did you mean \"objects\"?)");
}

TEST(SceneLoaderErrors, PointersEscapeTildeAndSlash) {
  json doc = minimalScene();
  doc["materials"] = {{"a/b~c", {{"ior", -1}}}};
  const auto issues = issuesOf(doc);
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0].pointer, "/materials/a~1b~0c/ior");
}

TEST(SceneLoaderErrors, RootMustBeAnObject) {
  const auto issues = issuesOf(json::array({1}));
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0].pointer, "");
  EXPECT_EQ(issues[0].message, "must be an object, got [1]");
}

TEST(SceneLoaderErrors, CollectsAllIssuesInDocumentOrder) {
  json doc = minimalScene();
  doc["image"]["width"] = 0;
  doc["image"]["height"] = "tall";
  doc["render"] = {{"spp", -1}};
  doc["camera"]["fov_deg"] = 200;
  doc["materials"] = {{"m", {{"ior", 0}}}};
  doc["objects"] = {sphere(-1), {{"type", "plane"}, {"point", {0, 0, 0}}, {"normal", {0, 0, 0}}, {"material", "m"}}};
  doc["lights"] = {{{"type", "spot"}}};
  doc["extra"] = true;
  const auto issues = issuesOf(doc);
  const std::vector<std::string> expected = {"/image/width", "/image/height", "/render/spp", "/camera/fov_deg",
                                             "/materials/m/ior", "/objects/0/radius", "/objects/1/normal",
                                             "/lights/0/type", "/extra"};
  ASSERT_EQ(issues.size(), expected.size()) << whatOf(doc);
  for (size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(issues[i].pointer, expected[i]) << i;
}

TEST(SceneLoaderErrors, StopsAtFiftyIssues) {
  json doc = minimalScene();
  for (int i = 0; i < 200; ++i) doc["objects"].push_back(sphere(-1));
  const auto issues = issuesOf(doc);
  ASSERT_EQ(issues.size(), 50u);
  EXPECT_EQ(issues.front().pointer, "/objects/0/radius");
  EXPECT_EQ(issues.back().pointer, "/objects/49/radius");
}

TEST(SceneLoaderErrors, WhatListsOneIssuePerLine) {
  json doc = minimalScene();
  doc["image"]["width"] = 0;
  doc["image"]["height"] = 0;
  EXPECT_EQ(whatOf(doc), "/image/width: must be >= 1, got 0\n/image/height: must be >= 1, got 0");
  SceneError e({{"", "whole document"}, {"/a", "b"}});
  EXPECT_STREQ(e.what(), "whole document\n/a: b");
  const std::runtime_error& base = e;  // caught at the boundary as a runtime_error
  EXPECT_NE(std::string(base.what()).find("/a: b"), std::string::npos);
}

TEST(SceneLoaderErrors, InvalidJsonNamesLineAndColumn) {
  const auto issues = textIssues("{\n  \"image\": {\"width\": 4,,}\n}");
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0].pointer, "");
  EXPECT_EQ(issues[0].message.rfind("invalid JSON at line 2, column 24: ", 0), 0u) << issues[0].message;
  const auto empty = textIssues("");
  ASSERT_EQ(empty.size(), 1u);
  EXPECT_EQ(empty[0].message.rfind("invalid JSON at line 1, column 1: ", 0), 0u) << empty[0].message;
  const auto comment = textIssues("{} // comments are not JSON");
  ASSERT_EQ(comment.size(), 1u);
  EXPECT_EQ(comment[0].message.rfind("invalid JSON at line 1, column ", 0), 0u) << comment[0].message;
  const auto trailing = textIssues("{\"a\": 1} x");
  ASSERT_EQ(trailing.size(), 1u);
  EXPECT_EQ(trailing[0].message.rfind("invalid JSON", 0), 0u);
}

TEST(SceneLoaderErrors, RepeatedKeysAreReportedWithTheirPointer) {
  const std::string text = R"({
    "image": {"width": 4, "height": 2, "width": 8},
    "camera": {"position": [0, 0, 5], "look_at": [0, 0, 0]},
    "objects": [
      {"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": {}},
      {"type": "sphere", "center": [0, 0, 0], "radius": 1, "radius": 2, "material": {}}
    ]})";
  const auto issues = textIssues(text);
  ASSERT_EQ(issues.size(), 2u);
  EXPECT_EQ(issues[0].pointer, "/image/width");
  EXPECT_NE(issues[0].message.find("duplicate key"), std::string::npos);
  EXPECT_EQ(issues[1].pointer, "/objects/1/radius");
}

TEST(SceneLoaderErrors, AbsurdNestingIsRejected) {
  std::string text = "{\"image\": ";
  for (int i = 0; i < 100000; ++i) text += '[';
  const auto issues = textIssues(text);
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_NE(issues[0].message.find("nesting deeper than"), std::string::npos) << issues[0].message;
}

TEST(SceneLoaderErrors, ValidTextParses) {
  const SceneDesc s = parseSceneText(minimalScene().dump(), {});
  EXPECT_EQ(s.image.width, 4);
}

TEST(SceneLoaderErrors, LoadSceneFileReadsRelativeAssets) {
  const std::filesystem::path file = std::filesystem::path(SPECULA_SOURCE_DIR) / "tests/data/loader/scene_basic.json";
  const SceneDesc s = loadSceneFile(file, std::nullopt);
  EXPECT_EQ(s.image.width, 32);
  EXPECT_EQ(s.render.spp, 4);
  ASSERT_EQ(s.objects.size(), 2u);
  ASSERT_TRUE(std::holds_alternative<MeshDesc>(s.objects[0].shape));
  const TriangleMesh& mesh = std::get<MeshDesc>(s.objects[0].shape).mesh;
  ASSERT_EQ(mesh.indices.size(), 1u);
  ASSERT_EQ(s.materials.size(), 1u);  // "red" used twice, stored once
  EXPECT_EQ(s.objects[0].material, 0);
  EXPECT_EQ(s.objects[1].material, 0);
  ASSERT_EQ(s.lights.size(), 1u);
  EXPECT_EQ(std::get<PointLightDesc>(s.lights[0]).intensity, Color(10.0f));

  // Another asset root: triangle.obj is not there.
  try {
    loadSceneFile(file, std::filesystem::path(SPECULA_SOURCE_DIR) / "tests/unit");
    FAIL() << "expected a SceneError";
  } catch (const SceneError& e) {
    ASSERT_EQ(e.issues().size(), 1u);
    EXPECT_EQ(e.issues()[0].pointer, "/objects/0/file");
    EXPECT_NE(e.issues()[0].message.find("file not found: \"triangle.obj\""), std::string::npos);
  }
}

TEST(SceneLoaderErrors, LoadSceneFileReportsUnreadableFiles) {
  try {
    loadSceneFile("/nonexistent/specula/scene.json", std::nullopt);
    FAIL() << "expected a SceneError";
  } catch (const SceneError& e) {
    ASSERT_EQ(e.issues().size(), 1u);
    EXPECT_EQ(e.issues()[0].pointer, "");
    EXPECT_NE(e.issues()[0].message.find("cannot read scene file"), std::string::npos);
  }
  EXPECT_THROW(loadSceneFile(std::filesystem::path(SPECULA_SOURCE_DIR) / "tests", std::nullopt), SceneError);
}
