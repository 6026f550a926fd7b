// Render threads run with denormals flushed to zero (FTZ and DAZ, as Embree recommends), the
// calling thread gets its own floating-point mode back afterwards.
#include <gtest/gtest.h>
#include <pmmintrin.h>
#include <xmmintrin.h>

#include <atomic>
#include <mutex>
#include <set>
#include <thread>

#include "core/render/renderer.h"
#include "support/scene_builders.h"

namespace specula {
namespace {

constexpr unsigned kFtzDaz = _MM_FLUSH_ZERO_ON | _MM_DENORMALS_ZERO_ON;
// MXCSR's low six bits are sticky status flags (inexact, denormal operand, ...) that any arithmetic
// the caller does after the render may raise: what must come back is the mode, every other bit.
constexpr unsigned kStatusFlags = 0x3Fu;

SceneDesc smallScene() {
  SceneDesc s = test::baseScene(64, 48);
  s.render.spp = 2;
  test::addPlane(s, {0, 0, 0}, {0, 1, 0}, test::addMaterial(s, test::diffuse(0.5f)));
  s.lights.push_back(PointLightDesc{{0, 3, 0}, Color(10.0f)});
  return s;
}

TEST(RenderThreadsTest, FlushToZeroOnRenderThreadsAndRestoredForTheCaller) {
  const unsigned before = _mm_getcsr();
  ASSERT_EQ(before & kFtzDaz, 0u) << "the test expects the default floating-point mode";
  const PreparedScene scene(smallScene());
  std::atomic<int> calls{0}, withFtz{0};
  std::mutex m;
  std::set<std::thread::id> threads;
  RenderOptions opt;
  opt.threads = 2;
  opt.tileSize = 8;
  opt.onProgress = [&](const RenderProgress&) {  // runs on the render thread that finished a tile
    ++calls;
    if ((_mm_getcsr() & kFtzDaz) == kFtzDaz) ++withFtz;
    std::lock_guard<std::mutex> lock(m);
    threads.insert(std::this_thread::get_id());
  };
  Renderer r(scene, opt);
  r.run();
  EXPECT_GT(calls.load(), 0);
  EXPECT_EQ(withFtz.load(), calls.load());
  EXPECT_EQ(_mm_getcsr() & ~kStatusFlags, before & ~kStatusFlags) << "the caller's floating-point mode must be restored";
  // Usually both threads took tiles; on a loaded machine one may have taken them all, so only the
  // upper bound is certain (the speed-up is measured by tests/bench/scaling_bench instead).
  EXPECT_GE(threads.size(), 1u);
  EXPECT_LE(threads.size(), 2u);
}

}  // namespace
}  // namespace specula
