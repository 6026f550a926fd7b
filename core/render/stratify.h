#pragma once
// Stratified (jittered) 2D points for any sample count N, each a pure function of
// (index, N, pattern): N of the cells of an m x n grid (m n >= N), chosen by a hashed permutation,
// one jittered point per cell. (Kensler's correlated multi-jittering was measured here and
// converges only as N^-3/4 on smooth integrands against N^-1 for this.)
#include <cstdint>

#include "core/math/vec.h"

namespace specula {

// A pseudo-random permutation of [0, l) evaluated at i, keyed by p (cycle-walking hash).
uint32_t permuteIndex(uint32_t i, uint32_t l, uint32_t p);
// Hash of (i, p) to a float in [0, 1).
float hashToUnit(uint32_t i, uint32_t p);
// Sample s (< N) of N in the pattern p.
Vec2 jitteredSample(uint32_t s, uint32_t N, uint32_t p);

}  // namespace specula
