// Top level, "image", "render" and "camera": every default of docs/scene-format.md, and every rule.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "api/scene_loader.h"
#include "support/loader_errors.h"

using namespace specula;
using namespace specula::api;
using json = nlohmann::json;

namespace {

using test::minimalScene;
using test::onlyIssue;

json with(json doc, const json::json_pointer& at, json value) {
  doc[at] = std::move(value);
  return doc;
}

}  // namespace

TEST(SceneLoaderSettings, AppliesEveryContractDefault) {
  const SceneDesc s = parseScene(minimalScene(), {});
  EXPECT_EQ(s.image.width, 4);
  EXPECT_EQ(s.image.height, 2);
  EXPECT_EQ(s.image.format, ImageFormat::Png);
  EXPECT_EQ(s.image.exposure, 1.0f);
  EXPECT_EQ(s.image.tonemap, Tonemap::Clamp);
  EXPECT_EQ(s.render.spp, 16);
  EXPECT_EQ(s.render.sampler, SamplerType::Sobol);
  EXPECT_EQ(s.render.lightSamples, 1);
  EXPECT_EQ(s.render.maxDepth, 8);
  EXPECT_EQ(s.render.minWeight, 0.001f);
  EXPECT_EQ(s.render.seed, 0u);
  EXPECT_FALSE(s.render.targetError.has_value());
  EXPECT_FALSE(s.render.timeLimitS.has_value());
  // The scene is stored relative to the camera: the camera at the origin, look_at - position.
  EXPECT_EQ(s.camera.position, Vec3(0, 0, 0));
  EXPECT_EQ(s.camera.worldPosition, DVec3(0, 0, 5));
  EXPECT_EQ(s.camera.lookAt, Vec3(0, 0, -5));
  EXPECT_EQ(s.camera.up, Vec3(0, 1, 0));
  EXPECT_EQ(s.camera.fovDeg, 40.0f);
  EXPECT_EQ(s.camera.fovAxis, FovAxis::Vertical);
  EXPECT_EQ(s.background, Color(0.0f));
  EXPECT_TRUE(s.textures.empty());
  EXPECT_TRUE(s.materials.empty());
  EXPECT_TRUE(s.objects.empty());
  EXPECT_TRUE(s.lights.empty());
}

TEST(SceneLoaderSettings, ReadsEveryExplicitValue) {
  json doc = minimalScene();
  doc["version"] = 1;
  doc["image"] = {{"width", 640}, {"height", 480}, {"format", "exr"}, {"exposure", 2.5}, {"tonemap", "exposure"}};
  doc["render"] = {{"spp", 64},         {"sampler", "sobol"}, {"light_samples", 4},   {"max_depth", 0},
                   {"min_weight", 0.0}, {"seed", 42},         {"target_error", 0.01}, {"time_limit_s", 2.5}};
  doc["camera"] = {{"position", {1, 2, 3}}, {"look_at", {0, 1, 0}}, {"up", {0, 0, 1}},
                   {"fov_deg", 60},         {"fov_axis", "horizontal"}};
  doc["background"] = {0.1, 0.2, 0.3};
  doc["textures"] = json::object();
  doc["materials"] = json::object();
  doc["lights"] = json::array();
  const SceneDesc s = parseScene(doc, {});
  EXPECT_EQ(s.image.width, 640);
  EXPECT_EQ(s.image.height, 480);
  EXPECT_EQ(s.image.format, ImageFormat::Exr);
  EXPECT_EQ(s.image.exposure, 2.5f);
  EXPECT_EQ(s.image.tonemap, Tonemap::Exposure);
  EXPECT_EQ(s.render.spp, 64);
  EXPECT_EQ(s.render.sampler, SamplerType::Sobol);
  EXPECT_EQ(s.render.lightSamples, 4);
  EXPECT_EQ(s.render.maxDepth, 0);
  EXPECT_EQ(s.render.minWeight, 0.0f);
  EXPECT_EQ(s.render.seed, 42u);
  EXPECT_EQ(s.render.targetError, 0.01f);
  EXPECT_EQ(s.render.timeLimitS, 2.5);
  EXPECT_EQ(s.camera.worldPosition, DVec3(1, 2, 3));
  EXPECT_EQ(s.camera.up, Vec3(0, 0, 1));
  EXPECT_EQ(s.camera.fovDeg, 60.0f);
  EXPECT_EQ(s.camera.fovAxis, FovAxis::Horizontal);
  EXPECT_EQ(s.background, Color(0.1f, 0.2f, 0.3f));
  EXPECT_EQ(parseScene(with(doc, "/render/sampler"_json_pointer, "random"), {}).render.sampler, SamplerType::Random);
}

