#pragma once
// Shading-normal construction: tangent-space normal maps with a tangent frame from the uv
// parametrisation, and the correction that keeps mirror rays above the geometric surface.
#include "core/geometry/surface_hit.h"

namespace specula {

// Perturbs hit.ns by a normal-map texel (rgb in [0,1] -> [-1,1], z along the normal). Never
// normalises a zero vector: a degenerate frame or texel returns hit.ns unchanged.
Vec3 applyNormalMap(const SurfaceHit& hit, Color texel);

// Bends the shading normal n towards the geometric normal ng (both on wo's side) just enough that
// the mirror direction of wo stays above the geometric surface (after Cycles'
// ensure_valid_reflection). Returns n when it already does.
Vec3 ensureValidReflection(Vec3 ng, Vec3 wo, Vec3 n);

}  // namespace specula
