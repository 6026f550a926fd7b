#include "core/render/stratify.h"

#include <cmath>

namespace specula {

float hashToUnit(uint32_t i, uint32_t p) {
  i ^= p; i ^= i >> 17; i ^= i >> 10; i *= 0xb36534e5u; i ^= i >> 12; i ^= i >> 21;
  i *= 0x93fc4795u; i ^= 0xdf6e307fu; i ^= i >> 17; i *= 1u | p >> 18;
  return float(i >> 8) * (1.0f / 16777216.0f);
}

Vec2 jitteredSample(uint32_t s, uint32_t N, uint32_t p) {
  const uint32_t m = std::max(1u, uint32_t(std::ceil(std::sqrt(double(N)))));
  const uint32_t n = (N + m - 1) / m;
  const uint64_t cells = uint64_t(m) * n;
  // Sample -> cell by an affine permutation (a s + b) mod cells, a coprime with cells: cheap
  // (this runs for every pixel sample) and the first N samples take N distinct cells. The offset
  // b is uniform per pattern, so when cells > N the empty cells differ per pattern and the
  // estimate stays unbiased.
  static constexpr uint64_t kPrimes[4] = {2654435761ULL, 2246822519ULL, 3266489917ULL, 668265263ULL};
  uint64_t a = kPrimes[p & 3u];
  if (cells % a == 0) a = kPrimes[(p + 1) & 3u];
  const uint64_t b = (uint64_t(p) * 0x9e3779b97f4a7c15ULL >> 32) % cells;
  const uint64_t cell = (a % cells * s + b) % cells;
  const float jx = hashToUnit(s, p * 0x967a889bu);
  const float jy = hashToUnit(s, p * 0x368cc8b7u);
  const float x = (float(cell % m) + jx) / float(m);
  const float y = (float(cell / m) + jy) / float(n);
  // Rounding can land exactly on 1; keep samples in [0, 1).
  return {std::min(x, 0x1.fffffep-1f), std::min(y, 0x1.fffffep-1f)};
}

}  // namespace specula
