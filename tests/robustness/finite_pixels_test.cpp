// Case 9: every output pixel is finite. Every other robustness test checks its own images; this
// file goes after the inputs that could produce NaN or Inf, through the loader as a client would
// send them. Correct answer for each: either the loader rejects the scene with an error that names
// the offending value's JSON Pointer and says what is wrong, or the scene renders with every pixel
// finite (and, where stated, the physically right value).
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <optional>
#include <string>

#include "api/scene_loader.h"
#include "support/robustness_scenes.h"

namespace specula {
namespace {

struct Outcome {
  std::optional<FloatImage> image;       // rendered
  std::vector<api::SceneIssue> issues;  // or rejected
};

Outcome load(const std::string& json) {
  Outcome out;
  try {
    const SceneDesc d = api::parseSceneText(json, api::LoadOptions{});
    out.image = test::renderScene(d);
  } catch (const api::SceneError& e) {
    out.issues = e.issues();
  }
  return out;
}

// A small scene: a lit sphere on a plane, with `extra` spliced into the top level and `objects` /
// `lights` replacing the defaults when given.
std::string scene(const std::string& camera, const std::string& objects, const std::string& lights,
                  const std::string& extra = "", const std::string& render = R"({"spp": 2, "max_depth": 6})",
                  const std::string& image = R"({"width": 16, "height": 12})") {
  return R"({"image": )" + image + R"(, "render": )" + render + R"(, "camera": )" + camera + R"(, "objects": )" +
         objects + R"(, "lights": )" + lights + (extra.empty() ? "" : ", " + extra) + "}";
}
const std::string kCamera = R"({"position": [0, 1, 4], "look_at": [0, 0.5, 0]})";
const std::string kObjects =
    R"([{"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": {"color": 0.5}},
        {"type": "sphere", "center": [0, 0.5, 0], "radius": 0.5, "material": {"color": 0.8}}])";
const std::string kLights = R"([{"type": "point", "position": [1, 3, 2], "intensity": 20}])";

void expectFinite(const Outcome& o, const std::string& what) {
  ASSERT_TRUE(o.image) << what << ": rejected: " << (o.issues.empty() ? "" : o.issues[0].pointer + ": " + o.issues[0].message);
  EXPECT_EQ(test::countNonFinite(*o.image), 0) << what;
}

void expectRejected(const Outcome& o, const std::string& pointer, const std::string& words, const std::string& what) {
  ASSERT_FALSE(o.image) << what << ": accepted, expected an error at " << pointer;
  ASSERT_FALSE(o.issues.empty());
  EXPECT_EQ(o.issues[0].pointer, pointer) << what;
  EXPECT_NE(o.issues[0].message.find(words), std::string::npos) << what << ": " << o.issues[0].message;
}

TEST(FinitePixelsTest, BaselineSceneIsFinite) { expectFinite(load(scene(kCamera, kObjects, kLights)), "baseline"); }

TEST(FinitePixelsTest, TinyButNonzeroDirectionsAreUsable) {
  // 1e-30 is nonzero (the loader accepts it) but its square underflows float: normalising it in
  // float gives 0/0. Correct answer: a direction is a direction at any length, the image equals the
  // one with the unit vector.
  const Outcome unit = load(scene(kCamera, kObjects, R"([{"type": "directional", "direction": [0.3, -1, -0.2], "irradiance": 2}])"));
  const Outcome tiny = load(scene(kCamera, kObjects, R"([{"type": "directional", "direction": [0.3e-30, -1e-30, -0.2e-30], "irradiance": 2}])"));
  expectFinite(tiny, "tiny light direction");
  ASSERT_TRUE(unit.image && tiny.image);
  for (int y = 0; y < 12; ++y)
    for (int x = 0; x < 16; ++x) EXPECT_NEAR(tiny.image->at(x, y).x, unit.image->at(x, y).x, 1e-6) << x << "," << y;

  const Outcome tinyUp = load(scene(R"({"position": [0, 1, 4], "look_at": [0, 0.5, 0], "up": [0, 1e-30, 0]})", kObjects, kLights));
  const Outcome plainUp = load(scene(kCamera, kObjects, kLights));
  expectFinite(tinyUp, "tiny camera up");
  ASSERT_TRUE(tinyUp.image && plainUp.image);
  for (int y = 0; y < 12; ++y)
    for (int x = 0; x < 16; ++x) EXPECT_NEAR(tinyUp.image->at(x, y).x, plainUp.image->at(x, y).x, 1e-6) << x << "," << y;
}

TEST(FinitePixelsTest, LookAtIndistinguishableFromPositionIsRejected) {
  // look_at - position = 1e-30 in float: no view direction can be formed from it.
  expectRejected(load(scene(R"({"position": [0, 1, 4], "look_at": [1e-30, 1, 4]})", kObjects, kLights)),
                 "/camera/look_at", "view direction", "look_at 1e-30 from position");
}

