#include "core/render/sampler.h"

#include "core/math/rng.h"
#include "core/render/sobol.h"
#include "core/render/stratify.h"

namespace specula {

uint32_t PixelSampler::pattern(uint64_t key) const {
  return uint32_t(hashKey(seed_, pixel_, 0x5eedULL, key) >> 32);
}

Vec2 PixelSampler::pixel2D() const { return get2D(kPixelDimension, 0, 1); }

Vec2 PixelSampler::get2D(uint64_t key, uint32_t j, uint32_t count) const {
  if (type_ == SamplerType::Random) {
    const uint64_t base = hashKey(seed_, pixel_, uint64_t(sample_) * count + j, key);
    return {toUnitFloat(base), toUnitFloat(mix64(base))};
  }
  if (type_ == SamplerType::Sobol) return sobolSample(sample_ * count + j, pattern(key));
  // Stratified: one jittered pattern per (pixel, key) spread over all spp x count samples of
  // the pixel.
  const uint64_t total = uint64_t(spp_) * count;
  if (total > 0xffffffffULL) {
    const uint64_t base = hashKey(seed_, pixel_, uint64_t(sample_) * count + j, key);
    return {toUnitFloat(base), toUnitFloat(mix64(base))};
  }
  return jitteredSample(sample_ * count + j, uint32_t(total), pattern(key));
}

}  // namespace specula
