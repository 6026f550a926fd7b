#pragma once
// The renderer's input: a scene fully resolved and validated (api/ fills it from JSON; core never
// sees JSON). Defaults here are the defaults of docs/scene-format.md.
#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "core/geometry/shape_list.h"
#include "core/image/tonemap.h"
#include "core/scene/lights.h"
#include "core/math/dvec.h"
#include "core/math/vec.h"
#include "core/shading/texture.h"

namespace specula {

struct ImageSettings {
  int width = 0, height = 0;
  ImageFormat format = ImageFormat::Png;
  float exposure = 1.0f;
  Tonemap tonemap = Tonemap::Clamp;
};

enum class SamplerType { Random, Stratified, Sobol };

// How the diffuse light of area lights is estimated (Integrator::direct): by sampling alone, as
// its unshadowed value in closed form plus the sampled light that shadows take away (a control
// variate; docs/numerics.md, "The unshadowed light in closed form"), or as the closed form times the
// pixel's fraction of sampled light that shadows let through (the ratio estimator,
// core/render/ratio_estimator.h).
enum class DirectEstimator { Sampled, ControlVariate, Ratio };

struct RenderSettings {
  int spp = 16;
  SamplerType sampler = SamplerType::Sobol;
  int lightSamples = 1;
  LightSampling lightSampling = LightSampling::SolidAngle;  // an addition to the contract
  DirectEstimator directEstimator = DirectEstimator::Sampled;  // an addition to the contract
  int maxDepth = 8;
  float minWeight = 0.001f;
  uint64_t seed = 0;
  std::optional<float> targetError;
  std::optional<double> timeLimitS;
};

enum class FovAxis { Vertical, Horizontal };

// Positions in a SceneDesc are relative to the camera when the loader made it (docs/numerics.md,
// "Positions relative to the camera"): position is then 0 and worldPosition says where the camera is
// in the scene's own coordinates (in double; the core does not use it).
struct CameraDesc {
  Vec3 position, lookAt, up{0, 1, 0};
  DVec3 worldPosition;
  float fovDeg = 40.0f;
  FovAxis fovAxis = FovAxis::Vertical;
};

// A colour slot that is either a constant or a texture (index into SceneDesc::textures).
struct ColorSource {
  Color constant{0.5f};
  int texture = -1;
};

struct Material {
  ColorSource color;       // diffuse albedo rho_d
  Color specular{0.0f};    // k_s
  float shininess = 16.0f;
  float reflect = 0.0f;
  float transmit = 0.0f;
  float ior = 1.5f;
  bool fresnel = false;
  int normalMap = -1;      // texture index, texels in raw [0,1]
};

struct ObjectDesc {
  ShapeDesc shape;  // one of the closed set of core/geometry/shape_list.h
  int material = 0;  // index into SceneDesc::materials
};

struct SceneDesc {
  ImageSettings image;
  RenderSettings render;
  CameraDesc camera;
  Color background{0.0f};
  std::vector<Texture> textures;
  std::vector<Material> materials;
  std::vector<ObjectDesc> objects;
  std::vector<LightDesc> lights;  // one of the closed set of core/scene/lights.h
};

}  // namespace specula
