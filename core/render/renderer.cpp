#include "core/render/renderer.h"

#include <pmmintrin.h>
#include <xmmintrin.h>

#include <algorithm>
#include <exception>
#include <stdexcept>
#include <thread>

#include "core/render/error_estimate.h"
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

// One sample's radiance, clamped to [-kMaxSampleRadiance, kMaxSampleRadiance] per channel. Float
// overflows I cos / d^2 for a point light closer than ~1e-19 to the surface it lights (a physical
// singularity, tests/robustness/finite_pixels_test); 1e30 is also the loader's cap on every
// colour, and 2^16 samples of it still sum finitely in the film. Samples are negative only under
// the control variate (direct_estimator, where a sample takes away more unshadowed light than the
// closed form adds); they are kept, so that the pixel's mean stays unbiased. NaN is not equal to
// itself and becomes 0 (no known source left: a last line of defence).
constexpr float kMaxSampleRadiance = 1e30f;
inline float finiteChannel(float v) { return v == v ? std::clamp(v, -kMaxSampleRadiance, kMaxSampleRadiance) : 0.0f; }
// Channel by channel through named members: writing c[i] in a loop kept the colour on the stack and
// read it back with an 8-byte load spanning two 4-byte stores, which waits for them (3% of a render).
Color finiteSample(Color c) { return Color(finiteChannel(c.x), finiteChannel(c.y), finiteChannel(c.z)); }

// Denormals flushed to zero on render threads, as Embree recommends. The calling thread renders
// too: it gets its own floating-point mode back when the render ends.
class FlushToZero {
 public:
  FlushToZero() : saved_(_mm_getcsr()) {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
  }
  ~FlushToZero() { _mm_setcsr(saved_); }
  FlushToZero(const FlushToZero&) = delete;
  FlushToZero& operator=(const FlushToZero&) = delete;

 private:
  unsigned saved_;
};

}  // namespace

int renderPassCount(int spp) { return spp > 0 ? int(passSizes(uint32_t(spp)).size()) : 0; }

