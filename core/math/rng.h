#pragma once
// Counter-based random numbers: a value is a pure hash of (seed, pixel, sample index, dimension),
// so an image never depends on thread count or tile order.
#include <cstdint>

namespace specula {

// 64-bit finaliser (splitmix64 / Stafford variant 13): full avalanche.
constexpr uint64_t mix64(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

constexpr uint64_t hashCombine(uint64_t h, uint64_t v) {
  return mix64(h ^ (v + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2)));
}

constexpr uint64_t hashKey(uint64_t seed, uint64_t pixel, uint64_t sample, uint64_t dim) {
  return hashCombine(hashCombine(hashCombine(mix64(seed), pixel), sample), dim);
}

// Uniform float in [0, 1) from the top 24 bits (never returns 1).
constexpr float toUnitFloat(uint64_t h) { return float(h >> 40) * (1.0f / 16777216.0f); }

inline float hashedUniform(uint64_t seed, uint64_t pixel, uint64_t sample, uint64_t dim) {
  return toUnitFloat(hashKey(seed, pixel, sample, dim));
}

}  // namespace specula
