#include "api/shape_checks.h"

#include <cfloat>
#include <cmath>

#include "api/json_values.h"

namespace specula::api {

bool nearlyParallel(Vec3 a, Vec3 b, double sinTolerance) {
  const DVec3 da(a), db(b);
  const DVec3 c = cross(da, db);
  return dot(c, c) <= sinTolerance * sinTolerance * dot(da, da) * dot(db, db);
}

double cosineBetween(Vec3 a, Vec3 b) {
  const DVec3 da(a), db(b);
  const double denom = std::sqrt(dot(da, da) * dot(db, db));
  return denom > 0 ? dot(da, db) / denom : 0.0;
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

const char* const kPointRangeRule =
    "must be within single-precision range of the camera position (|x - camera| <= 3.4e38 on every axis)";

bool withinFloatRange(DVec3 relative) { return maxAbsComponent(relative) <= double(FLT_MAX); }  // false for nan

std::optional<Vec3> readPoint(const JsonNode& node, DVec3 origin) {
  const auto p = readDVec3(node);
  if (!p) return std::nullopt;
  const DVec3 rel = *p - origin;
  if (withinFloatRange(rel)) return rel.toFloat();
  for (int i = 0; i < 3; ++i)  // name the coordinate that is too far
    if (!(std::fabs(rel[i]) <= double(FLT_MAX)))
      node.element(size_t(i)).fail(std::string(kPointRangeRule) + ", got " + describeJson(node.value()[size_t(i)]));
  return std::nullopt;
}

bool readParallelogram(ObjectReader& r, DVec3 origin, Vec3& corner, Vec3& edgeU, Vec3& edgeV) {
  std::optional<Vec3> c, u, v;
  if (auto n = r.require("corner")) c = readPoint(*n, origin);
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