TEST(FinitePixelsTest, CameraFarFromTheOriginRendersFinite) {
  // The scene is stored relative to the camera (camera rays start at 0), so a camera at 1e30 sees a
  // scene 1e30 away: hit points that far out, whose shadow rays Embree cannot trace (it takes no
  // origin beyond 1.844e18), must still give finite pixels.
  // (It looks towards the scene: look_at - position must be normalisable in float, below ~1e19.)
  expectFinite(load(scene(R"({"position": [1e30, 1e30, 1e30], "look_at": [9.99999999999e29, 9.99999999999e29, 9.99999999999e29]})",
                          kObjects, kLights)),
               "camera at 1e30");
}

TEST(FinitePixelsTest, PositionBeyondFloatRangeOfTheCameraIsRejected) {
  expectRejected(load(scene(R"({"position": [1e300, 0, 4], "look_at": [1e300, 0, 0]})", kObjects, kLights)),
                 "/objects/0/point/0", "single-precision range of the camera position", "camera at 1e300");
}

TEST(FinitePixelsTest, ZeroAreaLightIsRejected) {
  expectRejected(load(scene(kCamera, kObjects,
                            R"([{"type": "area", "corner": [0, 2, 0], "edge_u": [1, 0, 0], "edge_v": [2, 0, 0], "radiance": 1}])")),
                 "/lights/0/edge_v", "parallel", "parallel edges");
  expectRejected(load(scene(kCamera, kObjects,
                            R"([{"type": "area", "corner": [0, 2, 0], "edge_u": [1, 0, 0], "edge_v": [0, 0, 0], "radiance": 1}])")),
                 "/lights/0/edge_v", "", "zero edge");
}

TEST(FinitePixelsTest, ExtremeIndicesOfRefractionRenderFinite) {
  // 1 / ior underflows to 0 for ior near FLT_MAX (flush-to-zero in the render threads): the old
  // float Fresnel returned 0/0 at normal incidence. Camera at the centre of the glass sphere: every
  // ray at normal incidence.
  for (const char* ior : {"1e-30", "1e-6", "1e20", "3e38"}) {
    const std::string objects = std::string(R"([{"type": "sphere", "center": [0, 0, 0], "radius": 1,
        "material": {"color": 0, "transmit": 1, "fresnel": true, "ior": )") + ior + "}}]";
    expectFinite(load(scene(R"({"position": [0, 0, 0], "look_at": [0, 0, -1]})", objects, "[]", R"("background": 0.5)")),
                 std::string("ior ") + ior + " from inside");
    expectFinite(load(scene(R"({"position": [0, 0, 3], "look_at": [0, 0, 0]})", objects, "[]", R"("background": 0.5)")),
                 std::string("ior ") + ior + " from outside");
  }
}

TEST(FinitePixelsTest, HugeAndTinySpheresRenderFinite) {
  // Radii whose square overflows (or underflows) float. Correct answers: a camera inside a sphere
  // of radius 1e30 sees the sphere everywhere (the old float quadratic returned NaN roots: a miss);
  // a sphere of radius 1e-30 is invisible at this resolution; both finite.
  const std::string huge =
      R"([{"type": "sphere", "center": [0, 0, 0], "radius": 1e30, "material": {"color": 0.5}}])";
  const Outcome in = load(scene(kCamera, huge, R"([{"type": "point", "position": [0, 0, 0], "intensity": 1}])",
                                R"("background": [0, 0, 1])"));
  expectFinite(in, "inside a sphere of radius 1e30");
  if (in.image) {
    int background = 0;
    for (int y = 0; y < 12; ++y)
      for (int x = 0; x < 16; ++x) background += in.image->at(x, y).z > 0 ? 1 : 0;
    EXPECT_EQ(background, 0) << "rays from inside escaped the sphere";
  }
  const std::string tiny =
      R"([{"type": "sphere", "center": [0, 0.5, 0], "radius": 1e-30, "material": {"color": 0.5}}])";
  expectFinite(load(scene(kCamera, tiny, kLights)), "sphere of radius 1e-30");
}

