// The image is a pure function of scene and seed: identical bits on 1 and N threads and for any
// tile size; a different seed gives a different (noisy) image.
#include <gtest/gtest.h>

#include "core/render/renderer.h"
#include "support/scene_builders.h"

namespace specula {
namespace {

SceneDesc noisyScene() {
  SceneDesc s = test::baseScene(37, 29);  // sizes that do not divide into tiles
  s.camera.position = {0, 2, 5};
  s.camera.lookAt = {0, 0.5f, 0};
  s.camera.up = {0, 1, 0};
  s.render.spp = 5;
  s.render.lightSamples = 3;
  s.render.sampler = SamplerType::Stratified;
  test::addPlane(s, {0, 0, 0}, {0, 1, 0}, test::addMaterial(s, test::diffuse(0.7f)));
  Material glass;
  glass.transmit = 0.7f;
  glass.reflect = 0.1f;
  glass.fresnel = true;
  test::addSphere(s, {-0.6f, 0.5f, 0}, 0.5f, test::addMaterial(s, glass));
  test::addSphere(s, {0.7f, 0.5f, 0}, 0.5f, test::addMaterial(s, test::diffuse(0.4f)));
  AreaLightDesc a;
  a.corner = {-1, 3, -1};
  a.edgeU = {2, 0, 0};
  a.edgeV = {0, 0, 2};
  a.radiance = Color(5.0f);
  s.lights.push_back(a);
  return s;
}

std::vector<float> render(const SceneDesc& desc, int threads, int tileSize) {
  const PreparedScene scene(desc);
  RenderOptions opt;
  opt.threads = threads;
  opt.tileSize = tileSize;
  Renderer r(scene, opt);
  r.run();
  return r.film().image().rgb;
}

TEST(DeterminismTest, SameImageOnAnyThreadCountAndTileSize) {
  for (SamplerType type : {SamplerType::Random, SamplerType::Stratified, SamplerType::Sobol}) {
    SceneDesc s = noisyScene();
    s.render.sampler = type;
    const auto one = render(s, 1, 16);
    EXPECT_EQ(one, render(s, 2, 16));
    EXPECT_EQ(one, render(s, 4, 7));
    EXPECT_EQ(one, render(s, 3, 64));
  }
}

TEST(DeterminismTest, SeedChangesTheNoise) {
  SceneDesc s = noisyScene();
  const auto a = render(s, 2, 16);
  s.render.seed = 8;
  EXPECT_NE(a, render(s, 2, 16));
}

}  // namespace
}  // namespace specula
