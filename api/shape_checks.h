#pragma once
// Geometric sanity checks shared by objects, lights and the camera, done in double precision.
#include "api/json_reader.h"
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

// Largest coordinate magnitude a ray origin may have: Embree traces nothing beyond FLT_LARGE.
constexpr double kMaxRayCoordinate = 1.8e18;

// `corner`, `edge_u`, `edge_v` of a rectangle or area light: edges nonzero and not parallel
// (a zero-area parallelogram is an error at edge_v). False after reporting.
bool readParallelogram(ObjectReader& r, Vec3& corner, Vec3& edgeU, Vec3& edgeV);

}  // namespace specula::api
