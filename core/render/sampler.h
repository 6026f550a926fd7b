#pragma once
// Sample values for one camera sample of one pixel. Every value is a pure function of
// (seed, pixel, sample index, dimension), so images are identical on any thread count.
// Dimensions are keyed, not counted: a light sample at a given path vertex always uses the same
// key, so pixel and light samples stay consistent whatever else the path did.
#include <cstdint>

#include "core/math/vec.h"
#include "core/scene/scene_desc.h"

namespace specula {

class PixelSampler {
 public:
  // replicates = 2: even and odd samples are two independent stratified patterns (for an honest
  // error estimate, see error_estimate.h); 1: one pattern over all samples (lower error).
  PixelSampler() = default;  // a placeholder, to be assigned
  PixelSampler(SamplerType type, uint64_t seed, uint32_t pixel, uint32_t sample, uint32_t spp, uint32_t replicates = 1)
      : type_(type), pixelKey_(pixelKey(seed, pixel)), sample_(sample), spp_(spp), replicates_(replicates) {}

  // Position inside the pixel, [0,1)^2.
  Vec2 pixel2D() const;
  // The j-th of `count` samples (per camera sample) for dimension `key` (e.g. light x path vertex).
  Vec2 get2D(uint64_t key, uint32_t j, uint32_t count) const;

 private:
  static uint64_t pixelKey(uint64_t seed, uint32_t pixel);
  uint32_t pattern(uint64_t key, uint32_t replicate) const;
  SamplerType type_ = SamplerType::Random;
  uint64_t pixelKey_ = 0;  // hash of (seed, pixel), computed once per sample
  uint32_t sample_ = 0, spp_ = 1, replicates_ = 1;
};

// Dimension keys: distinct for the pixel position and for each (light, path vertex).
constexpr uint64_t kPixelDimension = 0;
inline uint64_t lightDimension(int light, uint32_t pathId) {
  return (uint64_t(pathId) << 24) ^ (uint64_t(light) + 1);
}

}  // namespace specula
