#include "core/render/sampler.h"

#include "core/math/rng.h"
#include "core/render/sobol.h"
#include "core/render/stratify.h"

namespace specula {

uint64_t PixelSampler::pixelKey(uint64_t seed, uint32_t pixel) { return hashCombine(mix64(seed), pixel); }

uint32_t PixelSampler::pattern(uint64_t key, uint32_t replicate) const {
  return uint32_t(hashCombine(pixelKey_ + replicate, key) >> 32);
}

Vec2 PixelSampler::pixel2D() const { return get2D(kPixelDimension, 0, 1); }

Vec2 PixelSampler::get2D(uint64_t key, uint32_t j, uint32_t count) const {
  if (type_ == SamplerType::Random) {
    const uint64_t base = hashCombine(hashCombine(pixelKey_, uint64_t(sample_) * count + j), key);
    return {toUnitFloat(base), toUnitFloat(mix64(base))};
  }
  // With two replicates, even and odd camera samples come from two independent patterns, each
  // stratified on its own: the two half estimates are then independent.
  const uint32_t replicate = replicates_ == 2 ? (sample_ & 1u) : 0u;
  const uint32_t sample = replicates_ == 2 ? (sample_ >> 1) : sample_;
  const uint32_t perReplicate = replicates_ == 2 ? (spp_ + 1) / 2 : spp_;
  if (type_ == SamplerType::Sobol) return sobolSample(sample * count + j, pattern(key, replicate));
  // Stratified: one jittered pattern per (pixel, key) spread over all the pixel's samples.
  const uint64_t total = uint64_t(perReplicate) * count;
  if (total > 0xffffffffULL) {
    const uint64_t base = hashCombine(hashCombine(pixelKey_, uint64_t(sample_) * count + j), key);
    return {toUnitFloat(base), toUnitFloat(mix64(base))};
  }
  return jitteredSample(sample * count + j, uint32_t(total), pattern(key, replicate));
}

}  // namespace specula