TEST(SceneLoaderSettings, ScalarBackgroundExpandsToGrey) {
  EXPECT_EQ(parseScene(with(minimalScene(), "/background"_json_pointer, 0.25), {}).background, Color(0.25f));
  EXPECT_TRUE(onlyIssue(with(minimalScene(), "/background"_json_pointer, -1), "/background", "must be >= 0, got -1"));
  EXPECT_TRUE(onlyIssue(with(minimalScene(), "/background"_json_pointer, {1, -2, 3}), "/background/1",
                        "must be >= 0, got -2"));
  EXPECT_TRUE(onlyIssue(with(minimalScene(), "/background"_json_pointer, "black"), "/background",
                        "must be a colour ([r, g, b] or a single number), got \"black\""));
  EXPECT_TRUE(onlyIssue(with(minimalScene(), "/background"_json_pointer, {1, 2}), "/background",
                        "must be a colour"));
}

TEST(SceneLoaderSettings, VersionMustBeOne) {
  EXPECT_NO_THROW(parseScene(with(minimalScene(), "/version"_json_pointer, 1), {}));
  EXPECT_TRUE(onlyIssue(with(minimalScene(), "/version"_json_pointer, 2), "/version", "unsupported version 2"));
  EXPECT_TRUE(onlyIssue(with(minimalScene(), "/version"_json_pointer, "1"), "/version", "must be an integer, got \"1\""));
  // An unsupported version stops the load: the rest would be judged by the wrong rules.
  json doc = with(minimalScene(), "/version"_json_pointer, 2);
  doc["image"]["width"] = -5;
  EXPECT_TRUE(onlyIssue(doc, "/version", "unsupported version 2"));
}

TEST(SceneLoaderSettings, RequiredSectionsAndKeys) {
  for (const char* key : {"image", "camera", "objects"}) {
    json doc = minimalScene();
    doc.erase(key);
    EXPECT_TRUE(onlyIssue(doc, std::string("/") + key, "required")) << key;
  }
  json doc = minimalScene();
  doc["image"].erase("width");
  EXPECT_TRUE(onlyIssue(doc, "/image/width", "required"));
  doc = minimalScene();
  doc["camera"].erase("look_at");
  EXPECT_TRUE(onlyIssue(doc, "/camera/look_at", "required"));
  EXPECT_TRUE(onlyIssue(with(minimalScene(), "/image"_json_pointer, 3), "/image", "must be an object, got 3"));
  EXPECT_TRUE(onlyIssue(with(minimalScene(), "/render"_json_pointer, json::array()), "/render", "must be an object"));
}

TEST(SceneLoaderSettings, ImageRules) {
  auto img = [](const char* key, json v) { return with(minimalScene(), json::json_pointer("/image/" + std::string(key)), v); };
  EXPECT_TRUE(onlyIssue(img("width", "abc"), "/image/width", "must be an integer, got \"abc\""));
  EXPECT_TRUE(onlyIssue(img("width", 0), "/image/width", "must be >= 1, got 0"));
  EXPECT_TRUE(onlyIssue(img("height", -3), "/image/height", "must be >= 1, got -3"));
  EXPECT_TRUE(onlyIssue(img("width", 2.5), "/image/width", "must be an integer, got 2.5"));
  EXPECT_TRUE(onlyIssue(img("width", true), "/image/width", "must be an integer, got true"));
  EXPECT_EQ(parseScene(img("width", 3.0), {}).image.width, 3);  // an integral float is an integer
  EXPECT_TRUE(onlyIssue(img("width", 1e10), "/image/width", "must be <= 2147483647"));
  EXPECT_TRUE(onlyIssue(img("format", "jpg"), "/image/format", "must be one of \"png\", \"exr\", got \"jpg\""));
  EXPECT_TRUE(onlyIssue(img("exposure", 0), "/image/exposure", "must be > 0, got 0"));
  EXPECT_TRUE(onlyIssue(img("exposure", "1"), "/image/exposure", "must be a number, got \"1\""));
  EXPECT_TRUE(onlyIssue(img("tonemap", "exposre"), "/image/tonemap", "(did you mean \"exposure\"?)"));
  EXPECT_TRUE(onlyIssue(img("gamma", 2.2), "/image/gamma", "unknown key (expected one of: width, height, format, exposure, tonemap)"));
}