TEST(FinitePixelsTest, FarAwayAndDegenerateInputsRenderFinite) {
  // Each accepted by the loader; each must render finite.
  struct Case {
    const char* what;
    std::string json;
  };
  const Case cases[] = {
      {"camera at 1e18", scene(R"({"position": [1e18, 1e18, 1e18], "look_at": [0, 0, 0]})", kObjects, kLights)},
      {"fov 1e-30", scene(R"({"position": [0, 1, 4], "look_at": [0, 0.5, 0], "fov_deg": 1e-30})", kObjects, kLights)},
      {"fov 179.9999", scene(R"({"position": [0, 1, 4], "look_at": [0, 0.5, 0], "fov_deg": 179.9999})", kObjects, kLights)},
      {"plane normal 1e-30", scene(kCamera, R"([{"type": "plane", "point": [0, 0, 0], "normal": [0, 1e-30, 0], "material": {"color": 0.5}}])", kLights)},
      {"plane far away", scene(kCamera, R"([{"type": "plane", "point": [0, -1e30, 0], "normal": [0.1, 1, 0], "material": {"color": 0.5}}])", kLights)},
      {"uv_scale 1e30 checker", scene(kCamera, R"([{"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "uv_scale": 1e30, "material": {"color": "c"}}])", kLights,
                                      R"("textures": {"c": {"type": "checker", "scale": 1e30, "color_a": 1, "color_b": 0}})")},
      {"ellipsoid axes 1e-20", scene(kCamera, R"([{"type": "ellipsoid", "center": [0, 0.5, 0], "axes": [[1e-20, 0, 0], [0, 1e-20, 0], [0, 0, 1e-20]], "material": {"color": 0.5}}])", kLights)},
      {"ellipsoid axes 1e20", scene(kCamera, R"([{"type": "ellipsoid", "center": [0, 0, 0], "axes": [[1e20, 0, 0], [0, 1e20, 0], [0, 0, 1e20]], "material": {"color": 0.5}}])", kLights)},
      {"rectangle edges 1e-20", scene(kCamera, R"([{"type": "rectangle", "corner": [0, 0.5, 0], "edge_u": [1e-20, 0, 0], "edge_v": [0, 1e-20, 0], "material": {"color": 0.5}}])", kLights)},
      {"mesh scaled to 1e-30", scene(kCamera, R"([{"type": "mesh", "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "indices": [[0, 1, 2]], "transform": {"scale": 1e-30}, "material": {"color": 0.5}}])", kLights)},
      {"mesh vertex at 1e30", scene(kCamera, R"([{"type": "mesh", "vertices": [[0, 0, 0], [1e30, 0, 0], [0, 1, 0]], "indices": [[0, 1, 2]], "material": {"color": 0.5}}])", kLights)},
      {"sphere at 1e30", scene(kCamera, R"([{"type": "sphere", "center": [1e30, 0, 0], "radius": 1e29, "material": {"color": 0.5}}])", kLights)},
      {"point light on the sphere", scene(kCamera, kObjects, R"([{"type": "point", "position": [0, 1, 0], "intensity": 5}])")},
      {"area light 1e-20 wide", scene(kCamera, kObjects, R"([{"type": "area", "corner": [0, 2, 0], "edge_u": [1e-20, 0, 0], "edge_v": [0, 0, 1e-20], "radiance": 1e30}])")},
      {"huge radiance light", scene(kCamera, kObjects, R"([{"type": "area", "corner": [-1, 3, -1], "edge_u": [2, 0, 0], "edge_v": [0, 0, 2], "radiance": 1e30}])")},
      {"ior 1 glass", scene(kCamera, R"([{"type": "sphere", "center": [0, 0.5, 0], "radius": 0.5, "material": {"transmit": 1, "ior": 1, "fresnel": true}}])", kLights)},
  };
  for (const Case& c : cases) expectFinite(load(c.json), c.what);
}

TEST(FinitePixelsTest, RadianceThatOverflowsSampleSumsIsRejected) {
  // A 3e38 background is a valid float, but 16 samples of it sum to Inf in the film. Every colour
  // (background, light power, albedo) is limited to 1e30, which leaves a factor 5e3 of headroom
  // under FLT_MAX / 2^16 (the most samples a pixel may take) for sums over lights and bounces.
  expectRejected(load(scene(kCamera, kObjects, kLights, R"("background": 3e38)", R"({"spp": 16})")), "/background",
                 "<= 1e30", "background 3e38");
  expectRejected(load(scene(kCamera, kObjects, R"([{"type": "point", "position": [1, 3, 2], "intensity": [1, 2e38, 1]}])")),
                 "/lights/0/intensity/1", "<= 1e30", "intensity 2e38");
  // At the limit: a 1e30 background at 64 spp is finite (and 1e30 to the float rounding of the sum).
  const Outcome o = load(scene(kCamera, "[]", "[]", R"("background": 1e30)", R"({"spp": 64})"));
  expectFinite(o, "background 1e30 at 64 spp");
  if (o.image) {
    EXPECT_NEAR(o.image->at(3, 3).x, 1e30, 1e24);
  }
}

TEST(FinitePixelsTest, PointLightAlmostOnASurfaceStaysFinite) {
  // The camera looks straight down at the foot of a point light 2e-19 above a plane: irradiance
  // I / d^2 = 1e3 / 4e-38 is beyond float at the pixel centre.
  const Outcome o = load(scene(R"({"position": [0, 1, 0], "look_at": [0, 0, 0], "up": [0, 0, -1]})",
                               R"([{"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": {"color": 1}}])",
                               R"([{"type": "point", "position": [0, 2e-19, 0], "intensity": 1000}])", "",
                               R"({"spp": 1})", R"({"width": 1, "height": 1})"));
  expectFinite(o, "point light 2e-19 above a plane");
}

}  // namespace
}  // namespace specula
