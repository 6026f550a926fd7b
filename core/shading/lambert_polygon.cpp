#include "core/shading/lambert_polygon.h"

#include <cmath>

namespace specula {

double clippedCosineIntegral(const DVec3* corners, int count, DVec3 x, DVec3 n) {
  // Corners relative to x, clipped against n . u >= 0 (Sutherland-Hodgman against one plane: a
  // convex polygon of k corners gives at most k + 1).
  constexpr int kMax = 9;
  if (count > kMax - 1) return 0;  // beyond the header's limit of 8 corners
  DVec3 u[kMax];
  int m = 0;
  for (int i = 0; i < count; ++i) {
    const DVec3 a = corners[i] - x, b = corners[(i + 1) % count] - x;
    const double ha = dot(n, a), hb = dot(n, b);
    if (ha >= 0) u[m++] = a;
    if ((ha >= 0) != (hb >= 0)) {  // the edge crosses the plane: keep where it does
      const double t = ha / (ha - hb);
      DVec3 c = a + (b - a) * t;
      const double h = dot(n, c);
      c = c - n * h;  // exactly on the plane up to rounding, never below it by more
      u[m++] = c;
    }
  }
  if (m < 3) return 0;
  double sum = 0;
  for (int i = 0; i < m; ++i) {
    const DVec3 a = u[i], b = u[(i + 1) % m];
    const DVec3 c = cross(a, b);
    const double cl = std::sqrt(dot(c, c));
    if (!(cl > 0)) continue;  // coincident or collinear corners (an edge seen end on) add nothing
    sum += std::atan2(cl, dot(a, b)) * dot(n, c) / cl;
  }
  return 0.5 * std::fabs(sum);
}

}  // namespace specula
