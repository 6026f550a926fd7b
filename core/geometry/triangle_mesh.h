#pragma once
// Triangle meshes: traced natively by Embree; the hit is rebuilt here from barycentrics.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/geometry/surface_hit.h"
#include "core/math/dvec.h"
#include "core/math/transform.h"

namespace specula {

struct TriangleMesh {
  std::vector<Vec3> positions;
  std::vector<Vec3> normals;  // empty, or one per position
  std::vector<Vec2> uvs;      // empty, or one per position
  std::vector<std::array<uint32_t, 3>> indices;
};

// Surface at barycentrics (b1, b2) of triangle `prim` (Embree's u, v: p = (1-b1-b2) p0 + b1 p1 + b2 p2).
// ng follows the winding (p1-p0) x (p2-p0); ns is the interpolated normal flipped into ng's hemisphere.
// tangents = false skips dpdu/dpdv (only normal mapping needs them).
SurfaceHit triangleSurface(const TriangleMesh& mesh, uint32_t prim, float b1, float b2, bool tangents = true,
                           bool uvs = true);

// Applies the transform to positions and normals (normals with the inverse transpose); then adds
// `shift` to every position in double, rounding once (the loader's camera-relative placement:
// shift = translate - camera position, docs/numerics.md).
void transformMesh(TriangleMesh& mesh, const Affine& xf, DVec3 shift = {});
// Adds `shift` to every position in double, rounding once (a mesh placed without a transform).
void shiftMesh(TriangleMesh& mesh, DVec3 shift);

// Empty if valid; otherwise a message (index out of range, mismatched normal/uv counts, non-finite).
std::string validateMesh(const TriangleMesh& mesh);

}  // namespace specula
