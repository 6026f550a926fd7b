#include "core/render/sobol.h"

#include <algorithm>

#include "core/math/rng.h"

namespace specula {
namespace {

uint32_t reverseBits(uint32_t x) {
  x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
  x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
  x = ((x >> 4) & 0x0f0f0f0fu) | ((x & 0x0f0f0f0fu) << 4);
  x = ((x >> 8) & 0x00ff00ffu) | ((x & 0x00ff00ffu) << 8);
  return (x >> 16) | (x << 16);
}

// Laine-Karras style permutation with Burley's constants: each bit is flipped by a hash of the
// bits below it, which in bit-reversed order is a nested uniform (Owen) scramble.
uint32_t laineKarras(uint32_t x, uint32_t seed) {
  x += seed;
  x ^= x * 0x6c50b47cu;
  x ^= x * 0xb82f1e52u;
  x ^= x * 0xc7afe638u;
  x ^= x * 0x8d22f6e6u;
  return x;
}

float toFloat(uint32_t x) { return std::min(float(x >> 8) * (1.0f / 16777216.0f), 0x1.fffffep-1f); }

}  // namespace

uint32_t sobolDim0(uint32_t i) { return reverseBits(i); }

uint32_t sobolDim1(uint32_t i) {
  uint32_t r = 0;
  for (uint32_t v = 1u << 31; i; i >>= 1, v ^= v >> 1)
    if (i & 1u) r ^= v;
  return r;
}

uint32_t owenScramble(uint32_t x, uint32_t seed) { return reverseBits(laineKarras(reverseBits(x), seed)); }

Vec2 sobolSample(uint32_t index, uint32_t seed) {
  // Shuffling the index with the same scramble keeps each 2^k prefix a net.
  const uint32_t i = owenScramble(index, uint32_t(mix64(seed)));
  const uint32_t sx = uint32_t(mix64(uint64_t(seed) ^ 0xa511e9b3ULL));
  const uint32_t sy = uint32_t(mix64(uint64_t(seed) ^ 0x63d83595ULL));
  return {toFloat(owenScramble(sobolDim0(i), sx)), toFloat(owenScramble(sobolDim1(i), sy))};
}

}  // namespace specula