Renderer::Renderer(const PreparedScene& scene, RenderOptions options)
    : scene_(scene),
      options_(std::move(options)),
      film_(scene.image().width, scene.image().height, options_.tileSize,
            scene.settings().directEstimator == DirectEstimator::Ratio),
      tiles_(film_.tiles()) {
  const int w = film_.width(), h = film_.height();
  int64_t pixels = int64_t(w) * h;
  if (const auto& r = options_.region) {
    if (!film_.isTileAligned(*r))
      throw std::invalid_argument("Renderer: the region is not a union of whole tiles of the frame");
    if (scene.settings().targetError)
      throw std::invalid_argument("Renderer: an adaptive render (target_error) cannot render a region");
    const auto outside = [&](const TileRect& t) { return t.x0 < r->x0 || t.x0 >= r->x1 || t.y0 < r->y0 || t.y0 >= r->y1; };
    tiles_.erase(std::remove_if(tiles_.begin(), tiles_.end(), outside), tiles_.end());
    pixels = r->area();
  }
  replicates_ = honestEstimate() && scene.settings().sampler != SamplerType::Random ? 2 : 1;
  uint32_t first = 0;
  for (uint32_t n : passSizes(uint32_t(scene.settings().spp))) {
    passes_.push_back({first, n});
    first += n;
  }
  if (options_.threads <= 0) options_.threads = int(std::max(1u, std::thread::hardware_concurrency()));
  active_.assign(size_t(w) * h, 1);
  tileErrors_.assign(tiles_.size(), ErrorSums{0, 0, 0, false});  // nothing known before a tile is added
  samplesPlanned_ = pixels * scene.settings().spp;
  samplesExpected_ = samplesPlanned_.load();
  expectedKnown_ = !scene.settings().targetError;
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

[[gnu::always_inline]] inline void Renderer::PixelSums::add(Color c, uint32_t sample) {
  c = finiteSample(c);
  sum += c;
  if (sample & 1u) odd += luminance(c);
}

// The ratio estimator's terms are parts of the radiance c: clamped with it, they would no longer
// match it, so a sample that needed the clamp keeps its plain value (no terms).
[[gnu::always_inline]] inline void Renderer::PixelSums::add(Color c, const RatioTerms& terms, uint32_t sample) {
  const Color clamped = finiteSample(c);
  add(clamped, sample);
  if (clamped == c) ratio.add(terms, sample & 1u);
}

// One camera sample into the pixel's sums: radiance(terms) traces it, with somewhere for the ratio
// estimator's terms when that is on (else null). Both tile loops take their samples through here.
template <class Radiance>
[[gnu::always_inline]] inline void Renderer::addSample(PixelSums& px, uint32_t sample, Radiance&& radiance) const {
  if (!ratio()) {
    px.add(radiance(nullptr), sample);
    return;
  }
  RatioTerms terms;
  const Color c = radiance(&terms);
  px.add(c, terms, sample);
}

[[gnu::always_inline]] inline void Renderer::store(const PixelSums& px, size_t i, uint32_t count,
                                                   TileBuffers& buf) const {
  buf.sums[i] = px.sum;
  buf.lumOdd[i] = px.odd;
  buf.samples[i] = count;
  if (!buf.ratio.empty()) buf.ratio[i] = px.ratio;
}

// Inlined into both tile loops: as calls, the ray came back through memory and stalled the
// caller on a store-forwarding miss (perf, tests/bench/embree_baseline).
[[gnu::always_inline]] inline PixelSampler Renderer::pixelSampler(uint32_t pixel, uint32_t sample) const {
  const RenderSettings& rs = scene_.settings();
  return PixelSampler(rs.sampler, rs.seed, pixel, sample, uint32_t(rs.spp), replicates_);
}

[[gnu::always_inline]] inline Ray Renderer::cameraRay(int x, int y, const PixelSampler& sampler) const {
  // One sample per pixel is the pixel centre: no anti-aliasing (scenes/two_mirrors.json, against
  // two_mirrors_aa.json).
  const Vec2 j = scene_.settings().spp == 1 ? Vec2(0.5f, 0.5f) : sampler.pixel2D();
  return scene_.camera().generate(float(x) + j.x, float(y) + j.y);
}

void Renderer::renderTile(const TileRect& tile, const Pass& pass, Integrator& integrator, TileBuffers& buf,
                          uint64_t& rays) const {
  TraceStats stats;
  const int w = tile.x1 - tile.x0;
  for (int y = tile.y0; y < tile.y1; ++y) {
    for (int x = tile.x0; x < tile.x1; ++x) {
      const uint32_t pixel = uint32_t(y) * uint32_t(film_.width()) + uint32_t(x);
      const size_t i = size_t(y - tile.y0) * w + (x - tile.x0);
      if (!active_[pixel]) {
        buf.samples[i] = 0;
        continue;
      }
      PixelSums px;
      for (uint32_t s = pass.first; s < pass.first + pass.count; ++s) {
        const PixelSampler sampler = pixelSampler(pixel, s);
        addSample(px, s, [&](RatioTerms* t) { return integrator.radiance(cameraRay(x, y, sampler), sampler, stats, t); });
      }
      store(px, i, pass.count, buf);
    }
  }
  rays = stats.rays;
}

void Renderer::renderTilePackets(const TileRect& tile, const Pass& pass, Integrator& integrator, TileBuffers& buf,
                                 uint64_t& rays) const {
  constexpr int kLanes = EmbreeScene::kPacketSize;
  TraceStats stats;
  const int w = tile.x1 - tile.x0;
  for (int y = tile.y0; y < tile.y1; ++y) {
    for (int x0 = tile.x0; x0 < tile.x1; x0 += kLanes) {
      // The active pixels of this row segment; one packet per sample index, so each pixel still
      // adds its samples in order (the sums match renderTile's bit for bit). The packet's first
      // hits trace their shadow rays as packets too (Integrator::radiancePacket).
      int xs[kLanes], lanes = 0;
      PixelSums px[kLanes];
      for (int x = x0; x < std::min(x0 + kLanes, tile.x1); ++x) {
        if (active_[size_t(y) * film_.width() + x]) xs[lanes++] = x;
        else buf.samples[size_t(y - tile.y0) * w + (x - tile.x0)] = 0;
      }
      if (lanes == 0) continue;
      // Declared once per segment: HitRecord's initialisers cost a 160-byte clear per packet.
      Ray camRays[kLanes];
      HitRecord recs[kLanes];
      bool hits[kLanes];
      PixelSampler samplers[kLanes];
      for (uint32_t s = pass.first; s < pass.first + pass.count; ++s) {
        for (int l = 0; l < lanes; ++l) {
          samplers[l] = pixelSampler(uint32_t(y) * uint32_t(film_.width()) + uint32_t(xs[l]), s);
          camRays[l] = cameraRay(xs[l], y, samplers[l]);
        }
        scene_.embree().intersectCameraPacket(camRays, lanes, recs, hits);
        const HitRecord* hitOf[kLanes];
        RatioTerms terms[kLanes];
        RatioTerms* termsOf[kLanes];
        for (int l = 0; l < lanes; ++l) {
          hitOf[l] = hits[l] ? &recs[l] : nullptr;
          termsOf[l] = ratio() ? &terms[l] : nullptr;
        }
        Color colours[kLanes];
        integrator.radiancePacket(camRays, hitOf, samplers, lanes, stats, termsOf, colours);
        for (int l = 0; l < lanes; ++l) addSample(px[l], s, [&](RatioTerms* t) {
          if (t) *t = terms[l];
          return colours[l];
        });
      }
      for (int l = 0; l < lanes; ++l) store(px[l], size_t(y - tile.y0) * w + (xs[l] - tile.x0), pass.count, buf);
    }
  }
  rays = stats.rays;
}

bool Renderer::tileActive(const TileRect& tile) const {
  for (int y = tile.y0; y < tile.y1; ++y)
    for (int x = tile.x0; x < tile.x1; ++x)
      if (active_[size_t(y) * film_.width() + x]) return true;
  return false;
}

double Renderer::currentEstimate() const {
  ErrorSums sums;
  for (const ErrorSums& t : tileErrors_) sums += t;
  return estimateImageError(sums).relativeRmse;
}

bool Renderer::estimateAfter(size_t pass) const {
  return honestEstimate() &&
         (options_.onProgress || scene_.settings().targetError || pass + 1 == passes_.size());
}

namespace {

// Adaptive sampling: how many samples every pixel takes before any is judged, and below how many a
// pixel must beat a proportionally tighter bar. Measured on tests/bench/scenes (docs/bench/README.md,
// "Adaptive sampling's floor"). With the direct light sampled: 8 (4 per replicate); 16 spent most
// of the time where nothing was left to learn, 2 and 4 judged on estimates too noisy to stop on.
// With the diffuse light in closed form (control variate, ratio) lit and umbra pixels have no
// light-sampling noise left and their first two samples (one per replicate) already show it: 2,
// with the bar at target x n / 8 until 8, so that an outer-penumbra pixel whose few samples all saw
// the light is not left on that alone.
constexpr uint32_t kAdaptiveFloor = 8;
constexpr uint32_t kAdaptiveFloorClosedForm = 2;
AdaptiveRule adaptiveRule(const RenderSettings& rs) {
  const uint32_t floor = rs.directEstimator == DirectEstimator::Sampled ? kAdaptiveFloor : kAdaptiveFloorClosedForm;
  return {*rs.targetError, std::min<uint32_t>(uint32_t(rs.spp), floor), kAdaptiveFloor};
}

}  // namespace

int64_t Renderer::forecastRemaining(const FilmMoments& m, WindowErrors& errors) const {
  const AdaptiveRule rule = adaptiveRule(scene_.settings());
  std::vector<uint32_t> judged;  // the pass ends at which pixels may stop
  for (const Pass& p : passes_)
    if (p.first + p.count >= rule.minSamples) judged.push_back(p.first + p.count);
  return forecastRemainingSamples(m, errors, rule, active_, judged);
}

bool Renderer::afterPass(size_t pass, uint32_t samplesSoFar) {
  const RenderSettings& rs = scene_.settings();
  if (!honestEstimate()) return true;
  if (estimateAfter(pass)) estimatedRelError_ = currentEstimate();
  if (!rs.targetError) return true;
  const AdaptiveRule rule = adaptiveRule(rs);
  // Below the floor nothing is judged; a listener still gets a forecast once errors are known.
  const bool judge = samplesSoFar >= rule.minSamples;
  if (!judge && !(options_.onProgress && samplesSoFar >= 2)) {
    moments_ = FilmMoments{};  // this pass's samples are not in it: computed whole next time
    return true;
  }
  // Only the pixels this pass sampled (active_ as it was for the pass) have new moments.
  film_.updateMoments(moments_, active_);
  const FilmMoments& m = moments_;
  WindowErrors errors(m, film_.width(), film_.height());  // shared by the decision and the forecast
  size_t remaining = active_.size();
  if (judge) {
    remaining = markConverged(m, errors, rule, active_);
    samplesPlanned_ = samplesDone_.load() + int64_t(remaining) * (rs.spp - int64_t(samplesSoFar));
  }
  if (options_.onProgress) {
    samplesExpected_ = std::min(samplesPlanned_.load(), samplesDone_.load() + forecastRemaining(m, errors));
    expectedKnown_ = true;
  } else {
    samplesExpected_ = samplesPlanned_.load();
  }
  return remaining > 0;
}

void Renderer::report(int64_t samples, uint64_t rays) {
  if (!options_.onProgress) {
    tilesDone_.fetch_add(1);
    samplesDone_.fetch_add(samples);
    rays_.fetch_add(rays);
    return;
  }
  // Counted and reported under one lock: counted outside it, two threads could report out of
  // order (a listener would see progress go back). The film's lock used to hide this by
  // serialising the threads just before; it is shared now.
  std::lock_guard<std::mutex> lock(progressMutex_);
  const int64_t tiles = tilesDone_.fetch_add(1) + 1;
  const int64_t done = samplesDone_.fetch_add(samples) + samples;
  const uint64_t totalRays = rays_.fetch_add(rays) + rays;
  RenderProgress p;
  p.tilesDone = tiles;
  p.tilesTotal = int64_t(tiles_.size() * passes_.size());
  p.samplesDone = done;
  p.samplesPlanned = samplesPlanned_.load();
  p.samplesExpected = samplesExpected_.load();
  p.expectedKnown = expectedKnown_.load();
  p.estimatedRelError = estimatedRelError_.load();
  p.rays = totalRays;
  p.elapsedS = elapsed();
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
      const FlushToZero ftz;
      const size_t maxArea = size_t(film_.tileSize()) * size_t(film_.tileSize());
      TileBuffers buffers{std::vector<Color>(maxArea), std::vector<float>(maxArea), std::vector<uint32_t>(maxArea),
                          std::vector<RatioSums>(ratio() ? maxArea : 0)};
      Integrator integrator(scene_);
      while (!stopped_.load(std::memory_order_relaxed)) {
        const size_t t = next.fetch_add(1);
        if (t >= tiles_.size()) break;
        if (shouldStop(pi == 0)) {
          stopped_ = true;
          break;
        }
        if (!tileActive(tiles_[t])) continue;
        uint64_t rays = 0;
        film_.prefetchTile(tiles_[t]);
        if (options_.cameraPackets) renderTilePackets(tiles_[t], pass, integrator, buffers, rays);
        else renderTile(tiles_[t], pass, integrator, buffers, rays);
        film_.addTile(tiles_[t], buffers.sums.data(), buffers.lumOdd.data(), buffers.samples.data(),
                      buffers.ratio.empty() ? nullptr : buffers.ratio.data());
        // The tile's share of the error estimate, while its pixels are in this core's cache.
        if (estimateAfter(pi)) tileErrors_[t] = tileErrorSums(film_, tiles_[t]);
        int64_t samples = 0;
        for (int k = 0; k < tiles_[t].area(); ++k) samples += buffers.samples[k];
        report(samples, rays);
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
    if (!stopped_ && !afterPass(pi, pass.first + pass.count)) break;  // every pixel converged
  }
  // Stopped part-way through a pass: some tiles' sums may be older than the film.
  if (stopped_ && honestEstimate()) estimatedRelError_ = estimateImageError(film_).relativeRmse;
  stats.seconds = elapsed();
  stats.rays = rays_.load();
  stats.samples = samplesDone_.load();
  stats.estimatedRelError = estimatedRelError_.load();
  if (options_.cancel && options_.cancel->load()) stats.status = RenderStatus::Canceled;
  else if (stopped_) stats.status = RenderStatus::TimeLimit;
  return stats;
}

}  // namespace specula