TEST(SceneLoaderSettings, ImagePixelLimit) {
  LoadOptions options;
  options.limits.maxPixels = 100;
  json doc = minimalScene();
  doc["image"] = {{"width", 10}, {"height", 10}};
  EXPECT_NO_THROW(parseScene(doc, options));
  doc["image"] = {{"width", 20}, {"height", 10}};
  EXPECT_TRUE(onlyIssue(doc, "/image", "20 x 10 = 200 pixels, over the limit of 100", options));
  doc["image"] = {{"width", 2147483647}, {"height", 2147483647}};  // no overflow in the product
  EXPECT_TRUE(onlyIssue(doc, "/image", "over the limit of 67108864"));
}

TEST(SceneLoaderSettings, RenderRulesAndLimits) {
  auto r = [](const char* key, json v) { return with(minimalScene(), json::json_pointer("/render/" + std::string(key)), v); };
  EXPECT_TRUE(onlyIssue(r("spp", 0), "/render/spp", "must be >= 1, got 0"));
  EXPECT_TRUE(onlyIssue(r("spp", 1.5), "/render/spp", "must be an integer, got 1.5"));
  EXPECT_TRUE(onlyIssue(r("spp", nullptr), "/render/spp", "must be an integer, got null"));
  EXPECT_TRUE(onlyIssue(r("sampler", "halton"), "/render/sampler",
                        "must be one of \"random\", \"stratified\", \"sobol\", got \"halton\""));
  EXPECT_TRUE(onlyIssue(r("sampler", "stratifed"), "/render/sampler", "(did you mean \"stratified\"?)"));
  EXPECT_TRUE(onlyIssue(r("light_samples", 0), "/render/light_samples", "must be >= 1, got 0"));
  EXPECT_TRUE(onlyIssue(r("max_depth", -1), "/render/max_depth", "must be >= 0, got -1"));
  EXPECT_TRUE(onlyIssue(r("min_weight", -0.5), "/render/min_weight", "must be >= 0, got -0.5"));
  EXPECT_TRUE(onlyIssue(r("target_error", 0), "/render/target_error", "must be > 0, got 0"));
  EXPECT_TRUE(onlyIssue(r("time_limit_s", -1), "/render/time_limit_s", "must be > 0, got -1"));
  EXPECT_TRUE(onlyIssue(r("time_limit_s", false), "/render/time_limit_s", "must be a number, got false"));
  EXPECT_FALSE(parseScene(r("target_error", nullptr), {}).render.targetError.has_value());
  EXPECT_FALSE(parseScene(r("time_limit_s", nullptr), {}).render.timeLimitS.has_value());

  LoadOptions options;
  options.limits.maxSpp = 64;
  options.limits.maxDepth = 10;
  options.limits.maxLightSamples = 16;
  EXPECT_EQ(parseScene(r("spp", 64), options).render.spp, 64);
  EXPECT_TRUE(onlyIssue(r("spp", 65), "/render/spp", "must be <= 64 (the configured limit), got 65", options));
  EXPECT_TRUE(onlyIssue(r("max_depth", 11), "/render/max_depth", "must be <= 10", options));
  EXPECT_TRUE(onlyIssue(r("light_samples", 17), "/render/light_samples", "must be <= 16", options));
  EXPECT_TRUE(onlyIssue(r("spp", 100000), "/render/spp", "must be <= 65536"));  // default limit 2^16
  EXPECT_TRUE(onlyIssue(r("max_depth", 65), "/render/max_depth", "must be <= 64"));
  EXPECT_TRUE(onlyIssue(r("light_samples", 1025), "/render/light_samples", "must be <= 1024"));
}

TEST(SceneLoaderSettings, SeedTakesAnySixtyFourBitInteger) {
  auto seed = [](json v) { return parseScene(with(minimalScene(), "/render/seed"_json_pointer, v), {}).render.seed; };
  EXPECT_EQ(seed(json(uint64_t(18446744073709551615ull))), 18446744073709551615ull);
  EXPECT_EQ(seed(-1), 18446744073709551615ull);  // two's complement
  EXPECT_EQ(seed(json(int64_t(-9223372036854775807LL - 1))), 9223372036854775808ull);
  EXPECT_EQ(seed(7.0), 7u);
  EXPECT_TRUE(onlyIssue(with(minimalScene(), "/render/seed"_json_pointer, 1.5), "/render/seed", "must be an integer"));
  EXPECT_TRUE(onlyIssue(with(minimalScene(), "/render/seed"_json_pointer, "7"), "/render/seed", "must be an integer"));
}

