#include "core/scene/prepared_scene.h"

#include <type_traits>

namespace specula {

PreparedScene::PreparedScene(const SceneDesc& desc, size_t maxBuildBytes)
    : image_(desc.image),
      settings_(desc.render),
      camera_(desc.camera, desc.image.width, desc.image.height),
      background_(desc.background),
      materials_(desc.materials),
      textures_(desc.textures) {
  for (const Material& m : materials_) {
    features_.transmission = features_.transmission || m.transmit > 0;
    features_.textures = features_.textures || m.color.texture >= 0;
    features_.normalMaps = features_.normalMaps || m.normalMap >= 0;
  }

  GeometrySet geometry;
  for (int i = 0; i < int(desc.objects.size()); ++i) {
    const ObjectDesc& obj = desc.objects[i];
    objectMaterials_.push_back(obj.material);
    std::visit(
        [&](const auto& d) {
          using Desc = std::decay_t<decltype(d)>;
          if constexpr (std::is_same_v<Desc, MeshDesc>) {
            geometry.meshes.push_back(d.mesh);
            geometry.meshObjects.push_back(i);
          } else {
            using Shape = ShapeOf<Desc>;
            geometry.group<Shape>().add(Shape(d), i);
          }
        },
        obj.shape);
  }
  features_.userGeometry = geometry.hasAnalytic();

  for (const LightDesc& light : desc.lights) {
    std::visit(
        [&](const auto& d) {
          using Light = TypeWithDesc<LightTypes, std::decay_t<decltype(d)>>;
          std::vector<Light>& ofType = lights_.of<Light>();
          ofType.emplace_back(d);
          if constexpr (Light::kSeenByRays) {
            if (ofType.back().visible) geometry.areaLights.add(ofType.back().shape, int(ofType.size()) - 1);
          }
        },
        light);
  }
  features_.areaLights = !areaLights().empty();
  embree_ = std::make_unique<EmbreeScene>(std::move(geometry), maxBuildBytes);
}

}  // namespace specula
