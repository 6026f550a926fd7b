#include "core/render/stratify.h"

#include <algorithm>
#include <cmath>

namespace specula {

float hashToUnit(uint32_t i, uint32_t p) {
  i ^= p; i ^= i >> 17; i ^= i >> 10; i *= 0xb36534e5u; i ^= i >> 12; i ^= i >> 21;
  i *= 0x93fc4795u; i ^= 0xdf6e307fu; i ^= i >> 17; i *= 1u | p >> 18;
  return float(i >> 8) * (1.0f / 16777216.0f);
}

// Sample -> cell by an affine permutation (a s + b) mod cells, a coprime with cells: cheap and the
// first N samples take N distinct cells. The offset b is uniform per pattern, so when cells > N
// the empty cells differ per pattern and the estimate stays unbiased.
JitterGrid::JitterGrid(uint32_t count) : N(count) {
  static constexpr uint64_t kPrimes[4] = {2654435761ULL, 2246822519ULL, 3266489917ULL, 668265263ULL};
  m = std::max(1u, uint32_t(std::ceil(std::sqrt(double(N)))));
  n = (N + m - 1) / m;
  cells = uint64_t(m) * n;
  for (uint32_t r = 0; r < 4; ++r) {
    const uint64_t a = cells % kPrimes[r] == 0 ? kPrimes[(r + 1) & 3u] : kPrimes[r];
    multiplier[r] = a % cells;
  }
}

Vec2 jitteredSample(uint32_t s, const JitterGrid& g, uint32_t p) {
  const uint64_t hashB = uint64_t(p) * 0x9e3779b97f4a7c15ULL >> 32;
  uint32_t cx, cy;
  if (g.cells <= 0x10000u) {  // every product below fits 32 bits: cheaper divisions
    const uint32_t cells = uint32_t(g.cells);
    const uint32_t b = uint32_t(hashB) % cells;
    const uint32_t cell = (uint32_t(g.multiplier[p & 3u]) * s + b) % cells;
    cy = cell / g.m;
    cx = cell - cy * g.m;
  } else {
    const uint64_t b = hashB % g.cells;
    const uint64_t cell = (g.multiplier[p & 3u] * s + b) % g.cells;
    cx = uint32_t(cell % g.m);
    cy = uint32_t(cell / g.m);
  }
  const float jx = hashToUnit(s, p * 0x967a889bu);
  const float jy = hashToUnit(s, p * 0x368cc8b7u);
  const float x = (float(cx) + jx) / float(g.m);
  const float y = (float(cy) + jy) / float(g.n);
  // Rounding can land exactly on 1; keep samples in [0, 1).
  return {std::min(x, 0x1.fffffep-1f), std::min(y, 0x1.fffffep-1f)};
}

Vec2 jitteredSample(uint32_t s, uint32_t N, uint32_t p) {
  // A render asks for two sizes (pixel and light samples): keep the last two grids per thread.
  thread_local JitterGrid recent[2] = {JitterGrid(1), JitterGrid(1)};
  thread_local unsigned next = 0;
  if (recent[0].N == N) return jitteredSample(s, recent[0], p);
  if (recent[1].N == N) return jitteredSample(s, recent[1], p);
  JitterGrid& slot = recent[next];
  next ^= 1u;
  slot = JitterGrid(N);
  return jitteredSample(s, slot, p);
}

}  // namespace specula
