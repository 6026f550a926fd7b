#pragma once
// Stratified (jittered) 2D points for any sample count N, each a pure function of
// (index, N, pattern): N of the cells of an m x n grid (m n >= N), chosen by an affine
// permutation keyed by the pattern, one jittered point per cell. (Kensler's correlated
// multi-jittering was measured here: N^-3/4 on smooth integrands against N^-1 for this.)
#include <cstdint>

#include "core/math/vec.h"

namespace specula {

// Hash of (i, p) to a float in [0, 1).
float hashToUnit(uint32_t i, uint32_t p);

// What depends on N alone (grid shape, the permutation multipliers reduced mod cells), computed
// once per N: jitteredSample runs for every pixel and light sample, and these are its divisions.
struct JitterGrid {
  explicit JitterGrid(uint32_t N);
  uint32_t N, m, n;
  uint64_t cells;
  uint64_t multiplier[4];  // (a mod cells) for pattern p & 3, a coprime with cells
};

// Sample s (< N) of N in the pattern p.
Vec2 jitteredSample(uint32_t s, uint32_t N, uint32_t p);
Vec2 jitteredSample(uint32_t s, const JitterGrid& grid, uint32_t p);

}  // namespace specula
