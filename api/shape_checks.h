#pragma once
// Geometric sanity checks shared by objects, lights and the camera, done in double precision.
#include "api/json_reader.h"
#include "core/math/dvec.h"
#include "core/math/vec.h"

namespace specula::api {

// sin of the angle between a and b <= sinTolerance (also true when either is zero).
bool nearlyParallel(Vec3 a, Vec3 b, double sinTolerance = 1e-6);
// |cos| of the angle between a and b <= cosTolerance.
bool nearlyOrthogonal(Vec3 a, Vec3 b, double cosTolerance = 1e-4);
double cosineBetween(Vec3 a, Vec3 b);

// A direction the core can normalise in float. It does so as v / sqrt(v.v), where v.v under- or
// overflows for components below ~1e-19 or above ~1e19 (a light direction of 1e-30 became 0/0 = NaN
// in every lit pixel, and NaN rays abort Embree). Such a v is scaled by a power of two (exact: the
// direction is unchanged to the bit) so that its largest component is in [1, 2); any other v is
// returned exactly as given.
Vec3 normalisableDirection(Vec3 v);

// A position of the scene (3 finite numbers, any magnitude), returned relative to `origin` (the
// camera position): subtracted in double, rounded once. The renderer keeps the scene in camera-
// relative single precision, so the difference must be within float range on every axis
// (|p - origin| <= 3.4e38); else it is an error at the node.
std::optional<Vec3> readPoint(const JsonNode& node, DVec3 origin);
// The same bound for a difference already taken.
bool withinFloatRange(DVec3 relative);
extern const char* const kPointRangeRule;  // "within single-precision range of the camera position ..."

// `corner`, `edge_u`, `edge_v` of a rectangle or area light: edges nonzero and not parallel
// (a zero-area parallelogram is an error at edge_v); the corner relative to `origin` as readPoint.
// False after reporting.
bool readParallelogram(ObjectReader& r, DVec3 origin, Vec3& corner, Vec3& edgeU, Vec3& edgeV);

}  // namespace specula::api
