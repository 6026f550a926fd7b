// Analytic objects (sphere, ellipsoid, plane, rectangle) and lights: values read, every rule.
#include <gtest/gtest.h>

#include "api/scene_loader.h"
#include "support/loader_errors.h"

using namespace specula;
using namespace specula::api;
using json = nlohmann::json;

namespace {

using test::issuesOf;
using test::onlyIssue;

json sceneWith(json objects, json lights = json::array()) {
  json doc = test::minimalScene();
  doc["objects"] = std::move(objects);
  doc["lights"] = std::move(lights);
  return doc;
}

json object(const char* type, json keys) {
  keys["type"] = type;
  keys["material"] = json::object();
  return keys;
}

::testing::AssertionResult objectIssue(json obj, const std::string& pointer, const std::string& text) {
  return onlyIssue(sceneWith({std::move(obj)}), pointer, text);
}

::testing::AssertionResult lightIssue(json light, const std::string& pointer, const std::string& text) {
  return onlyIssue(sceneWith(json::array(), {std::move(light)}), pointer, text);
}

}  // namespace

TEST(SceneLoaderObjects, Sphere) {
  const SceneDesc s = parseScene(sceneWith({object("sphere", {{"center", {1, 2, 3}}, {"radius", 0.5}})}), {});
  ASSERT_EQ(s.objects.size(), 1u);
  const auto& sphere = std::get<SphereDesc>(s.objects[0].shape);
  EXPECT_EQ(sphere.center, test::cameraRelative(s, Vec3(1, 2, 3)));
  EXPECT_EQ(sphere.radius, 0.5f);
  EXPECT_TRUE(objectIssue(object("sphere", {{"center", {0, 0, 0}}, {"radius", 0}}), "/objects/0/radius", "must be > 0, got 0"));
  EXPECT_TRUE(objectIssue(object("sphere", {{"radius", 1}}), "/objects/0/center", "required"));
  EXPECT_TRUE(objectIssue(object("sphere", {{"center", {0, 0, 0}}, {"radius", 1e-50}}), "/objects/0/radius",
                          "must be > 0 in single precision, got 1e-50"));
  const auto typo = issuesOf(sceneWith({object("sphere", {{"center", {0, 0, 0}}, {"raduis", 1}})}));
  ASSERT_EQ(typo.size(), 2u);
  EXPECT_EQ(typo[0].pointer, "/objects/0/radius");
  EXPECT_EQ(typo[0].message, "required");
  EXPECT_EQ(typo[1].pointer, "/objects/0/raduis");
  EXPECT_EQ(typo[1].message, "unknown key (did you mean \"radius\"?)");
  EXPECT_TRUE(objectIssue(object("sphere", {{"center", {0, 0, 0}}, {"radius", 1}, {"axes", 1}}), "/objects/0/axes",
                          "unknown key (expected one of: type, center, radius, material)"));
}

TEST(SceneLoaderObjects, TypeAndShapeOfTheArray) {
  EXPECT_TRUE(objectIssue({{"material", "m"}}, "/objects/0/type", "required"));
  EXPECT_TRUE(objectIssue({{"type", 3}, {"material", "m"}}, "/objects/0/type", "must be a string, got 3"));
  EXPECT_TRUE(objectIssue({{"type", "cube"}, {"material", "m"}}, "/objects/0/type",
                          "unknown object type \"cube\" (expected one of: sphere, ellipsoid, plane, rectangle, mesh)"));
  EXPECT_TRUE(objectIssue(3, "/objects/0", "must be an object, got 3"));
  EXPECT_TRUE(onlyIssue(sceneWith(json::object()), "/objects", "must be an array of objects"));
}

TEST(SceneLoaderObjects, Ellipsoid) {
  // Any orientation, as long as the semi-axes are orthogonal.
  const json axes = {{1, 1, 0}, {-2, 2, 0}, {0, 0, 3}};
  const SceneDesc s = parseScene(sceneWith({object("ellipsoid", {{"center", {0, 1, 0}}, {"axes", axes}})}), {});
  const auto& e = std::get<EllipsoidDesc>(s.objects[0].shape);
  EXPECT_EQ(e.center, test::cameraRelative(s, Vec3(0, 1, 0)));
  EXPECT_EQ(e.axes[0], Vec3(1, 1, 0));
  EXPECT_EQ(e.axes[1], Vec3(-2, 2, 0));
  EXPECT_EQ(e.axes[2], Vec3(0, 0, 3));
  // Within the relative tolerance (cosine 5e-5) is fine, beyond it (cosine 0.01) is not.
  EXPECT_NO_THROW(parseScene(sceneWith({object("ellipsoid", {{"center", {0, 0, 0}},
                                                             {"axes", {{1, 0, 0}, {5e-5, 1, 0}, {0, 0, 1}}}})}), {}));
  EXPECT_TRUE(objectIssue(object("ellipsoid", {{"center", {0, 0, 0}}, {"axes", {{1, 0, 0}, {0.01, 1, 0}, {0, 0, 1}}}}),
                          "/objects/0/axes", "must be mutually orthogonal, but axes 0 and 1 have cosine"));
  EXPECT_TRUE(objectIssue(object("ellipsoid", {{"center", {0, 0, 0}}, {"axes", {{1, 0, 0}, {0, 0, 0}, {0, 0, 1}}}}),
                          "/objects/0/axes/1", "must be a nonzero vector"));
  EXPECT_TRUE(objectIssue(object("ellipsoid", {{"center", {0, 0, 0}}, {"axes", {{1, 0, 0}, {0, 1, 0}}}}),
                          "/objects/0/axes", "must be an array of 3 semi-axis vectors"));
}

