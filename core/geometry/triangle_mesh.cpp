// Triangle-mesh surface reconstruction from barycentrics, transforms and validation.
#include "core/geometry/triangle_mesh.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/geometry/ray.h"

namespace specula {

namespace {

// The rare case of geometricNormal, out of line so the common path keeps the corners in
// registers: the cross product under- or overflowed, or the triangle is degenerate. Retries with
// normalised edges, then any usable edge pair, then +z.
[[gnu::noinline, gnu::cold]] Vec3 rescaledNormal(Vec3 p0, Vec3 p1, Vec3 p2) {
  // Rescale: divide each edge by its largest component before crossing.
  const Vec3 edges[3] = {p1 - p0, p2 - p1, p0 - p2};
  for (int i = 0; i < 3; ++i) {
    const Vec3 a = edges[i], b = edges[(i + 1) % 3];
    const float ma = maxComponent(abs(a)), mb = maxComponent(abs(b));
    if (!(ma > 0.0f) || !(mb > 0.0f) || !std::isfinite(ma) || !std::isfinite(mb)) continue;
    // (e_i x e_{i+1}) has the same direction as e1 x e2 for every cyclic pair.
    const Vec3 c = cross(a / ma, b / mb);
    const float c2 = dot(c, c);
    if (c2 > 0.0f && std::isfinite(c2)) return c / std::sqrt(c2);
  }
  return Vec3(0.0f, 0.0f, 1.0f);
}

// Unit normal of the winding (p1-p0) x (p2-p0), never NaN.
inline Vec3 geometricNormal(Vec3 p0, Vec3 p1, Vec3 p2) {
  const Vec3 n = cross(p1 - p0, p2 - p0);
  const float l2 = dot(n, n);
  if (l2 > 0.0f && std::isfinite(l2)) [[likely]] return n / std::sqrt(l2);
  return rescaledNormal(p0, p1, p2);
}

// The shadow terminator (Hanika 2021, "Hacking the shadow terminator"): a shading point on a flat
// triangle of a smooth mesh lies below the surface its vertex normals describe, so near the
// terminator its shadow rays hit the neighbouring triangles. Project p onto the tangent plane of
// each vertex where p lies below it, p_i' = p - min(0, (p - p_i).n_i) n_i, and take the
// barycentric blend p' = sum b_i p_i'. Each term moves p along its n_i only, so the blend is on
// ng's side and in concave regions (p above every vertex plane) nothing moves. The back side is the
// same with the normals negated. Unit normals, each flipped into ng's hemisphere like ns. From the
// lifted point the shadow ray also decides for light below the triangle's plane that the shading
// normal still faces (Integrator::direct), which is what rounds the terminator off: on a convex mesh
// a ray that leaves a facet's plane upwards never meets the mesh again, so the steps came only from
// cutting such light off. Tested against the analytic sphere: tests/robustness/shadow_terminator_test.
void liftTowardsSmoothSurface(SurfaceHit& h, const std::array<Vec3, 3>& p, const std::array<Vec3, 3>& n,
                              const std::array<float, 3>& b) {
  Vec3 front, back;
  for (int i = 0; i < 3; ++i) {
    Vec3 ni = safeNormalize(n[i], h.ng);
    if (dot(ni, h.ng) < 0.0f) ni = -ni;
    const float d = dot(h.p - p[i], ni);  // height of p above vertex i's tangent plane
    const float w = std::max(b[i], 0.0f) * d;  // Embree's b0 = 1 - u - v can round below 0
    if (d < 0.0f) front -= ni * w;
    else back -= ni * w;
  }
  h.shadowLift[0] = front;
  h.shadowLift[1] = back;
  h.hasShadowLift = true;
}

}  // namespace

SurfaceHit triangleSurface(const TriangleMesh& mesh, uint32_t prim, float b1, float b2, bool tangents, bool uvs) {
  SurfaceHit h;
  const auto& tri = mesh.indices[prim];
  const Vec3 p0 = mesh.positions[tri[0]], p1 = mesh.positions[tri[1]], p2 = mesh.positions[tri[2]];
  const float b0 = 1.0f - b1 - b2;

  // The hit is rebuilt from the barycentrics (never from o + t d) with pbrt's bound
  // gamma7 (|b0 p0| + |b1 p1| + |b2 p2|). The bound must stay this wide even if p were exact: the
  // next ray is tested by Embree's float intersector, whose own t error scales with the vertex
  // coordinates, not with the rounding of p (a bound of gamma1 |p| let outward rays re-hit their
  // triangle at t ~ 1e-9, tests/unit/geometry_triangle_test).
  const Vec3 q0 = p0 * b0, q1 = p1 * b1, q2 = p2 * b2;
  h.p = q0 + q1 + q2;
  h.pError = (abs(q0) + abs(q1) + abs(q2)) * gammaBound(7);
  h.ng = geometricNormal(p0, p1, p2);

  h.ns = h.ng;
  if (!mesh.normals.empty()) {
    const Vec3 n0 = mesh.normals[tri[0]], n1 = mesh.normals[tri[1]], n2 = mesh.normals[tri[2]];
    h.ns = safeNormalize(n0 * b0 + n1 * b1 + n2 * b2, h.ng);
    if (dot(h.ns, h.ng) < 0.0f) h.ns = -h.ns;
    liftTowardsSmoothSurface(h, {p0, p1, p2}, {n0, n1, n2}, {b0, b1, b2});
  }

  if (!mesh.uvs.empty() && (uvs || tangents)) {
    const Vec2 uv0 = mesh.uvs[tri[0]], uv1 = mesh.uvs[tri[1]], uv2 = mesh.uvs[tri[2]];
    h.uv = uv0 * b0 + uv1 * b1 + uv2 * b2;
    h.hasUV = true;
    if (!tangents) return h;
    // p = p2 + (u - u2, v - v2) solved from the two edges to p2 (pbrt-v4 Triangle).
    const Vec2 d02 = uv0 - uv2, d12 = uv1 - uv2;
    const Vec3 dp02 = p0 - p2, dp12 = p1 - p2;
    const float det = d02.x * d12.y - d02.y * d12.x;
    const float scale = std::max(std::fabs(d02.x * d12.y), std::fabs(d02.y * d12.x));
    if (std::fabs(det) > 1e-6f * scale && std::fabs(det) > 1e-30f) {
      const float inv = 1.0f / det;
      const Vec3 dpdu = (dp02 * d12.y - dp12 * d02.y) * inv;
      const Vec3 dpdv = (dp12 * d02.x - dp02 * d12.x) * inv;
      if (isFinite(dpdu) && isFinite(dpdv)) {
        h.dpdu = dpdu;
        h.dpdv = dpdv;
      }
    }
  }
  return h;
}

void shiftMesh(TriangleMesh& mesh, DVec3 shift) {
  if (shift == DVec3()) return;
  for (Vec3& p : mesh.positions) p = (DVec3(p) + shift).toFloat();
}

void transformMesh(TriangleMesh& mesh, const Affine& xf, DVec3 shift) {
  for (Vec3& p : mesh.positions) p = (DVec3(xf.point(p)) + shift).toFloat();
  // Inverse transpose = cofactor matrix / det; using the cofactors (times the sign of det) gives
  // the same direction after normalising without dividing by a possibly tiny determinant.
  const Mat3& m = xf.linear;
  const float det = m.determinant();
  const float sign = det < 0.0f ? -1.0f : 1.0f;
  const Vec3 c0 = cross(m.row[1], m.row[2]) * sign;
  const Vec3 c1 = cross(m.row[2], m.row[0]) * sign;
  const Vec3 c2 = cross(m.row[0], m.row[1]) * sign;
  for (Vec3& n : mesh.normals) {
    const Vec3 t(dot(c0, n), dot(c1, n), dot(c2, n));
    n = safeNormalize(t, Vec3(0.0f));  // a zero normal stays zero (falls back to ng when shading)
  }
  // A mirroring transform reverses the winding; swap two corners so ng keeps its side.
  if (det < 0.0f)
    for (auto& tri : mesh.indices) std::swap(tri[1], tri[2]);
}

std::string validateMesh(const TriangleMesh& mesh) {
  std::ostringstream msg;
  const size_t nv = mesh.positions.size();
  if (!mesh.normals.empty() && mesh.normals.size() != nv) {
    msg << "has " << mesh.normals.size() << " normals for " << nv << " vertices (need one per vertex or none)";
    return msg.str();
  }
  if (!mesh.uvs.empty() && mesh.uvs.size() != nv) {
    msg << "has " << mesh.uvs.size() << " uvs for " << nv << " vertices (need one per vertex or none)";
    return msg.str();
  }
  for (size_t i = 0; i < nv; ++i) {
    if (!isFinite(mesh.positions[i])) {
      msg << "vertex " << i << " has a non-finite position";
      return msg.str();
    }
  }
  for (size_t i = 0; i < mesh.normals.size(); ++i) {
    if (!isFinite(mesh.normals[i])) {
      msg << "normal " << i << " is not finite";
      return msg.str();
    }
  }
  for (size_t i = 0; i < mesh.uvs.size(); ++i) {
    if (!std::isfinite(mesh.uvs[i].x) || !std::isfinite(mesh.uvs[i].y)) {
      msg << "uv " << i << " is not finite";
      return msg.str();
    }
  }
  for (size_t t = 0; t < mesh.indices.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      if (mesh.indices[t][k] >= nv) {
        msg << "index " << mesh.indices[t][k] << " of triangle " << t << " is out of range (" << nv << " vertices)";
        return msg.str();
      }
    }
  }
  return {};
}

}  // namespace specula
