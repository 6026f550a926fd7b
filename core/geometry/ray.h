#pragma once
// Rays, bounds and the error-bound ray-origin offset (pbrt-v4 OffsetRayOrigin, see
// docs/numerics.md, "Ray offsets"): a secondary ray leaves a hit from a point pushed just past the hit's
// floating-point error box, so no fixed epsilon has to fit every scale.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "core/math/vec.h"

namespace specula {

struct Ray {
  Vec3 o, d;  // d need not be unit length; t is measured in units of |d|
};

// Up to kMaxLanes rays as arrays of their components (the layout of Embree's ray packets).
struct RayLanes {
  static constexpr int kMaxLanes = 8;
  const float *ox, *oy, *oz, *dx, *dy, *dz, *tmin, *tmax;
};

struct Bounds3 {
  Vec3 lo{std::numeric_limits<float>::infinity()};
  Vec3 hi{-std::numeric_limits<float>::infinity()};
  void extend(Vec3 p) { lo = min(lo, p); hi = max(hi, p); }
  bool valid() const { return lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z; }
};

// gamma(n) = n eps / (1 - n eps), eps = 2^-24: the bound on n rounded float operations.
constexpr float gammaBound(int n) {
  constexpr float eps = std::numeric_limits<float>::epsilon() * 0.5f;
  return (n * eps) / (1 - n * eps);
}

// Next representable float towards +inf / -inf (bit arithmetic, inlined: this runs for every
// secondary and shadow ray). Infinity and NaN are returned unchanged.
inline float nextFloatUp(float v) {
  if (std::isinf(v) && v > 0.0f) return v;
  if (v == -0.0f) v = 0.0f;
  uint32_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  bits = v >= 0.0f ? bits + 1 : bits - 1;
  std::memcpy(&v, &bits, sizeof bits);
  return v;
}
inline float nextFloatDown(float v) {
  if (std::isinf(v) && v < 0.0f) return v;
  if (v == 0.0f) v = -0.0f;
  uint32_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  bits = v > 0.0f ? bits - 1 : bits + 1;
  std::memcpy(&v, &bits, sizeof bits);
  return v;
}

// Origin for a ray leaving the surface at p (error box pError, geometric normal ng) in direction w.
inline Vec3 offsetRayOrigin(Vec3 p, Vec3 pError, Vec3 ng, Vec3 w) {
  const float d = dot(abs(ng), pError);
  Vec3 offset = ng * d;
  if (dot(w, ng) < 0) offset = -offset;
  const Vec3 po = p + offset;
  // Round away from p so that the offset survives rounding. Member by member: po[i] = ... in a loop
  // kept po on the stack and read it back with an 8-byte load over two 4-byte stores, which waits
  // for them (on every shadow and secondary ray).
  auto away = [](float v, float off) { return off > 0 ? nextFloatUp(v) : (off < 0 ? nextFloatDown(v) : v); };
  return Vec3(away(po.x, offset.x), away(po.y, offset.y), away(po.z, offset.z));
}

}  // namespace specula
