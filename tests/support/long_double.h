#pragma once
// Long-double reference arithmetic for the tests that check float geometry against an exact-ish
// solve: a 3-vector whose operations share nothing with the engine's float Vec3, and the
// deterministic random stream the known-answer tests draw their cases from.
#include <cmath>
#include <random>

#include "core/math/vec.h"

namespace specula::test {

using LD = long double;

struct LV {
  LD x = 0, y = 0, z = 0;
  LV() = default;
  LV(LD a, LD b, LD c) : x(a), y(b), z(c) {}
  explicit LV(Vec3 v) : x(v.x), y(v.y), z(v.z) {}
  LV operator+(LV o) const { return {x + o.x, y + o.y, z + o.z}; }
  LV operator-(LV o) const { return {x - o.x, y - o.y, z - o.z}; }
  LV operator-() const { return {-x, -y, -z}; }
  LV operator*(LD s) const { return {x * s, y * s, z * s}; }
  LD operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
};
inline LD dotL(LV a, LV b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline LV crossL(LV a, LV b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
inline LD lengthL(LV a) { return std::sqrt(dotL(a, a)); }
inline LV normalizeL(LV a) { return a * (1 / lengthL(a)); }
inline LV absL(LV a) { return {std::fabs(a.x), std::fabs(a.y), std::fabs(a.z)}; }
// Rounded to the float the engine would be given.
inline Vec3 toF(LV a) { return Vec3(float(a.x), float(a.y), float(a.z)); }
// Distance from an engine result to the reference.
inline LD diffL(Vec3 a, LV b) { return lengthL(LV(a) - b); }

// Random cases from a fixed seed: the same cases on every run.
struct Rng {
  std::mt19937 gen;
  explicit Rng(unsigned seed) : gen(seed) {}
  LD uni(LD lo, LD hi) { return std::uniform_real_distribution<double>(double(lo), double(hi))(gen); }
  // Log-uniform in [lo, hi]: every order of magnitude equally often.
  LD logUni(LD lo, LD hi) { return std::exp(uni(std::log(lo), std::log(hi))); }
  // Uniform on the unit sphere (a normalised Gaussian vector).
  LV dir() {
    std::normal_distribution<double> n;
    return normalizeL(LV(n(gen), n(gen), n(gen)));
  }
  // Uniform in the unit ball.
  LV inBall() { return dir() * std::cbrt(uni(0, 1)); }
  int integer(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(gen); }
};

}  // namespace specula::test
