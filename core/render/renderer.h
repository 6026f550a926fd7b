#pragma once
// Renders a prepared scene: tiles in parallel on `threads` threads, in passes of growing sample
// counts (so a preview or a time-limited render covers the whole image), with progress
// callbacks, cancellation (stops within one tile's work) and the scene's time limit.
#include <atomic>
#include <chrono>
#include <mutex>
#include <vector>
#include <cstdint>
#include <functional>
#include <optional>

#include "core/render/film.h"
#include "core/scene/prepared_scene.h"

namespace specula {

struct RenderProgress {
  int64_t tilesDone = 0, tilesTotal = 0;        // tile passes
  int64_t samplesDone = 0, samplesPlanned = 0;  // pixel samples
  uint64_t rays = 0;
  double elapsedS = 0;
};

enum class RenderStatus { Completed, TimeLimit, Canceled };

struct RenderStats {
  RenderStatus status = RenderStatus::Completed;
  double seconds = 0;
  uint64_t rays = 0;
  int64_t samples = 0;
};

struct RenderOptions {
  int threads = 0;  // 0: one per hardware thread
  int tileSize = 16;
  std::function<void(const RenderProgress&)> onProgress;  // called from render threads, serialised
  const std::atomic<bool>* cancel = nullptr;
};

class Renderer {
 public:
  Renderer(const PreparedScene& scene, RenderOptions options);
  RenderStats run();  // blocking; call once
  const Film& film() const { return film_; }  // safe to read (image()) while run() is going

 private:
  struct Pass { uint32_t first, count; };
  void renderTile(const TileRect& tile, const Pass& pass, std::vector<Color>& sums, std::vector<float>& lumSq,
                  uint64_t& rays) const;
  bool shouldStop(bool firstPass) const;
  void report(int64_t samples, uint64_t rays);
  double elapsed() const;

  const PreparedScene& scene_;
  RenderOptions options_;
  Film film_;
  std::vector<TileRect> tiles_;
  std::vector<Pass> passes_;
  std::atomic<int64_t> tilesDone_{0}, samplesDone_{0};
  std::atomic<uint64_t> rays_{0};
  std::atomic<bool> stopped_{false};
  std::mutex progressMutex_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace specula
