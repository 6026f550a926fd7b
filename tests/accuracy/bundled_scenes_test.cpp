// Every bundled scene loads and renders (at reduced size) with no NaN or Inf pixel and shows
// something: not a constant image.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "api/scene_loader.h"
#include "support/scene_builders.h"

namespace specula {
namespace {

std::vector<std::filesystem::path> bundledScenes() {
  std::vector<std::filesystem::path> out;
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(SPECULA_SOURCE_DIR) / "scenes"))
    if (e.path().extension() == ".json") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

TEST(BundledScenesTest, EveryBundledSceneRendersFinitePixels) {
  const auto scenes = bundledScenes();
  ASSERT_GE(scenes.size(), 6u);
  for (const auto& file : scenes) {
    SCOPED_TRACE(file.filename().string());
    SceneDesc desc = api::loadSceneFile(file, std::nullopt);
    // Reduced size and samples keep the test fast; the features exercised are the same.
    const float scale = 96.0f / float(desc.image.width);
    desc.image.width = 96;
    desc.image.height = std::max(1, int(float(desc.image.height) * scale));
    desc.render.spp = std::min(desc.render.spp, 2);
    const test::RenderResult out = test::render(desc);
    EXPECT_EQ(out.stats.status, RenderStatus::Completed);
    EXPECT_GT(out.stats.rays, uint64_t(desc.image.width) * desc.image.height);
    float lo = 1e30f, hi = -1e30f;
    for (float v : out.image.rgb) {
      ASSERT_TRUE(std::isfinite(v));
      ASSERT_GE(v, 0.0f);
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    EXPECT_GT(hi - lo, 0.05f);
  }
}

}  // namespace
}  // namespace specula
