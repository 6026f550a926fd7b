#pragma once
// Renders a prepared scene: tiles in parallel on `threads` threads, in passes of growing sample
// counts (so a preview or a time-limited render covers the whole image), with progress
// callbacks, cancellation (stops within one tile's work) and the scene's time limit. With
// render.target_error, pixels whose estimated relative error is below the target stop sampling
// after each pass (adaptive sampling); spp is then the most a pixel may take.
#include <atomic>
#include <chrono>
#include <mutex>
#include <vector>
#include <cstdint>
#include <functional>
#include <optional>

#include "core/render/error_estimate.h"
#include "core/render/film.h"
#include "core/render/sampler.h"
#include "core/scene/prepared_scene.h"

namespace specula {

class Integrator;

struct RenderProgress {
  int64_t tilesDone = 0, tilesTotal = 0;        // tile passes
  int64_t samplesDone = 0, samplesPlanned = 0;  // pixel samples; planned: the most the render takes
  // The samples the render is expected to take in all: samplesPlanned, but for an adaptive render
  // (render.target_error) the forecast of when its pixels converge (forecastRemainingSamples),
  // updated after each pass; samplesPlanned until there is one.
  int64_t samplesExpected = 0;
  // Whether samplesExpected means anything yet: always for a fixed sample count; for an adaptive
  // render from its first forecast on (after the second pass).
  bool expectedKnown = false;
  uint64_t rays = 0;
  double elapsedS = 0;
  double estimatedRelError = -1;  // relative RMSE estimate so far; -1: unknown (see Renderer::honestEstimate)
};

enum class RenderStatus { Completed, TimeLimit, Canceled };

struct RenderStats {
  RenderStatus status = RenderStatus::Completed;
  double seconds = 0;
  uint64_t rays = 0;
  int64_t samples = 0;
  double estimatedRelError = -1;  // see error_estimate.h
};

struct RenderOptions {
  int threads = 0;  // 0: one per hardware thread
  int tileSize = 16;
  // Camera rays of 8 neighbouring pixels traced as one coherent packet (rtcIntersect8) instead of
  // one by one; faster in every case measured (docs/performance.md, "Against bare Embree").
  bool cameraPackets = true;
  std::function<void(const RenderProgress&)> onProgress;  // called from render threads, serialised
  const std::atomic<bool>* cancel = nullptr;
  // Render only this tile-aligned rectangle of the frame (Film::isTileAligned; piece_plan.h): its
  // pixels get exactly the samples a render of the whole frame gives them, the rest of the film
  // stays empty, and progress counts the region's samples. Not with render.target_error (whose
  // stopping rule reads the whole image): the constructor throws std::invalid_argument.
  std::optional<TileRect> region;
};

// The passes a render of `spp` samples per pixel takes (sizes 1, 1, 2, 4, ... up to 16 each).
int renderPassCount(int spp);

class Renderer {
 public:
  Renderer(const PreparedScene& scene, RenderOptions options);
  RenderStats run();  // blocking; call once
  const Film& film() const { return film_; }  // safe to read (image()) while run() is going

 private:
  struct Pass { uint32_t first, count; };
  struct TileBuffers {
    std::vector<Color> sums;
    std::vector<float> lumOdd;
    std::vector<uint32_t> samples;
    std::vector<RatioSums> ratio;  // for the ratio estimator, else empty
  };
  // One pixel's samples of a pass: their sum and the luminance of the odd ones (film.h), and the
  // ratio estimator's sums.
  struct PixelSums {
    Color sum{0.0f};
    float odd = 0.0f;
    RatioSums ratio;
    void add(Color c, uint32_t sample);
    void add(Color c, const RatioTerms& terms, uint32_t sample);
  };
  bool ratio() const { return scene_.settings().directEstimator == DirectEstimator::Ratio; }
  template <class Radiance>
  void addSample(PixelSums& px, uint32_t sample, Radiance&& radiance) const;
  // The pixel's sums of a pass into the tile's buffers.
  void store(const PixelSums& px, size_t i, uint32_t count, TileBuffers& buf) const;
  // What both tile paths share per sample: the sampler of (pixel, sample) and its camera ray.
  PixelSampler pixelSampler(uint32_t pixel, uint32_t sample) const;
  Ray cameraRay(int x, int y, const PixelSampler& sampler) const;
  // integrator: the render thread's own (Integrator::radiancePacket keeps its lanes in it).
  void renderTile(const TileRect& tile, const Pass& pass, Integrator& integrator, TileBuffers& buffers,
                  uint64_t& rays) const;
  void renderTilePackets(const TileRect& tile, const Pass& pass, Integrator& integrator, TileBuffers& buffers,
                         uint64_t& rays) const;
  bool tileActive(const TileRect& tile) const;
  // After a pass: the error estimate and, when adaptive, which pixels go on. False: all converged.
  bool afterPass(size_t pass, uint32_t samplesSoFar);
  // Whether the error estimate is taken after `pass`: for a progress listener, an adaptive
  // render, or the last pass; the tiles then keep their error sums during that pass.
  bool estimateAfter(size_t pass) const;
  double currentEstimate() const;  // from tileErrors_; -1 while unknown
  // The error estimate is honest for independent samples: the random sampler, or two independent
  // replicates of a stratified one, which adaptive renders use (see error_estimate.h).
  bool honestEstimate() const {
    return scene_.settings().targetError.has_value() || scene_.settings().sampler == SamplerType::Random;
  }
  // Adaptive: the samples the active pixels are expected to take still (error_estimate.h).
  int64_t forecastRemaining(const FilmMoments& m, WindowErrors& errors) const;
  bool shouldStop(bool firstPass) const;
  void report(int64_t samples, uint64_t rays);
  double elapsed() const;

  const PreparedScene& scene_;
  RenderOptions options_;
  Film film_;
  std::vector<TileRect> tiles_;  // the tiles of the film's grid this render samples (all, or the region's)
  // Stratified patterns per pixel: 2 independent ones when the error estimate must be honest.
  uint32_t replicates_ = 1;
  std::vector<Pass> passes_;
  std::atomic<int64_t> tilesDone_{0}, samplesDone_{0};
  std::atomic<uint64_t> rays_{0};
  std::atomic<bool> stopped_{false};
  std::vector<uint8_t> active_;  // per pixel; changed only between passes
  FilmMoments moments_;          // adaptive: the film's moments as of the last pass (updateMoments)
  std::vector<ErrorSums> tileErrors_;  // per tile, as of its last pass (when honestEstimate())
  std::atomic<int64_t> samplesPlanned_{0};
  std::atomic<int64_t> samplesExpected_{0};
  std::atomic<bool> expectedKnown_{false};
  std::atomic<double> estimatedRelError_{-1};
  std::mutex progressMutex_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace specula
