// Where the scene sits in the world does not matter, only the camera's view of it: the bundled
// soft-shadow, glass and mesh scenes, loaded from JSON as a user writes them, translated by
// T = 1e3 .. 1e12, scaled by S = 1e-6 and 1e6, and scaled by 1e-6 then translated by 1e3 and 1e6,
// render as the originals do. The loader keeps positions in double and stores them relative to the
// camera (api/shape_checks.h readPoint; docs/numerics.md, "Positions relative to the camera"), so the
// renderer's single precision is spent on distances from the camera, not on the world's origin.
//
// How a scene is moved: every position p becomes S p + T (camera position and look_at, centres,
// plane points, corners, light positions, mesh translations); every length and edge is multiplied by
// S (radii, ellipsoid axes, rectangle and light edges, mesh scales); point-light intensities by S^2
// (the irradiance I / d^2 is unchanged) and plane uv scales by 1 / S (texels stay where they were).
// Radiance, directions and everything else are kept. T runs along a unit direction with no zero
// component, so that every coordinate changes.
//
// What is compared, on the linear image at a reduced size and sample count (the same seed, so the
// same random numbers per pixel and sample):
//   * pooled difference: the image averaged over 8x8-pixel blocks; sum of |moved - original| over
//     the blocks' luminances, over the sum of the original's. Bound 2%: a user sees no change.
//   * lit pixels gone dark: pixels whose original luminance is at least 0.05 and whose moved one is
//     less than half of it. Bound: none. (Before this was done, T = 1e7 gave 36% and dark pixels.)
// Each case prints its figures; docs/robustness.md records them.
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "api/scene_loader.h"
#include "support/scene_builders.h"

