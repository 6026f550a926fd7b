#pragma once
// A double-precision 3-vector, for positions on their way from the scene's JSON to the
// single-precision data the renderer keeps: the loader subtracts the camera position in double and
// rounds once (docs/numerics.md, "Positions relative to the camera").
#include <cmath>

#include "core/math/vec.h"

namespace specula {

struct DVec3 {
  double x = 0, y = 0, z = 0;
  constexpr DVec3() = default;
  constexpr DVec3(double x_, double y_, double z_) : x(x_), y(y_), z(z_) {}
  constexpr explicit DVec3(Vec3 v) : x(v.x), y(v.y), z(v.z) {}
  constexpr double operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
  constexpr DVec3 operator+(DVec3 o) const { return {x + o.x, y + o.y, z + o.z}; }
  constexpr DVec3 operator-(DVec3 o) const { return {x - o.x, y - o.y, z - o.z}; }
  constexpr DVec3 operator*(double s) const { return {x * s, y * s, z * s}; }
  constexpr bool operator==(DVec3 o) const { return x == o.x && y == o.y && z == o.z; }
  // Rounded to the nearest floats (components beyond float's range become +-inf).
  constexpr Vec3 toFloat() const { return {float(x), float(y), float(z)}; }
};

constexpr double dot(DVec3 a, DVec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
constexpr DVec3 cross(DVec3 a, DVec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double maxAbsComponent(DVec3 v) { return std::fmax(std::fabs(v.x), std::fmax(std::fabs(v.y), std::fabs(v.z))); }

}  // namespace specula
