#pragma once
// Small SceneDesc builders for tests that bypass JSON (the loader has its own tests).
#include "core/scene/scene_desc.h"

namespace specula::test {

inline SceneDesc baseScene(int w, int h) {
  SceneDesc s;
  s.image.width = w;
  s.image.height = h;
  s.render.spp = 1;
  s.render.seed = 7;
  s.camera.position = {0, 4, 0.001f};
  s.camera.lookAt = {0, 0, 0};
  s.camera.up = {0, 0, -1};
  s.camera.fovDeg = 60;
  return s;
}

inline int addMaterial(SceneDesc& s, Material m) {
  s.materials.push_back(m);
  return int(s.materials.size()) - 1;
}

inline Material diffuse(float rho) {
  Material m;
  m.color.constant = Color(rho);
  return m;
}

inline void addPlane(SceneDesc& s, Vec3 point, Vec3 normal, int material) {
  PlaneDesc p;
  p.point = point;
  p.normal = normal;
  s.objects.push_back({p, material});
}

inline void addSphere(SceneDesc& s, Vec3 c, float r, int material) {
  s.objects.push_back({SphereDesc{c, r}, material});
}

}  // namespace specula::test
