#pragma once
// A scene ready to trace: the Embree scene built and committed once, the camera, materials,
// textures and lights in the form the integrator reads, and which features the scene uses
// (so a scene without transmission or area lights pays nothing for them).
#include <memory>
#include <vector>

#include "core/embree/embree_scene.h"
#include "core/render/camera.h"
#include "core/scene/lights.h"
#include "core/scene/scene_desc.h"

namespace specula {

struct SceneFeatures {
  bool transmission = false;  // any material with transmit > 0: shadow rays must see through
  bool areaLights = false;
  bool textures = false;
  bool normalMaps = false;
  bool userGeometry = false;  // any analytic primitive (else triangles only)
};

class PreparedScene {
 public:
  // maxBuildBytes > 0 caps the Embree memory of the build (SceneMemoryLimitError past it).
  explicit PreparedScene(const SceneDesc& desc, size_t maxBuildBytes = 0);

  const EmbreeScene& embree() const { return *embree_; }
  const Camera& camera() const { return camera_; }
  const ImageSettings& image() const { return image_; }
  const RenderSettings& settings() const { return settings_; }
  Color background() const { return background_; }
  const std::vector<Material>& materials() const { return materials_; }
  const std::vector<Texture>& textures() const { return textures_; }
  const std::vector<int>& objectMaterials() const { return objectMaterials_; }
  const LightSet& lights() const { return lights_; }
  // The lights that camera rays see, indexed by the light index of a HitTarget::Kind::AreaLight hit.
  const std::vector<AreaLight>& areaLights() const { return lights_.of<AreaLight>(); }
  const SceneFeatures& features() const { return features_; }
  // For benchmarks: trace as if the scene used every feature (the general shadow-ray walk through
  // transmissive surfaces, and so on), to measure what skipping unused features saves.
  void assumeAllFeatures() {
    features_.transmission = features_.areaLights = features_.textures = features_.normalMaps = true;
  }

 private:
  ImageSettings image_;
  RenderSettings settings_;
  Camera camera_;
  Color background_;
  std::vector<Material> materials_;
  std::vector<Texture> textures_;
  std::vector<int> objectMaterials_;
  LightSet lights_;
  SceneFeatures features_;
  std::unique_ptr<EmbreeScene> embree_;
};

}  // namespace specula