TEST(SceneLoaderObjects, Plane) {
  SceneDesc s = parseScene(sceneWith({object("plane", {{"point", {0, -1, 0}}, {"normal", {0, 2, 0}}})}), {});
  auto p = std::get<PlaneDesc>(s.objects[0].shape);
  EXPECT_EQ(p.point, test::cameraRelative(s, Vec3(0, -1, 0)));
  EXPECT_EQ(p.normal, Vec3(0, 2, 0));
  EXPECT_EQ(p.uAxis, Vec3(0, 0, 0));  // none given: core picks one
  EXPECT_EQ(p.uvScale.x, 1.0f);
  EXPECT_EQ(p.uvScale.y, 1.0f);
  s = parseScene(sceneWith({object("plane", {{"point", {0, 0, 0}}, {"normal", {0, 1, 0}}, {"u_axis", {1, 0, 0}}, {"uv_scale", 2}}),
                            object("plane", {{"point", {0, 0, 0}}, {"normal", {0, 1, 0}}, {"uv_scale", {3, 4}}})}),
                 {});
  p = std::get<PlaneDesc>(s.objects[0].shape);
  EXPECT_EQ(p.uAxis, Vec3(1, 0, 0));
  EXPECT_EQ(p.uvScale.x, 2.0f);
  EXPECT_EQ(p.uvScale.y, 2.0f);
  p = std::get<PlaneDesc>(s.objects[1].shape);
  EXPECT_EQ(p.uvScale.x, 3.0f);
  EXPECT_EQ(p.uvScale.y, 4.0f);
  const json base = {{"point", {0, 0, 0}}, {"normal", {0, 1, 0}}};
  auto plane = [&](const char* key, json v) {
    json keys = base;
    keys[key] = std::move(v);
    return object("plane", keys);
  };
  EXPECT_TRUE(objectIssue(plane("normal", {0, 0, 0}), "/objects/0/normal", "must be a nonzero vector"));
  EXPECT_TRUE(objectIssue(plane("u_axis", {0, -3, 0}), "/objects/0/u_axis", "must not be parallel to the normal"));
  EXPECT_TRUE(objectIssue(plane("u_axis", {0, 0, 0}), "/objects/0/u_axis", "must be a nonzero vector"));
  EXPECT_TRUE(objectIssue(plane("uv_scale", 0), "/objects/0/uv_scale", "must be > 0, got 0"));
  EXPECT_TRUE(objectIssue(plane("uv_scale", {1, -1}), "/objects/0/uv_scale/1", "must be > 0, got -1"));
  EXPECT_TRUE(objectIssue(plane("uv_scale", {1, 2, 3}), "/objects/0/uv_scale", "a number or an array of 2 numbers"));
}

TEST(SceneLoaderObjects, Rectangle) {
  const SceneDesc s = parseScene(
      sceneWith({object("rectangle", {{"corner", {0, 0, 0}}, {"edge_u", {2, 0, 0}}, {"edge_v", {1, 1, 0}}})}), {});
  const auto& r = std::get<RectangleDesc>(s.objects[0].shape);  // a parallelogram is fine
  EXPECT_EQ(r.corner, test::cameraRelative(s, Vec3(0, 0, 0)));
  EXPECT_EQ(r.edgeU, Vec3(2, 0, 0));
  EXPECT_EQ(r.edgeV, Vec3(1, 1, 0));
  EXPECT_TRUE(objectIssue(object("rectangle", {{"corner", {0, 0, 0}}, {"edge_u", {0, 0, 0}}, {"edge_v", {1, 1, 0}}}),
                          "/objects/0/edge_u", "must be a nonzero vector"));
  EXPECT_TRUE(objectIssue(object("rectangle", {{"corner", {0, 0, 0}}, {"edge_u", {1, 0, 0}}, {"edge_v", {-2, 0, 0}}}),
                          "/objects/0/edge_v", "must not be parallel to edge_u (the parallelogram would have zero area)"));
  EXPECT_TRUE(objectIssue(object("rectangle", {{"corner", {0, 0, 0}}, {"edge_u", {1, 0, 0}}}), "/objects/0/edge_v", "required"));
}

