// A frame split into K tile-aligned regions, each rendered on its own (as the cluster's pieces
// are, on other machines), then merged into one film, gives the image of the whole render bit for
// bit: the film's float sums, the PNG bytes and the EXR bytes. For K = 1, 2, 7, 64, 1 to 3
// threads, every sampler, image sizes that do not divide into tiles, and two bundled scenes.
#include <gtest/gtest.h>

#include <filesystem>
#include <vector>

#include "api/scene_loader.h"
#include "core/image/image_io.h"
#include "core/render/film_region.h"
#include "core/render/piece_plan.h"
#include "core/render/renderer.h"
#include "support/scene_builders.h"

namespace specula {
namespace {

constexpr int kTile = 16;

SceneDesc noisyScene(int w, int h, SamplerType sampler) {
  SceneDesc s = test::noisyScene(w, h);
  s.render.spp = 6;  // passes of 1, 1, 2, 2
  s.render.lightSamples = 2;
  s.render.sampler = sampler;
  return s;
}

// K regions: a grid of gx x gy blocks of tiles (gx * gy = K), tile columns and rows shared out
// as evenly as the grid allows.
std::vector<TileRect> gridRegions(int w, int h, int k) {
  const int tilesX = (w + kTile - 1) / kTile, tilesY = (h + kTile - 1) / kTile;
  int gx = std::min(k, tilesX), gy = 1;
  while (gx * gy != k) {  // the widest grid that fits and multiplies to k
    --gx;
    gy = k / gx;
    if (gx * gy != k || gy > tilesY) gy = 1;
  }
  const auto cut = [](int tiles, int parts, int i, int limit) { return std::min(limit, (tiles * i / parts) * kTile); };
  std::vector<TileRect> out;
  for (int j = 0; j < gy; ++j)
    for (int i = 0; i < gx; ++i)
      out.push_back({cut(tilesX, gx, i, w), cut(tilesY, gy, j, h), cut(tilesX, gx, i + 1, w), cut(tilesY, gy, j + 1, h)});
  return out;
}

struct Rendered {
  std::vector<float> rgb;
  std::vector<unsigned char> png, exr;
};

Rendered encodeBoth(const FloatImage& img, const ImageSettings& is) {
  return {img.rgb, encodeImage(img, ImageFormat::Png, is.exposure, is.tonemap),
          encodeImage(img, ImageFormat::Exr, is.exposure, is.tonemap)};
}

Rendered wholeRender(const SceneDesc& desc, int threads) {
  return encodeBoth(test::render(desc, test::renderOptions(threads, kTile)).image, desc.image);
}

// Each region rendered by its own Renderer, its film data passed through the byte form, stored
// into one film in the given order.
Rendered mergedRender(const SceneDesc& desc, const std::vector<TileRect>& regions, int threads) {
  const PreparedScene scene(desc);
  Film merged(desc.image.width, desc.image.height, kTile);
  int64_t samples = 0;
  for (const TileRect& region : regions) {
    RenderOptions opt;
    opt.threads = threads;
    opt.tileSize = kTile;
    opt.region = region;
    Renderer r(scene, opt);
    samples += r.run().samples;
    const std::vector<unsigned char> bytes = encodeFilmRegion(extractRegion(r.film(), region));
    storeRegion(merged, decodeFilmRegion(bytes.data(), bytes.size()));
  }
  EXPECT_EQ(samples, int64_t(desc.image.width) * desc.image.height * desc.render.spp);
  return encodeBoth(merged.image(), desc.image);
}

void expectSame(const Rendered& whole, const Rendered& merged, const std::string& what) {
  EXPECT_TRUE(whole.rgb == merged.rgb) << what << ": film differs";
  EXPECT_TRUE(whole.png == merged.png) << what << ": PNG bytes differ";
  EXPECT_TRUE(whole.exr == merged.exr) << what << ": EXR bytes differ";
}

TEST(PieceMergeTest, KRegionsMergeToTheWholeRenderBitForBit) {
  const int w = 150, h = 120;  // 10 x 8 tiles, the last column 6 pixels wide
  for (SamplerType sampler : {SamplerType::Random, SamplerType::Stratified, SamplerType::Sobol}) {
    const SceneDesc s = noisyScene(w, h, sampler);
    const Rendered whole = wholeRender(s, 2);
    for (int k : {1, 2, 7, 64}) {
      const std::vector<TileRect> regions = gridRegions(w, h, k);
      ASSERT_EQ(regions.size(), size_t(k));
      for (int threads = 1; threads <= 3; ++threads)
        expectSame(whole, mergedRender(s, regions, threads),
                   "sampler " + std::to_string(int(sampler)) + ", K = " + std::to_string(k) + ", " +
                       std::to_string(threads) + " threads");
    }
  }
}

TEST(PieceMergeTest, RatioEstimatorFilmsMergeBitForBit) {
  // Its pixels' values come from per-pixel sums the regions carry (film_region.h, format 2); the
  // merged film is made without them, as the cluster's is.
  SceneDesc s = noisyScene(150, 120, SamplerType::Sobol);
  s.render.directEstimator = DirectEstimator::Ratio;
  const Rendered whole = wholeRender(s, 2);
  expectSame(whole, mergedRender(s, gridRegions(150, 120, 7), 2), "ratio, K = 7");
  s.render.directEstimator = DirectEstimator::Sampled;
  EXPECT_FALSE(whole.rgb == wholeRender(s, 2).rgb);  // the estimator did something
}

TEST(PieceMergeTest, MergeOrderDoesNotMatter) {
  const SceneDesc s = noisyScene(70, 45, SamplerType::Sobol);
  std::vector<TileRect> regions = gridRegions(70, 45, 4);
  const Rendered forward = mergedRender(s, regions, 2);
  std::reverse(regions.begin(), regions.end());
  expectSame(forward, mergedRender(s, regions, 1), "reversed");
}

TEST(PieceMergeTest, BundledScenesMergeToTheWholeRender) {
  for (const char* name : {"soft_shadows.json", "normal_maps.json"}) {
    SceneDesc s = api::loadSceneFile(std::filesystem::path(SPECULA_SOURCE_DIR) / "scenes" / name);
    s.render.spp = 4;  // the bundled 640 x 4xx frames, at a test's budget
    const Rendered whole = wholeRender(s, 2);
    const std::vector<TileRect> pieces = planPieces(s.image.width, s.image.height, kTile, 65536);
    ASSERT_GT(pieces.size(), 3u) << name;
    expectSame(whole, mergedRender(s, pieces, 2), name);
  }
}

TEST(PieceMergeTest, ARegionRenderSamplesOnlyItsPixels) {
  const SceneDesc s = noisyScene(64, 48, SamplerType::Stratified);
  const PreparedScene scene(s);
  RenderOptions opt;
  opt.threads = 2;
  opt.region = TileRect{16, 16, 48, 48};
  Renderer r(scene, opt);
  const RenderStats stats = r.run();
  EXPECT_EQ(stats.samples, 32 * 32 * s.render.spp);
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x) {
      const bool inside = x >= 16 && x < 48 && y >= 16;
      ASSERT_EQ(r.film().samples(x, y), inside ? uint32_t(s.render.spp) : 0u) << x << ", " << y;
    }
}

TEST(PieceMergeTest, RegionsOffTheGridOrAdaptiveAreRefused) {
  SceneDesc s = noisyScene(64, 48, SamplerType::Stratified);
  const PreparedScene scene(s);
  for (TileRect bad : {TileRect{8, 0, 32, 16}, TileRect{0, 0, 30, 16}, TileRect{0, 0, 64, 64}, TileRect{16, 16, 16, 32}}) {
    RenderOptions opt;
    opt.region = bad;
    EXPECT_THROW(Renderer(scene, opt), std::invalid_argument) << bad.x0 << " " << bad.y0 << " " << bad.x1 << " " << bad.y1;
  }
  RenderOptions edge;
  edge.region = TileRect{48, 32, 64, 48};  // the image's corner tile
  EXPECT_NO_THROW(Renderer(scene, edge));
  s.render.targetError = 0.05;
  const PreparedScene adaptive(s);
  RenderOptions opt;
  opt.region = TileRect{0, 0, 16, 16};
  EXPECT_THROW(Renderer(adaptive, opt), std::invalid_argument);
}

}  // namespace
}  // namespace specula
