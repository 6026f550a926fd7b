// The image is a pure function of scene and seed: identical bits on 1 and N threads and for any
// tile size; a different seed gives a different (noisy) image.
#include <gtest/gtest.h>

#include "support/scene_builders.h"

namespace specula {
namespace {

SceneDesc noisyScene() { return test::noisyScene(37, 29); }  // sizes that do not divide into tiles

std::vector<float> render(const SceneDesc& desc, int threads, int tileSize) {
  return test::render(desc, test::renderOptions(threads, tileSize)).image.rgb;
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
