// Materials: contract defaults, named vs inline (named ones shared), texture references, rules.
#include <gtest/gtest.h>

#include "api/scene_loader.h"
#include "support/loader_errors.h"

using namespace specula;
using namespace specula::api;
using json = nlohmann::json;

namespace {

using test::onlyIssue;

json sceneWith(json materials, json objectMaterials, json textures = json::object()) {
  json doc = test::minimalScene();
  doc["textures"] = std::move(textures);
  doc["materials"] = std::move(materials);
  for (auto& m : objectMaterials)
    doc["objects"].push_back({{"type", "sphere"}, {"center", {0, 0, 0}}, {"radius", 1}, {"material", m}});
  return doc;
}

json checker() { return {{"type", "checker"}, {"scale", 4}}; }

}  // namespace

TEST(SceneLoaderMaterials, EmptyMaterialHasContractDefaults) {
  const SceneDesc s = parseScene(sceneWith(json::object(), {json::object()}), {});
  ASSERT_EQ(s.materials.size(), 1u);
  const Material& m = s.materials[0];
  EXPECT_EQ(m.color.constant, Color(0.5f));
  EXPECT_EQ(m.color.texture, -1);
  EXPECT_EQ(m.specular, Color(0.0f));
  EXPECT_EQ(m.shininess, 16.0f);
  EXPECT_EQ(m.reflect, 0.0f);
  EXPECT_EQ(m.transmit, 0.0f);
  EXPECT_EQ(m.ior, 1.5f);
  EXPECT_FALSE(m.fresnel);
  EXPECT_EQ(m.normalMap, -1);
}

TEST(SceneLoaderMaterials, ReadsEveryKeyAndExpandsScalarColours) {
  const json glass = {{"color", 0.25},   {"specular", {0.1, 0.2, 0.3}}, {"shininess", 0}, {"reflect", 0.1},
                      {"transmit", 0.9}, {"ior", 1.33},                  {"fresnel", true}};
  const SceneDesc s = parseScene(sceneWith({{"glass", glass}}, {"glass"}), {});
  ASSERT_EQ(s.materials.size(), 1u);
  const Material& m = s.materials[0];
  EXPECT_EQ(m.color.constant, Color(0.25f));
  EXPECT_EQ(m.specular, Color(0.1f, 0.2f, 0.3f));
  EXPECT_EQ(m.shininess, 0.0f);
  EXPECT_EQ(m.reflect, 0.1f);
  EXPECT_EQ(m.transmit, 0.9f);
  EXPECT_EQ(m.ior, 1.33f);
  EXPECT_TRUE(m.fresnel);
}

TEST(SceneLoaderMaterials, NamedMaterialsAreSharedInlineOnesAreNot) {
  const json named = {{"red", {{"color", {1, 0, 0}}}}, {"blue", {{"color", {0, 0, 1}}}}, {"unused", json::object()}};
  const SceneDesc s = parseScene(sceneWith(named, {"red", "blue", "red", {{"color", 0.1}}, "red", {{"color", 0.1}}}), {});
  ASSERT_EQ(s.objects.size(), 6u);
  // Entries in order of first use; an unused named material is validated but not stored.
  ASSERT_EQ(s.materials.size(), 4u);
  EXPECT_EQ(s.objects[0].material, 0);
  EXPECT_EQ(s.objects[1].material, 1);
  EXPECT_EQ(s.objects[2].material, 0);
  EXPECT_EQ(s.objects[3].material, 2);
  EXPECT_EQ(s.objects[4].material, 0);
  EXPECT_EQ(s.objects[5].material, 3);
  EXPECT_EQ(s.materials[0].color.constant, Color(1, 0, 0));
  EXPECT_EQ(s.materials[1].color.constant, Color(0, 0, 1));
  EXPECT_EQ(s.materials[3].color.constant, Color(0.1f));
}

