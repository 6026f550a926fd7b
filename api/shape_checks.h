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

// `corner`, `edge_u`, `edge_v` of a rectangle or area light: edges nonzero and not parallel
// (a zero-area parallelogram is an error at edge_v). False after reporting.
bool readParallelogram(ObjectReader& r, Vec3& corner, Vec3& edgeU, Vec3& edgeV);

}  // namespace specula::api
