#include "api/shape_checks.h"

#include <cmath>

#include "api/json_values.h"

namespace specula::api {
namespace {

struct D3 {
  double x, y, z;
};
D3 toDouble(Vec3 v) { return {v.x, v.y, v.z}; }
double dotD(D3 a, D3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
D3 crossD(D3 a, D3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }

}  // namespace

bool nearlyParallel(Vec3 a, Vec3 b, double sinTolerance) {
  const D3 da = toDouble(a), db = toDouble(b);
  const D3 c = crossD(da, db);
  return dotD(c, c) <= sinTolerance * sinTolerance * dotD(da, da) * dotD(db, db);
}

double cosineBetween(Vec3 a, Vec3 b) {
  const D3 da = toDouble(a), db = toDouble(b);
  const double denom = std::sqrt(dotD(da, da) * dotD(db, db));
  return denom > 0 ? dotD(da, db) / denom : 0.0;
}

Vec3 normalisableDirection(Vec3 v) {
  const float l2 = dot(v, v);
  if (l2 >= 1e-30f && l2 <= 1e30f) return v;
  const float m = maxComponent(abs(v));
  if (!(m > 0.0f) || !std::isfinite(m)) return v;
  int e = 0;
  std::frexp(m, &e);  // m = f 2^e, f in [0.5, 1)
  return Vec3(std::ldexp(v.x, 1 - e), std::ldexp(v.y, 1 - e), std::ldexp(v.z, 1 - e));
}

bool nearlyOrthogonal(Vec3 a, Vec3 b, double cosTolerance) {
  return std::fabs(cosineBetween(a, b)) <= cosTolerance;
}

bool readParallelogram(ObjectReader& r, Vec3& corner, Vec3& edgeU, Vec3& edgeV) {
  std::optional<Vec3> c, u, v;
  if (auto n = r.require("corner")) c = readVec3(*n);
  if (auto n = r.require("edge_u")) u = readNonzeroVec3(*n);
  auto vNode = r.require("edge_v");
  if (vNode) v = readNonzeroVec3(*vNode);
  if (!c || !u || !v) return false;
  if (nearlyParallel(*u, *v)) {
    vNode->fail("must not be parallel to edge_u (the parallelogram would have zero area), got " +
                describeJson(vNode->value()));
    return false;
  }
  corner = *c;
  edgeU = *u;
  edgeV = *v;
  return true;
}

}  // namespace specula::api
