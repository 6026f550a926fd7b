#pragma once
// Orthonormal frames. The basis from a single unit vector is the branchless construction of
// Duff et al. 2017 ("Building an Orthonormal Basis, Revisited"), stable for every direction.
#include "core/math/vec.h"

namespace specula {

inline void orthonormalBasis(Vec3 n, Vec3& t, Vec3& b) {
  const float sign = std::copysign(1.0f, n.z);
  const float a = -1.0f / (sign + n.z);
  const float c = n.x * n.y * a;
  t = Vec3(1.0f + sign * n.x * n.x * a, sign * c, -sign * n.x);
  b = Vec3(c, sign + n.y * n.y * a, -n.y);
}

struct Frame {
  Vec3 t, b, n;  // tangent, bitangent, normal: right-handed, orthonormal
  static Frame fromNormal(Vec3 n) {
    Frame f;
    f.n = n;
    orthonormalBasis(n, f.t, f.b);
    return f;
  }
  Vec3 toLocal(Vec3 v) const { return {dot(v, t), dot(v, b), dot(v, n)}; }
  Vec3 toWorld(Vec3 v) const { return t * v.x + b * v.y + n * v.z; }
};

}  // namespace specula