namespace specula {
namespace {

using nlohmann::json;
using api::LoadOptions;
using api::parseScene;
using api::SceneError;

constexpr int kWidth = 128;  // the bundled scenes are rendered this wide, height by their aspect
constexpr int kSpp = 4;
constexpr double kPooledBound = 0.02;
constexpr double kLitLuminance = 0.05;

json readScene(const std::string& name) {
  std::ifstream in(std::string(SPECULA_SOURCE_DIR) + "/scenes/" + name);
  std::stringstream text;
  text << in.rdbuf();
  json doc = json::parse(text.str());
  const int w = doc["image"]["width"], h = doc["image"]["height"];
  doc["image"]["width"] = kWidth;
  doc["image"]["height"] = (kWidth * h + w / 2) / w;
  doc["render"]["spp"] = kSpp;
  doc["render"].erase("target_error");
  doc["render"].erase("time_limit_s");
  return doc;
}

struct Move {
  double scale = 1, translation = 0;
};

// S p + T along a fixed unit direction with three different nonzero components.
json movePoint(const json& p, const Move& m) {
  static const double dir[3] = {0.6, 0.48, -0.64};
  json out = json::array();
  for (int i = 0; i < 3; ++i) out.push_back(p[i].get<double>() * m.scale + dir[i] * m.translation);
  return out;
}
json scaleVector(const json& v, double s) {
  json out = json::array();
  for (int i = 0; i < 3; ++i) out.push_back(v[i].get<double>() * s);
  return out;
}
json scaleNumberOrVector(const json& v, double s) {
  if (v.is_number()) return v.get<double>() * s;
  return scaleVector(v, s);
}

json moved(json doc, const Move& m) {
  const double s = m.scale;
  doc["camera"]["position"] = movePoint(doc["camera"]["position"], m);
  doc["camera"]["look_at"] = movePoint(doc["camera"]["look_at"], m);
  for (json& o : doc["objects"]) {
    const std::string type = o["type"];
    if (type == "sphere") {
      o["center"] = movePoint(o["center"], m);
      o["radius"] = o["radius"].get<double>() * s;
    } else if (type == "ellipsoid") {
      o["center"] = movePoint(o["center"], m);
      for (json& a : o["axes"]) a = scaleVector(a, s);
    } else if (type == "plane") {
      o["point"] = movePoint(o["point"], m);
      if (o.contains("uv_scale")) o["uv_scale"] = scaleNumberOrVector(o["uv_scale"], 1 / s);
    } else if (type == "rectangle") {
      o["corner"] = movePoint(o["corner"], m);
      o["edge_u"] = scaleVector(o["edge_u"], s);
      o["edge_v"] = scaleVector(o["edge_v"], s);
    } else if (type == "mesh") {
      json& t = o["transform"];  // every bundled mesh has one; one with a translation of 0 is made here
      t["translate"] = movePoint(t.value("translate", json::array({0, 0, 0})), m);
      t["scale"] = scaleNumberOrVector(t.value("scale", json(1.0)), s);
    } else {
      ADD_FAILURE() << "moved(): no rule for object type " << type;
    }
  }
  for (json& l : doc["lights"]) {
    const std::string type = l["type"];
    if (type == "point") {
      l["position"] = movePoint(l["position"], m);
      l["intensity"] = scaleNumberOrVector(l["intensity"], s * s);
    } else if (type == "area") {
      l["corner"] = movePoint(l["corner"], m);
      l["edge_u"] = scaleVector(l["edge_u"], s);
      l["edge_v"] = scaleVector(l["edge_v"], s);
    } else if (type != "directional") {
      ADD_FAILURE() << "moved(): no rule for light type " << type;
    }
  }
  return doc;
}

FloatImage renderJson(const json& doc) {
  LoadOptions options;
  options.assetRoot = std::string(SPECULA_SOURCE_DIR) + "/scenes";
  return test::renderScene(parseScene(doc, options));
}

struct Difference {
  double pooled = 0;  // relative, over 8x8 blocks
  int litGoneDark = 0, lit = 0;
};

Difference compare(const FloatImage& original, const FloatImage& moved) {
  Difference d;
  double sumDiff = 0, sumOriginal = 0;
  for (int by = 0; by < original.height; by += 8) {
    for (int bx = 0; bx < original.width; bx += 8) {
      double a = 0, b = 0;
      for (int y = by; y < std::min(by + 8, original.height); ++y) {
        for (int x = bx; x < std::min(bx + 8, original.width); ++x) {
          const double lo = luminance(original.at(x, y)), lm = luminance(moved.at(x, y));
          a += lo;
          b += lm;
          if (lo >= kLitLuminance) {
            ++d.lit;
            if (!(lm >= 0.5 * lo)) ++d.litGoneDark;
          }
        }
      }
      sumDiff += std::fabs(b - a);
      sumOriginal += a;
    }
  }
  d.pooled = sumOriginal > 0 ? sumDiff / sumOriginal : 0;
  return d;
}

class WorldPositionTest : public ::testing::TestWithParam<const char*> {};

TEST_P(WorldPositionTest, MovedAndScaledScenesRenderAsTheOriginal) {
  const json doc = readScene(GetParam());
  const FloatImage original = renderJson(doc);
  const Move moves[] = {{1, 1e3},    {1, 1e5},    {1, 1e7}, {1, 1e9}, {1, 1e12},
                        {1e-6, 0},   {1e6, 0},    {1e-6, 1e3}, {1e-6, 1e6}};
  for (const Move& m : moves) {
    const Difference d = compare(original, renderJson(moved(doc, m)));
    std::printf("[ world    ] %-22s scale %-6g translation %-6g: pooled difference %.4f%%, %d of %d lit pixels dark\n",
                GetParam(), m.scale, m.translation, 100 * d.pooled, d.litGoneDark, d.lit);
    EXPECT_LT(d.pooled, kPooledBound) << GetParam() << " scale " << m.scale << " translation " << m.translation;
    EXPECT_EQ(d.litGoneDark, 0) << GetParam() << " scale " << m.scale << " translation " << m.translation;
    EXPECT_GT(d.lit, original.width * original.height / 10) << "the scene should be mostly lit";
  }
}

INSTANTIATE_TEST_SUITE_P(BundledScenes, WorldPositionTest,
                         ::testing::Values("soft_shadows.json", "magnifying_glass.json", "meshes.json"),
                         [](const auto& info) {
                           std::string name = info.param;
                           name = name.substr(0, name.find('.'));
                           name.erase(std::remove(name.begin(), name.end(), '_'), name.end());
                           return name;
                         });

// The camera may be anywhere: what is limited is the distance from it (the scene is kept in
// camera-relative single precision), and the error names the position that is too far.
TEST(WorldPositionLimits, PositionsAreLimitedRelativeToTheCameraNotTheOrigin) {
  const json doc = readScene("soft_shadows.json");
  // A camera (and scene) 1e19 from the origin: beyond the old limit on the camera's coordinates.
  EXPECT_NO_THROW(parseScene(moved(doc, {1e4, 1e19}), LoadOptions{}));
  json away = doc;
  away["objects"][1]["center"] = {0, 1e39, 0};
  try {
    parseScene(away, LoadOptions{});
    ADD_FAILURE() << "a sphere 1e39 from the camera was accepted";
  } catch (const SceneError& e) {
    ASSERT_FALSE(e.issues().empty());
    EXPECT_EQ(e.issues()[0].pointer, "/objects/1/center/1") << e.what();
    EXPECT_NE(e.issues()[0].message.find("within single-precision range of the camera position"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace specula
