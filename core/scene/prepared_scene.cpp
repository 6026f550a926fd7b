#include "core/scene/prepared_scene.h"

namespace specula {
namespace {

template <class... Fs>
struct Overloaded : Fs... { using Fs::operator()...; };
template <class... Fs>
Overloaded(Fs...) -> Overloaded<Fs...>;

}  // namespace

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
    std::visit(Overloaded{
                   [&](const SphereDesc& s) { geometry.spheres.add(Sphere(s.center, s.radius), i); },
                   [&](const EllipsoidDesc& e) {
                     geometry.ellipsoids.add(Ellipsoid(e.center, e.axes[0], e.axes[1], e.axes[2]), i);
                   },
                   [&](const PlaneDesc& p) { geometry.planes.add(Plane(p.point, p.normal, p.uAxis, p.uvScale), i); },
                   [&](const RectangleDesc& r) { geometry.rectangles.add(Rectangle(r.corner, r.edgeU, r.edgeV), i); },
                   [&](const MeshDesc& m) {
                     geometry.meshes.push_back(m.mesh);
                     geometry.meshObjects.push_back(i);
                   },
               },
               obj.shape);
  }
  features_.userGeometry = !geometry.spheres.empty() || !geometry.ellipsoids.empty() ||
                           !geometry.planes.empty() || !geometry.rectangles.empty();

  for (const LightDesc& light : desc.lights) {
    std::visit(Overloaded{
                   [&](const PointLightDesc& p) { pointLights_.push_back({p.position, p.intensity}); },
                   [&](const DirectionalLightDesc& d) {
                     directionalLights_.push_back({-normalize(d.direction), d.irradiance});
                   },
                   [&](const AreaLightDesc& a) {
                     const int id = int(areaLights_.size());
                     areaLights_.push_back({Rectangle(a.corner, a.edgeU, a.edgeV), a.radiance, a.twoSided});
                     if (a.visible) geometry.areaLights.add(areaLights_.back().shape, id);
                   },
               },
               light);
  }
  features_.areaLights = !areaLights_.empty();
  embree_ = std::make_unique<EmbreeScene>(std::move(geometry), maxBuildBytes);
}

}  // namespace specula
