// The renderer's controls the server relies on: monotone progress that ends at the plan,
// cancellation within a tile, and the scene's soft time limit (the image stays whole).
#include <gtest/gtest.h>

#include <atomic>

#include "core/render/renderer.h"
#include "support/scene_builders.h"

namespace specula {
namespace {

SceneDesc busyScene(int spp) {
  SceneDesc s = test::baseScene(64, 64);
  s.render.spp = spp;
  s.render.lightSamples = 4;
  test::addPlane(s, {0, 0, 0}, {0, 1, 0}, test::addMaterial(s, test::diffuse(0.5f)));
  s.lights.push_back(test::areaLight({-1, 2, -1}, {2, 0, 0}, {0, 0, 2}, Color(2.0f)));
  return s;
}

TEST(RendererControlTest, ProgressIsMonotoneAndEndsAtThePlan) {
  const PreparedScene scene(busyScene(6));
  RenderOptions opt;
  opt.threads = 2;
  int64_t lastSamples = -1, lastTiles = -1, calls = 0;
  RenderProgress final;
  opt.onProgress = [&](const RenderProgress& p) {
    EXPECT_GE(p.samplesDone, lastSamples);
    EXPECT_GE(p.tilesDone, lastTiles);
    lastSamples = p.samplesDone;
    lastTiles = p.tilesDone;
    final = p;
    ++calls;
  };
  Renderer r(scene, opt);
  const RenderStats stats = r.run();
  EXPECT_EQ(stats.status, RenderStatus::Completed);
  EXPECT_EQ(final.samplesDone, 64 * 64 * 6);
  EXPECT_EQ(final.samplesPlanned, 64 * 64 * 6);
  EXPECT_EQ(final.tilesDone, final.tilesTotal);
  EXPECT_EQ(calls, final.tilesTotal);
  EXPECT_EQ(stats.samples, 64 * 64 * 6);
  EXPECT_EQ(r.film().samples(13, 50), 6u);
}

TEST(RendererControlTest, CancelStopsWithinATile) {
  const PreparedScene scene(busyScene(4096));
  std::atomic<bool> cancel{false};
  RenderOptions opt;
  opt.threads = 2;
  opt.cancel = &cancel;
  int64_t tilesAtCancel = -1;
  opt.onProgress = [&](const RenderProgress& p) {
    if (p.tilesDone == 3) {
      tilesAtCancel = p.tilesDone;
      cancel = true;
    }
  };
  Renderer r(scene, opt);
  const RenderStats stats = r.run();
  EXPECT_EQ(stats.status, RenderStatus::Canceled);
  EXPECT_EQ(tilesAtCancel, 3);
  // At most one more tile per thread finishes after the flag is raised.
  EXPECT_LE(stats.samples, int64_t(5) * 16 * 16);
}

TEST(RendererControlTest, TimeLimitReturnsAWholeImage) {
  SceneDesc desc = busyScene(1 << 16);
  desc.render.timeLimitS = 0.2;
  const PreparedScene scene(desc);
  RenderOptions opt;
  opt.threads = 2;
  Renderer r(scene, opt);
  const RenderStats stats = r.run();
  EXPECT_EQ(stats.status, RenderStatus::TimeLimit);
  EXPECT_LT(stats.seconds, 5.0);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) ASSERT_GE(r.film().samples(x, y), 1u) << x << "," << y;
  EXPECT_LT(stats.samples, int64_t(64) * 64 * (1 << 16));
}

}  // namespace
}  // namespace specula