TEST(SceneLoaderMaterials, ValueRules) {
  auto one = [](json m) { return sceneWith({{"m", std::move(m)}}, {"m"}); };
  EXPECT_TRUE(onlyIssue(one({{"reflect", 1.5}}), "/materials/m/reflect", "must be in [0, 1], got 1.5"));
  EXPECT_TRUE(onlyIssue(one({{"transmit", -0.1}}), "/materials/m/transmit", "must be in [0, 1], got -0.1"));
  EXPECT_TRUE(onlyIssue(one({{"reflect", 0.6}, {"transmit", 0.5}}), "/materials/m",
                        "reflect + transmit must be <= 1, got 0.6 + 0.5 = 1.1"));
  EXPECT_NO_THROW(parseScene(one({{"reflect", 0.3}, {"transmit", 0.7}}), {}));
  EXPECT_TRUE(onlyIssue(one({{"ior", 0}}), "/materials/m/ior", "must be > 0, got 0"));
  EXPECT_TRUE(onlyIssue(one({{"shininess", -1}}), "/materials/m/shininess", "must be >= 0, got -1"));
  EXPECT_TRUE(onlyIssue(one({{"fresnel", "yes"}}), "/materials/m/fresnel", "must be a boolean (true or false), got \"yes\""));
  EXPECT_TRUE(onlyIssue(one({{"specular", {1, -1, 0}}}), "/materials/m/specular/1", "must be >= 0, got -1"));
  EXPECT_TRUE(onlyIssue(one({{"color", true}}), "/materials/m/color", "a colour ([r, g, b] or a single number) or a texture name"));
  EXPECT_TRUE(onlyIssue(one({{"colour", 1}}), "/materials/m/colour", "unknown key (did you mean \"color\"?)"));
  EXPECT_TRUE(onlyIssue(one(3), "/materials/m", "must be an object, got 3"));
  EXPECT_TRUE(onlyIssue(sceneWith(json::array(), {}), "/materials", "must be an object mapping material names"));
}

TEST(SceneLoaderMaterials, ObjectMaterialReferences) {
  const json named = {{"glass", {{"transmit", 1}}}, {"mirror", {{"reflect", 1}}}};
  EXPECT_TRUE(onlyIssue(sceneWith(named, {"glass", "glass", "glas"}), "/objects/2/material",
                        "unknown material \"glas\" (did you mean \"glass\"?)"));
  EXPECT_TRUE(onlyIssue(sceneWith(named, {"wood"}), "/objects/0/material",
                        "unknown material \"wood\" (defined materials: glass, mirror)"));
  EXPECT_TRUE(onlyIssue(sceneWith(json::object(), {"wood"}), "/objects/0/material",
                        "unknown material \"wood\" (no materials are defined)"));
  EXPECT_TRUE(onlyIssue(sceneWith(named, {5}), "/objects/0/material",
                        "must be a material name or an inline material object, got 5"));
  EXPECT_TRUE(onlyIssue(sceneWith(named, {{{"ior", -2}}}), "/objects/0/material/ior", "must be > 0, got -2"));
  json missing = sceneWith(named, {"glass"});
  missing["objects"][0].erase("material");
  EXPECT_TRUE(onlyIssue(missing, "/objects/0/material", "required"));
  // A broken named material is reported once, not once per object that uses it.
  EXPECT_TRUE(onlyIssue(sceneWith({{"bad", {{"ior", 0}}}}, {"bad", "bad", "bad"}), "/materials/bad/ior", "must be > 0"));
}

TEST(SceneLoaderMaterials, TextureReferences) {
  const json textures = {{"checks", checker()}};
  const SceneDesc s = parseScene(
      sceneWith({{"a", {{"color", "checks"}}}, {"b", {{"color", "checks"}, {"normal_map", "checks"}}}}, {"a", "b"}, textures), {});
  ASSERT_EQ(s.textures.size(), 1u);  // a checker reads the same as colour and as normal map
  ASSERT_EQ(s.materials.size(), 2u);
  EXPECT_EQ(s.materials[0].color.texture, 0);
  EXPECT_EQ(s.materials[1].color.texture, 0);
  EXPECT_EQ(s.materials[1].normalMap, 0);
  EXPECT_EQ(s.materials[0].normalMap, -1);

  EXPECT_TRUE(onlyIssue(sceneWith({{"m", {{"color", "chekcs"}}}}, {"m"}, textures), "/materials/m/color",
                        "unknown texture \"chekcs\" (did you mean \"checks\"?)"));
  EXPECT_TRUE(onlyIssue(sceneWith({{"m", {{"normal_map", "wood"}}}}, {"m"}), "/materials/m/normal_map",
                        "unknown texture \"wood\" (no textures are defined)"));
  EXPECT_TRUE(onlyIssue(sceneWith({{"m", {{"normal_map", 1}}}}, {"m"}), "/materials/m/normal_map",
                        "must be a string, got 1"));
  // Unused textures are not stored.
  EXPECT_TRUE(parseScene(sceneWith(json::object(), {}, textures), {}).textures.empty());
}
