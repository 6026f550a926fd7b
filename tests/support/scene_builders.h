#pragma once
// Small SceneDesc builders for tests that bypass JSON (the loader has its own tests), and
// rendering such a scene to the end.
#include "core/render/renderer.h"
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

// A one-sided rectangular area light over corner + [0, 1] edgeU + [0, 1] edgeV; it emits along
// edgeU x edgeV and is visible to the camera.
inline AreaLightDesc areaLight(Vec3 corner, Vec3 edgeU, Vec3 edgeV, Color radiance) {
  AreaLightDesc a;
  a.corner = corner;
  a.edgeU = edgeU;
  a.edgeV = edgeV;
  a.radiance = radiance;
  return a;
}

// A noisy scene of every kind of shading at once: a diffuse floor, a glass sphere and a diffuse
// one under a square area light; 5 stratified samples a pixel, 3 light samples.
inline SceneDesc noisyScene(int w, int h) {
  SceneDesc s = baseScene(w, h);
  s.camera.position = {0, 2, 5};
  s.camera.lookAt = {0, 0.5f, 0};
  s.camera.up = {0, 1, 0};
  s.render.spp = 5;
  s.render.lightSamples = 3;
  s.render.sampler = SamplerType::Stratified;
  addPlane(s, {0, 0, 0}, {0, 1, 0}, addMaterial(s, diffuse(0.7f)));
  Material glass;
  glass.transmit = 0.7f;
  glass.reflect = 0.1f;
  glass.fresnel = true;
  addSphere(s, {-0.6f, 0.5f, 0}, 0.5f, addMaterial(s, glass));
  addSphere(s, {0.7f, 0.5f, 0}, 0.5f, addMaterial(s, diffuse(0.4f)));
  s.lights.push_back(areaLight({-1, 3, -1}, {2, 0, 0}, {0, 0, 2}, Color(5.0f)));
  return s;
}

// Options for a render on `threads` threads in tiles of `tileSize` pixels, nothing else set.
inline RenderOptions renderOptions(int threads, int tileSize = RenderOptions().tileSize) {
  RenderOptions opt;
  opt.threads = threads;
  opt.tileSize = tileSize;
  return opt;
}

// What a finished render gives back.
struct RenderResult {
  FloatImage image;
  RenderStats stats;
};

// Renders desc to the end (by default on two threads, in the renderer's default tiles).
inline RenderResult render(const SceneDesc& desc, const RenderOptions& opt = renderOptions(2)) {
  const PreparedScene scene(desc);
  Renderer r(scene, opt);
  RenderResult out;
  out.stats = r.run();
  out.image = r.film().image();
  return out;
}

// The image alone, rendered on `threads` threads.
inline FloatImage renderScene(const SceneDesc& desc, int threads = 2) {
  return render(desc, renderOptions(threads)).image;
}

}  // namespace specula::test