TEST(SceneLoaderSettings, CameraRules) {
  auto cam = [](const char* key, json v) { return with(minimalScene(), json::json_pointer("/camera/" + std::string(key)), v); };
  EXPECT_TRUE(onlyIssue(cam("look_at", {0, 0, 5}), "/camera/look_at", "must differ from position"));
  EXPECT_TRUE(onlyIssue(cam("up", {0, 0, -2}), "/camera/up", "must not be parallel to the view direction"));
  EXPECT_TRUE(onlyIssue(cam("up", {0, 0, 0}), "/camera/up", "must be a nonzero vector, got [0,0,0]"));
  // Looking straight down with the default up: the key to add is named.
  EXPECT_TRUE(onlyIssue(cam("position", {0, 5, 0}), "/camera/up", "the default [0, 1, 0] is parallel"));
  EXPECT_TRUE(onlyIssue(cam("fov_deg", 0), "/camera/fov_deg", "must be in (0, 180), got 0"));
  EXPECT_TRUE(onlyIssue(cam("fov_deg", 180), "/camera/fov_deg", "must be in (0, 180), got 180"));
  EXPECT_EQ(parseScene(cam("fov_deg", 179.5), {}).camera.fovDeg, 179.5f);
  EXPECT_TRUE(onlyIssue(cam("fov_axis", "diagonal"), "/camera/fov_axis", "must be one of \"vertical\", \"horizontal\""));
  EXPECT_TRUE(onlyIssue(cam("position", {1, 2}), "/camera/position", "must be an array of 3 numbers, got [1,2]"));
  EXPECT_TRUE(onlyIssue(cam("position", {1, "a", 3}), "/camera/position/1", "must be a number, got \"a\""));
  // The camera may be anywhere; 1e39 from what it looks at, the view direction cannot be formed.
  EXPECT_TRUE(onlyIssue(cam("position", {1, 1e39, 3}), "/camera/look_at", "cannot be normalised in single precision"));
  EXPECT_TRUE(onlyIssue(cam("lookat", {0, 0, 0}), "/camera/lookat", "unknown key (did you mean \"look_at\"?)"));
}

TEST(SceneLoaderSettings, NonFiniteNumbersAreRejected) {
  // In text, nlohmann stops at a number beyond double range; the issue names where it was.
  const std::string text = R"({"image": {"width": 4, "height": 2, "exposure": 1e999},
    "camera": {"position": [0, 0, 5], "look_at": [0, 0, 0]}, "objects": []})";
  try {
    parseSceneText(text, {});
    FAIL() << "expected a SceneError";
  } catch (const SceneError& e) {
    ASSERT_EQ(e.issues().size(), 1u) << e.what();
    EXPECT_EQ(e.issues()[0].pointer, "/image/exposure");
    EXPECT_NE(e.issues()[0].message.find("must be a finite number"), std::string::npos) << e.what();
    EXPECT_NE(e.issues()[0].message.find("1e999"), std::string::npos) << e.what();
  }
  const std::string inArray = R"({"image": {"width": 4, "height": 2},
    "camera": {"position": [0, 0, 5], "look_at": [0, 0, -1e999]}, "objects": []})";
  try {
    parseSceneText(inArray, {});
    FAIL() << "expected a SceneError";
  } catch (const SceneError& e) {
    ASSERT_EQ(e.issues().size(), 1u) << e.what();
    EXPECT_EQ(e.issues()[0].pointer, "/camera/look_at/2");
  }
  // A document built in memory can hold infinities and NaN.
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(onlyIssue(with(minimalScene(), "/image/exposure"_json_pointer, inf), "/image/exposure",
                        "must be a finite number, got inf"));
  EXPECT_TRUE(onlyIssue(with(minimalScene(), "/camera/look_at/2"_json_pointer, -inf), "/camera/look_at/2",
                        "must be a finite number, got -inf"));
  EXPECT_TRUE(onlyIssue(with(minimalScene(), "/render/min_weight"_json_pointer, std::nan("")), "/render/min_weight",
                        "must be a finite number, got nan"));
}
