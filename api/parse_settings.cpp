// The "image", "render" and "camera" sections.
#include <algorithm>
#include <cfloat>
#include <climits>
#include <cmath>

#include "api/json_values.h"
#include "api/load_context.h"
#include "api/shape_checks.h"

namespace specula::api {

void parseImageSettings(LoadContext& ctx, const JsonNode& node) {
  ObjectReader r(node);
  if (!r.valid()) return;
  ImageSettings& image = ctx.scene.image;
  std::optional<long long> width, height;
  if (auto n = r.require("width")) width = readInteger(*n, 1, INT_MAX);
  if (auto n = r.require("height")) height = readInteger(*n, 1, INT_MAX);
  if (width && height) {
    const long long pixels = *width * *height;  // both <= INT_MAX: no overflow
    if (pixels > ctx.options.limits.maxPixels) {
      node.fail("width x height = " + std::to_string(*width) + " x " + std::to_string(*height) + " = " +
                std::to_string(pixels) + " pixels, over the limit of " +
                std::to_string(ctx.options.limits.maxPixels));
    } else {
      image.width = int(*width);
      image.height = int(*height);
    }
  }
  if (auto n = r.get("format"))
    if (auto v = readEnum<ImageFormat>(*n, {{"png", ImageFormat::Png}, {"exr", ImageFormat::Exr}}))
      image.format = *v;
  if (auto n = r.get("exposure"))
    if (auto v = readFloat(*n, NumberRule::positive())) image.exposure = *v;
  if (auto n = r.get("tonemap"))
    if (auto v = readEnum<Tonemap>(*n, {{"clamp", Tonemap::Clamp}, {"exposure", Tonemap::Exposure}}))
      image.tonemap = *v;
  r.reportUnknownKeys();
}

void parseRenderSettings(LoadContext& ctx, const JsonNode& node) {
  ObjectReader r(node);
  if (!r.valid()) return;
  RenderSettings& render = ctx.scene.render;
  const LoadLimits& limits = ctx.options.limits;
  constexpr const char* kLimit = "the configured limit";
  if (auto n = r.get("spp"))
    if (auto v = readInteger(*n, 1, limits.maxSpp, kLimit)) render.spp = int(*v);
  if (auto n = r.get("sampler"))
    if (auto v = readEnum<SamplerType>(*n, {{"random", SamplerType::Random},
                                            {"stratified", SamplerType::Stratified},
                                            {"sobol", SamplerType::Sobol}}))
      render.sampler = *v;
  if (auto n = r.get("light_samples"))
    if (auto v = readInteger(*n, 1, std::min<long long>(limits.maxLightSamples, INT_MAX), kLimit))
      render.lightSamples = int(*v);
  if (auto n = r.get("light_sampling"))  // Specula's addition to the contract
    if (auto v = readEnum<LightSampling>(*n, {{"solid_angle", LightSampling::SolidAngle},
                                              {"area", LightSampling::Area}}))
      render.lightSampling = *v;
  if (auto n = r.get("direct_estimator"))  // Specula's addition to the contract
    if (auto v = readEnum<DirectEstimator>(*n, {{"sampled", DirectEstimator::Sampled},
                                                {"control_variate", DirectEstimator::ControlVariate},
                                                {"ratio", DirectEstimator::Ratio}}))
      render.directEstimator = *v;
  if (auto n = r.get("max_depth"))
    if (auto v = readInteger(*n, 0, limits.maxDepth, kLimit)) render.maxDepth = int(*v);
  if (auto n = r.get("min_weight"))
    if (auto v = readFloat(*n, NumberRule::nonNegative())) render.minWeight = *v;
  if (auto n = r.get("seed"))
    if (auto v = readSeed(*n)) render.seed = *v;
  if (auto n = r.get("target_error"); n && !n->value().is_null())
    if (auto v = readFloat(*n, NumberRule::positive())) render.targetError = *v;
  if (auto n = r.get("time_limit_s"); n && !n->value().is_null())
    if (auto v = readNumber(*n, NumberRule::positive())) render.timeLimitS = *v;
  r.reportUnknownKeys();
}

void parseCamera(LoadContext& ctx, const JsonNode& node) {
  ObjectReader r(node);
  if (!r.valid()) return;
  CameraDesc& camera = ctx.scene.camera;
  // The camera may be anywhere (any finite position): the scene is stored relative to it, in
  // double until that subtraction (ctx.origin), so only distances from the camera are limited.
  std::optional<DVec3> position, lookAt;
  std::optional<Vec3> up = camera.up;
  auto positionNode = r.require("position");
  if (positionNode) position = readDVec3(*positionNode);
  auto lookAtNode = r.require("look_at");
  if (lookAtNode) lookAt = readDVec3(*lookAtNode);
  auto upNode = r.get("up");
  if (upNode) up = readNonzeroVec3(*upNode);
  if (position) ctx.origin = *position;
  // The camera forms its view direction in float: the difference (taken in double) must be
  // representable and normalisable there (a look_at 1e-30 from the position gives 0/0).
  std::optional<Vec3> view;
  if (position && lookAt) {
    const DVec3 d = *lookAt - *position;
    const Vec3 v = d.toFloat();
    const float view2 = lengthSquared(v);
    if (*position == *lookAt) {
      lookAtNode->fail("must differ from position (the view direction would be undefined), got " +
                       describeJson(lookAtNode->value()));
    } else if (!(view2 >= FLT_MIN) || !std::isfinite(view2)) {
      lookAtNode->fail("look_at - position cannot be normalised in single precision, so there is no view direction "
                       "(make them differ by more than 1e-19 and less than 1e19), got " +
                       describeJson(lookAtNode->value()));
    } else if (up && upNode && nearlyParallel(*up, v)) {
      upNode->fail("must not be parallel to the view direction (look_at - position), got " +
                   describeJson(upNode->value()));
    } else if (up && !upNode && nearlyParallel(*up, v)) {
      // The default up is implied: name the key the user has to add.
      ctx.issues.add(node.childPointer("up"),
                     "the default [0, 1, 0] is parallel to the view direction (look_at - position); "
                     "give an up vector");
    } else {
      view = v;
    }
  }
  camera.position = Vec3(0.0f);
  camera.worldPosition = ctx.origin;
  if (view) camera.lookAt = *view;
  if (up) camera.up = normalisableDirection(*up);  // any nonzero length (the camera normalises in float)
  if (auto n = r.get("fov_deg"))
    if (auto v = readFloat(*n, NumberRule::open(0, 180))) camera.fovDeg = *v;
  if (auto n = r.get("fov_axis"))
    if (auto v = readEnum<FovAxis>(*n, {{"vertical", FovAxis::Vertical}, {"horizontal", FovAxis::Horizontal}}))
      camera.fovAxis = *v;
  r.reportUnknownKeys();
}

}  // namespace specula::api
