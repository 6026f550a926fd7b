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

// Dimension 1's generator matrix (column b: v_b, v_0 = 2^31, v_(b+1) = v_b ^ (v_b >> 1)) applied one
// byte of the index at a time: table[k][x] is the XOR of the columns 8k..8k+7 selected by x, stored
// bit-reversed (the scramble works on reversed bits, and reversal commutes with XOR). The index is
// shuffled to a full 32-bit value, so a bit loop would run 32 rounds with a branch each.
struct Dim1Tables {
  uint32_t t[4][256];
  Dim1Tables() {
    uint32_t column[32];
    column[0] = 1u << 31;
    for (int b = 1; b < 32; ++b) column[b] = column[b - 1] ^ (column[b - 1] >> 1);
    for (int k = 0; k < 4; ++k)
      for (uint32_t x = 0; x < 256; ++x) {
        uint32_t r = 0;
        for (int b = 0; b < 8; ++b)
          if (x & (1u << b)) r ^= column[8 * k + b];
        t[k][x] = reverseBits(r);
      }
  }
};
const Dim1Tables kDim1;

// reverseBits(sobolDim1(i)).
uint32_t sobolDim1Reversed(uint32_t i) {
  return kDim1.t[0][i & 0xffu] ^ kDim1.t[1][(i >> 8) & 0xffu] ^ kDim1.t[2][(i >> 16) & 0xffu] ^ kDim1.t[3][i >> 24];
}

float toFloat(uint32_t x) { return std::min(float(x >> 8) * (1.0f / 16777216.0f), 0x1.fffffep-1f); }

}  // namespace

uint32_t sobolDim0(uint32_t i) { return reverseBits(i); }



uint32_t sobolDim1(uint32_t i) { return reverseBits(sobolDim1Reversed(i)); }

uint32_t owenScramble(uint32_t x, uint32_t seed) { return reverseBits(laineKarras(reverseBits(x), seed)); }

Vec2 sobolSample(uint32_t index, uint32_t seed) {
  // Shuffling the index with the same scramble keeps each 2^k prefix a net.
  const uint32_t i = owenScramble(index, uint32_t(mix64(seed)));
  const uint32_t sx = uint32_t(mix64(uint64_t(seed) ^ 0xa511e9b3ULL));
  const uint32_t sy = uint32_t(mix64(uint64_t(seed) ^ 0x63d83595ULL));
  // owenScramble(sobolDim0(i), s) with the reversals that cancel left out, and dimension 1 taken
  // from the bit-reversed tables: the same bits with three bit reversals instead of six.
  return {toFloat(reverseBits(laineKarras(i, sx))), toFloat(reverseBits(laineKarras(sobolDim1Reversed(i), sy)))};
}

}  // namespace specula
