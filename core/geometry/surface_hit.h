#pragma once
// What the shading layer knows about the closest hit: rebuilt once from (primitive, t or
// barycentrics), never inside the Embree callbacks.
#include "core/math/vec.h"

namespace specula {

struct SurfaceHit {
  Vec3 p;            // hit point, reprojected onto the surface
  Vec3 pError;       // absolute error bound of p, per coordinate
  Vec3 ng;           // unit geometric normal (outward for closed shapes, the defined side otherwise)
  Vec3 ns;           // unit shading normal (interpolated for meshes), same hemisphere as ng
  Vec2 uv;           // texture coordinates (0,0 when the primitive has none)
  Vec3 dpdu, dpdv;   // derivatives of p along u and v; zero where undefined (poles, no uvs)
  // Where shadow rays start, as p + shadowLift[side]: side 0 for a viewer on ng's side, 1 for the
  // other. Zero except on meshes with interpolated normals, where it lifts p from the flat triangle
  // towards the smooth surface the normals describe (the shadow terminator, docs/numerics.md).
  Vec3 shadowLift[2];
  bool hasShadowLift = false;  // shadowLift set (a smooth mesh); false: both are zero
  bool hasUV = false;
};

}  // namespace specula
