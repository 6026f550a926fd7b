#include "core/render/renderer.h"

#include <pmmintrin.h>
#include <xmmintrin.h>

#include <algorithm>
#include <exception>
#include <thread>

#include "core/render/sampler.h"
#include "core/shading/integrator.h"

namespace specula {
namespace {

// Pass sizes 1, 1, 2, 4, ... capped at 16 samples: early passes give a full-image preview fast.
std::vector<uint32_t> passSizes(uint32_t spp) {
  std::vector<uint32_t> sizes;
  uint32_t done = 0, next = 1;
  while (done < spp) {
    const uint32_t n = std::min(next, spp - done);
    sizes.push_back(n);
    done += n;
    if (sizes.size() > 1) next = std::min(next * 2, 16u);
  }
  return sizes;
}

void enableFlushToZero() {
  _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
  _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
}

}  // namespace

Renderer::Renderer(const PreparedScene& scene, RenderOptions options)
    : scene_(scene), options_(std::move(options)), film_(scene.image().width, scene.image().height) {
  const int w = film_.width(), h = film_.height(), ts = std::max(1, options_.tileSize);
  for (int y = 0; y < h; y += ts)
    for (int x = 0; x < w; x += ts) tiles_.push_back({x, y, std::min(x + ts, w), std::min(y + ts, h)});
  uint32_t first = 0;
  for (uint32_t n : passSizes(uint32_t(scene.settings().spp))) {
    passes_.push_back({first, n});
    first += n;
  }
  if (options_.threads <= 0) options_.threads = int(std::max(1u, std::thread::hardware_concurrency()));
}

double Renderer::elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

bool Renderer::shouldStop(bool firstPass) const {
  if (options_.cancel && options_.cancel->load(std::memory_order_relaxed)) return true;
  // The scene's time limit is soft: the first pass always completes, so the image is whole.
  const auto& limit = scene_.settings().timeLimitS;
  return !firstPass && limit && elapsed() >= *limit;
}

void Renderer::renderTile(const TileRect& tile, const Pass& pass, std::vector<Color>& sums,
                          std::vector<float>& lumSq, uint64_t& rays) const {
  const Integrator integrator(scene_);
  const RenderSettings& rs = scene_.settings();
  const Camera& camera = scene_.camera();
  TraceStats stats;
  const int w = tile.x1 - tile.x0;
  for (int y = tile.y0; y < tile.y1; ++y) {
    for (int x = tile.x0; x < tile.x1; ++x) {
      const uint32_t pixel = uint32_t(y) * uint32_t(film_.width()) + uint32_t(x);
      Color sum(0.0f);
      float sq = 0.0f;
      for (uint32_t s = pass.first; s < pass.first + pass.count; ++s) {
        const PixelSampler sampler(rs.sampler, rs.seed, pixel, s, uint32_t(rs.spp));
        // One sample per pixel is the pixel centre (no anti-aliasing, as the seed's figure 3a).
        const Vec2 j = rs.spp == 1 ? Vec2(0.5f, 0.5f) : sampler.pixel2D();
        const Color c = integrator.radiance(camera.generate(float(x) + j.x, float(y) + j.y), sampler, stats);
        sum += c;
        const float l = luminance(c);
        sq += l * l;
      }
      const size_t i = size_t(y - tile.y0) * w + (x - tile.x0);
      sums[i] = sum;
      lumSq[i] = sq;
    }
  }
  rays = stats.rays;
}

void Renderer::report(int64_t samples, uint64_t rays) {
  const int64_t tiles = tilesDone_.fetch_add(1) + 1;
  const int64_t done = samplesDone_.fetch_add(samples) + samples;
  const uint64_t totalRays = rays_.fetch_add(rays) + rays;
  if (!options_.onProgress) return;
  RenderProgress p;
  p.tilesDone = tiles;
  p.tilesTotal = int64_t(tiles_.size() * passes_.size());
  p.samplesDone = done;
  p.samplesPlanned = int64_t(film_.width()) * film_.height() * scene_.settings().spp;
  p.rays = totalRays;
  p.elapsedS = elapsed();
  std::lock_guard<std::mutex> lock(progressMutex_);
  options_.onProgress(p);
}

RenderStats Renderer::run() {
  start_ = std::chrono::steady_clock::now();
  RenderStats stats;
  for (size_t pi = 0; pi < passes_.size() && !stopped_; ++pi) {
    const Pass pass = passes_[pi];
    std::atomic<size_t> next{0};
    std::exception_ptr failure;
    std::mutex failureMutex;
    auto work = [&] {
      enableFlushToZero();
      const size_t maxArea = size_t(options_.tileSize) * options_.tileSize;
      std::vector<Color> sums(maxArea);
      std::vector<float> lumSq(maxArea);
      while (!stopped_.load(std::memory_order_relaxed)) {
        const size_t t = next.fetch_add(1);
        if (t >= tiles_.size()) break;
        if (shouldStop(pi == 0)) {
          stopped_ = true;
          break;
        }
        uint64_t rays = 0;
        renderTile(tiles_[t], pass, sums, lumSq, rays);
        film_.addTile(tiles_[t], sums.data(), lumSq.data(), pass.count);
        report(int64_t(tiles_[t].area()) * pass.count, rays);
      }
    };
    auto worker = [&] {
      try {
        work();
      } catch (...) {  // surface a render-thread failure to the caller instead of terminating
        std::lock_guard<std::mutex> lock(failureMutex);
        if (!failure) failure = std::current_exception();
        stopped_ = true;
      }
    };
    std::vector<std::thread> threads;
    for (int i = 1; i < options_.threads; ++i) threads.emplace_back(worker);
    worker();
    for (auto& th : threads) th.join();
    if (failure) std::rethrow_exception(failure);
  }
  stats.seconds = elapsed();
  stats.rays = rays_.load();
  stats.samples = samplesDone_.load();
  if (options_.cancel && options_.cancel->load()) stats.status = RenderStatus::Canceled;
  else if (stopped_) stats.status = RenderStatus::TimeLimit;
  return stats;
}

}  // namespace specula
