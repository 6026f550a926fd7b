// Nothing is allocated per sample: a render's heap allocations (counted by replacing operator
// new for this test program) are the same at 4x the pixels, with the same passes and threads,
// for every bundled scene (area lights, glass, textures, normal maps, meshes, mirrors).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <new>

#include "api/scene_loader.h"
#include "core/render/renderer.h"

namespace {
std::atomic<bool> gCounting{false};
std::atomic<long> gAllocations{0};
}  // namespace

void* operator new(std::size_t n) {
  if (gCounting.load(std::memory_order_relaxed)) gAllocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace specula {
namespace {

long allocationsDuringRender(SceneDesc desc, int width, int height) {
  desc.image.width = width;
  desc.image.height = height;
  desc.render.spp = 4;  // passes of 1, 1 and 2 samples
  desc.render.timeLimitS.reset();
  const PreparedScene scene(desc);
  RenderOptions opt;
  opt.threads = 2;
  Renderer r(scene, opt);
  gAllocations = 0;
  gCounting = true;
  r.run();
  gCounting = false;
  return gAllocations.load();
}

TEST(RenderAllocationTest, AllocationsDoNotGrowWithPixelsOrSamples) {
  namespace fs = std::filesystem;
  const fs::path root = SPECULA_SOURCE_DIR;
  int scenes = 0;
  for (const auto& e : fs::directory_iterator(root / "scenes")) {
    if (e.path().extension() != ".json") continue;
    const SceneDesc desc = api::loadSceneFile(e.path(), root / "scenes");
    SCOPED_TRACE(e.path().filename().string());
    // 48x32 is 6 tiles, 96x64 is 24: any allocation per tile, pixel, sample or ray shows.
    const long small = allocationsDuringRender(desc, 48, 32);
    const long large = allocationsDuringRender(desc, 96, 64);
    EXPECT_EQ(small, large);
    EXPECT_LT(small, 64) << "expected only per-thread, per-pass allocations (threads, tile buffers)";
    ++scenes;
  }
  EXPECT_GE(scenes, 5);
}

}  // namespace
}  // namespace specula
