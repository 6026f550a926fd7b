#include "core/render/stratify.h"

#include <cmath>

namespace specula {

uint32_t permuteIndex(uint32_t i, uint32_t l, uint32_t p) {
  if (l <= 1) return 0;
  uint32_t w = l - 1;
  w |= w >> 1; w |= w >> 2; w |= w >> 4; w |= w >> 8; w |= w >> 16;
  do {  // hash within the next power of two, retry until inside [0, l)
    i ^= p; i *= 0xe170893du; i ^= p >> 16; i ^= (i & w) >> 4; i ^= p >> 8; i *= 0x0929eb3fu;
    i ^= p >> 23; i ^= (i & w) >> 1; i *= 1u | p >> 27; i *= 0x6935fa69u; i ^= (i & w) >> 11;
    i *= 0x74dcb303u; i ^= (i & w) >> 2; i *= 0x9e501cc3u; i ^= (i & w) >> 2; i *= 0xc860a3dfu;
    i &= w; i ^= i >> 5;
  } while (i >= l);
  return (i + p) % l;
}

float hashToUnit(uint32_t i, uint32_t p) {
  i ^= p; i ^= i >> 17; i ^= i >> 10; i *= 0xb36534e5u; i ^= i >> 12; i ^= i >> 21;
  i *= 0x93fc4795u; i ^= 0xdf6e307fu; i ^= i >> 17; i *= 1u | p >> 18;
  return float(i >> 8) * (1.0f / 16777216.0f);
}

Vec2 jitteredSample(uint32_t s, uint32_t N, uint32_t p) {
  const uint32_t m = std::max(1u, uint32_t(std::ceil(std::sqrt(double(N)))));
  const uint32_t n = (N + m - 1) / m;
  // A permutation of the m n cells; the first N indices take distinct cells. When m n > N the
  // empty cells differ per pattern, so the estimate stays unbiased.
  const uint32_t cell = permuteIndex(s, m * n, p * 0x51633e2du);
  const float jx = hashToUnit(s, p * 0x967a889bu);
  const float jy = hashToUnit(s, p * 0x368cc8b7u);
  const float x = (float(cell % m) + jx) / float(m);
  const float y = (float(cell / m) + jy) / float(n);
  // Rounding can land exactly on 1; keep samples in [0, 1).
  return {std::min(x, 0x1.fffffep-1f), std::min(y, 0x1.fffffep-1f)};
}

}  // namespace specula