TEST(SceneLoaderLights, EveryTypeWithDefaults) {
  const json lights = {
      {{"type", "point"}, {"position", {0, 5, 0}}, {"intensity", 10}},
      {{"type", "directional"}, {"direction", {0, -1, -1}}, {"irradiance", {1, 2, 3}}},
      {{"type", "area"}, {"corner", {0, 2, 0}}, {"edge_u", {1, 0, 0}}, {"edge_v", {0, 0, 1}}, {"radiance", 5}},
      {{"type", "area"}, {"corner", {0, 2, 0}}, {"edge_u", {1, 0, 0}}, {"edge_v", {0, 0, 1}}, {"radiance", 5},
       {"two_sided", true}, {"visible", false}}};
  const SceneDesc s = parseScene(sceneWith(json::array(), lights), {});
  ASSERT_EQ(s.lights.size(), 4u);
  const auto& point = std::get<PointLightDesc>(s.lights[0]);
  EXPECT_EQ(point.position, test::cameraRelative(s, Vec3(0, 5, 0)));
  EXPECT_EQ(point.intensity, Color(10.0f));
  const auto& dir = std::get<DirectionalLightDesc>(s.lights[1]);
  EXPECT_EQ(dir.direction, Vec3(0, -1, -1));
  EXPECT_EQ(dir.irradiance, Color(1, 2, 3));
  const auto& area = std::get<AreaLightDesc>(s.lights[2]);
  EXPECT_EQ(area.corner, test::cameraRelative(s, Vec3(0, 2, 0)));
  EXPECT_EQ(area.edgeU, Vec3(1, 0, 0));
  EXPECT_EQ(area.edgeV, Vec3(0, 0, 1));
  EXPECT_EQ(area.radiance, Color(5.0f));
  EXPECT_FALSE(area.twoSided);  // contract defaults
  EXPECT_TRUE(area.visible);
  const auto& area2 = std::get<AreaLightDesc>(s.lights[3]);
  EXPECT_TRUE(area2.twoSided);
  EXPECT_FALSE(area2.visible);
}

TEST(SceneLoaderLights, Rules) {
  EXPECT_TRUE(lightIssue({{"type", "point"}, {"position", {0, 5, 0}}}, "/lights/0/intensity", "required"));
  EXPECT_TRUE(lightIssue({{"type", "point"}, {"intensity", 1}}, "/lights/0/position", "required"));
  EXPECT_TRUE(lightIssue({{"type", "point"}, {"position", {0, 5, 0}}, {"intensity", -1}}, "/lights/0/intensity",
                         "must be >= 0, got -1"));
  EXPECT_TRUE(lightIssue({{"type", "directional"}, {"direction", {0, 0, 0}}, {"irradiance", 1}}, "/lights/0/direction",
                         "must be a nonzero vector"));
  EXPECT_TRUE(lightIssue({{"type", "directional"}, {"direction", {0, -1, 0}}}, "/lights/0/irradiance", "required"));
  const json area = {{"type", "area"}, {"corner", {0, 2, 0}}, {"edge_u", {1, 0, 0}}, {"edge_v", {0, 0, 1}}, {"radiance", 5}};
  auto areaWith = [&](const char* key, json v) {
    json l = area;
    l[key] = std::move(v);
    return l;
  };
  EXPECT_TRUE(lightIssue(areaWith("edge_v", {3, 0, 0}), "/lights/0/edge_v", "must not be parallel to edge_u"));
  EXPECT_TRUE(lightIssue(areaWith("radiance", {1, 1, -1}), "/lights/0/radiance/2", "must be >= 0, got -1"));
  EXPECT_TRUE(lightIssue(areaWith("two_sided", "no"), "/lights/0/two_sided", "must be a boolean"));
  EXPECT_TRUE(lightIssue(areaWith("visible", 1), "/lights/0/visible", "must be a boolean"));
  EXPECT_TRUE(lightIssue(areaWith("twosided", true), "/lights/0/twosided", "unknown key (did you mean \"two_sided\"?)"));
  EXPECT_TRUE(lightIssue({{"type", "spot"}}, "/lights/0/type",
                         "unknown light type \"spot\" (expected one of: point, directional, area)"));
  EXPECT_TRUE(lightIssue({{"position", {0, 0, 0}}}, "/lights/0/type", "required"));
  EXPECT_TRUE(onlyIssue(sceneWith(json::array(), json::object()), "/lights", "must be an array of lights"));
}
