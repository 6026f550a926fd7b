#pragma once
// Owen-scrambled Sobol' points in 2D, padded: each (pixel, dimension key) gets its own shuffle
// of the sample index and its own nested uniform scramble (Burley 2020, "Practical Hash-based
// Owen Scrambling"), so the pixels and the dimensions are decorrelated while every 2^k prefix
// of a pixel's samples stays a (0, k, 2)-net.
#include <cstdint>

#include "core/math/vec.h"

namespace specula {

// The first two Sobol' dimensions of index i, as 32-bit fractions.
uint32_t sobolDim0(uint32_t i);
uint32_t sobolDim1(uint32_t i);
// Nested uniform scramble of a 32-bit fraction, keyed by seed.
uint32_t owenScramble(uint32_t x, uint32_t seed);
// Sample `index` of the scrambled sequence for pattern seed `seed`.
Vec2 sobolSample(uint32_t index, uint32_t seed);

}  // namespace specula
