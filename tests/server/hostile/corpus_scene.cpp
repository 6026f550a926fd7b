// Well-formed JSON that breaks the scene format: wrong types, NaN-like values, zero, negative and
// astronomically large sizes, sample counts and limits.
#include "server/hostile/hostile_case.h"

namespace specula::test::hostile {

using nlohmann::json;

namespace {

// Sets the value at `pointer` (an existing or new member) and expects that pointer back.
HostileCase setCase(std::string name, std::string category, const std::string& pointer, json value,
                    int status = 400, std::string slug = "invalid-scene", std::string expectPointer = "") {
  if (expectPointer.empty()) expectPointer = pointer;
  return sceneCase(std::move(name), std::move(category),
                   [pointer, value = std::move(value)](json& s, const CaseContext&) {
                     s[json::json_pointer(pointer)] = value;
                   },
                   expectPointer, status, std::move(slug));
}

}  // namespace

std::vector<HostileCase> sceneCases() {
  const char* kT = "wrong-types";
  const char* kV = "nan-like-values";
  const char* kS = "sizes-and-limits";
  std::vector<HostileCase> c;
  // Wrong types.
  c.push_back(setCase("WidthString", kT, "/image/width", "64"));
  c.push_back(setCase("WidthBool", kT, "/image/width", true));
  c.push_back(setCase("WidthNull", kT, "/image/width", nullptr));
  c.push_back(setCase("WidthArray", kT, "/image/width", {8}));
  c.push_back(setCase("WidthObject", kT, "/image/width", {{"value", 8}}));
  c.push_back(setCase("ImageIsArray", kT, "/image", {8, 8}));
  c.push_back(setCase("CameraIsString", kT, "/camera", "front"));
  c.push_back(setCase("ObjectsIsObject", kT, "/objects", {{"0", 1}}));
  c.push_back(setCase("ObjectsIsString", kT, "/objects", "sphere"));
  c.push_back(setCase("LightsIsNumber", kT, "/lights", 5));
  c.push_back(setCase("ObjectIsNumber", kT, "/objects/0", 7));
  c.push_back(setCase("UnknownObjectType", kT, "/objects/0/type", "cube"));
  c.push_back(setCase("ObjectTypeNumber", kT, "/objects/0/type", 3));
  c.push_back(setCase("CenterTwoComponents", kT, "/objects/0/center", {1, 2}));
  c.push_back(setCase("CenterFourComponents", kT, "/objects/0/center", {1, 2, 3, 4}, 400, "invalid-scene",
                      "/objects/0/center"));
  c.push_back(setCase("CenterStringComponent", kT, "/objects/0/center/1", "0"));
  c.push_back(setCase("ColorString", kT, "/objects/0/material/color", "red"));
  c.push_back(setCase("UnknownMaterialName", kT, "/objects/0/material", "no-such-material"));
  c.push_back(setCase("SppFraction", kT, "/render/spp", 1.5));
  c.push_back(setCase("SamplerUnknown", kT, "/render/sampler", "quantum"));
  c.push_back(setCase("FormatUnknown", kT, "/image/format", "gif"));
  c.push_back(setCase("SeedString", kT, "/render/seed", "abc"));
  c.push_back(setCase("VersionTwo", kT, "/version", 2));
  c.push_back(setCase("UnknownTopLevelKey", kT, "/imgae", {{"width", 8}}));
  c.push_back(sceneCase("MissingCamera", kT, [](json& s, const CaseContext&) { s.erase("camera"); }, "/camera"));
  c.push_back(sceneCase("MissingImage", kT, [](json& s, const CaseContext&) { s.erase("image"); }, "/image"));
  c.push_back(setCase("LightWithoutPower", kT, "/lights/0", {{"type", "point"}, {"position", {0, 1, 0}}}, 400,
                      "invalid-scene", "/lights/0/intensity"));
  c.push_back(setCase("MeshIndexOutOfRange", kT, "/objects/0",
                      {{"type", "mesh"}, {"vertices", {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}}, {"indices", {{0, 1, 3000000000LL}}},
                       {"material", {{"color", 0.5}}}},
                      400, "invalid-scene", "/objects/0/indices/0/2"));

  // NaN-like values: strings and non-finite or out-of-range numbers where a finite number belongs.
  c.push_back(setCase("RadiusNaNString", kV, "/objects/0/radius", "NaN"));
  c.push_back(setCase("RadiusInfString", kV, "/objects/0/radius", "inf"));
  c.push_back(setCase("RadiusNegativeZero", kV, "/objects/0/radius", -0.0));
  c.push_back(setCase("RadiusNegative", kV, "/objects/0/radius", -1));
  c.push_back(setCase("RadiusHuge", kV, "/objects/0/radius", 1e300));
  c.push_back(setCase("ColorAbove1e30", kV, "/objects/0/material/color", 1e31));
  c.push_back(setCase("ColorNegative", kV, "/objects/0/material/color", -0.5));
  // The scene is stored relative to the camera: a camera 1e300 away leaves the view direction (and
  // every position) beyond single precision; the first error is the view direction's.
  c.push_back(setCase("CameraPositionHuge", kV, "/camera/position/0", 1e300, 400, "invalid-scene", "/camera/look_at"));
  c.push_back(sceneCase("CameraLooksAtItself", kV, [](json& s, const CaseContext&) {
    s["camera"]["look_at"] = s["camera"]["position"];
  }, "/camera/look_at"));
  c.push_back(setCase("FovZero", kV, "/camera/fov_deg", 0));
  c.push_back(setCase("Fov180", kV, "/camera/fov_deg", 180));
  c.push_back(setCase("ExposureZero", kV, "/image/exposure", 0));
  c.push_back(setCase("IorNegative", kV, "/objects/0/material/ior", -1.5));
  c.push_back(setCase("ReflectAboveOne", kV, "/objects/0/material/reflect", 2));
  c.push_back(setCase("IntensityNaNString", kV, "/lights/0/intensity", "nan"));
  c.push_back(setCase("TargetErrorZero", kV, "/render/target_error", 0));
  c.push_back(setCase("TimeLimitNegative", kV, "/render/time_limit_s", -1));

  // Zero, negative and huge sizes; billions of pixels and samples.
  c.push_back(setCase("WidthZero", kS, "/image/width", 0));
  c.push_back(setCase("HeightNegative", kS, "/image/height", -8));
  c.push_back(setCase("WidthFraction", kS, "/image/width", 8.5));
  c.push_back(setCase("WidthBeyondInt", kS, "/image/width", 4294967297LL));
  c.push_back(setCase("WidthBeyondInt64", kS, "/image/width", 1e300));
  c.push_back(sceneCase("OneBillionPixels", kS, [](json& s, const CaseContext&) {
    s["image"] = {{"width", 31623}, {"height", 31623}};
  }, "/image", 413, "image-too-large"));
  c.push_back(sceneCase("BillionByOne", kS, [](json& s, const CaseContext&) {
    s["image"] = {{"width", 1'000'000'000}, {"height", 1}};
  }, "/image", 413, "image-too-large"));
  c.push_back(sceneCase("JustOverPixelLimit", kS, [](json& s, const CaseContext&) {
    s["image"] = {{"width", 4097}, {"height", 4096}};
  }, "/image", 413, "image-too-large"));
  c.push_back(setCase("Spp1e12", kS, "/render/spp", 1e12));
  c.push_back(setCase("SppInt64Max", kS, "/render/spp", 9223372036854775807LL));
  c.push_back(setCase("SppOverLimit", kS, "/render/spp", 4097));
  c.push_back(setCase("SppZero", kS, "/render/spp", 0));
  c.push_back(setCase("SppNegative", kS, "/render/spp", -16));
  c.push_back(setCase("LightSamplesBillion", kS, "/render/light_samples", 1'000'000'000));
  c.push_back(setCase("LightSamplesZero", kS, "/render/light_samples", 0));
  c.push_back(setCase("MaxDepthMillion", kS, "/render/max_depth", 1'000'000));
  c.push_back(setCase("MaxDepthNegative", kS, "/render/max_depth", -1));
  c.push_back(setCase("CheckerScaleZero", kS, "/textures/c", {{"type", "checker"}, {"scale", 0}}, 400,
                      "invalid-scene", "/textures/c/scale"));
  return c;
}

}  // namespace specula::test::hostile
