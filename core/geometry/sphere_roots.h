#pragma once
// The stable quadratic of a ray against a sphere centred at the origin, in double
// (docs/numerics.md, "Sphere"): Sphere solves it around its centre, Ellipsoid in the frame where it
// is the unit sphere.
#include <cmath>
#include <utility>

namespace specula {

inline double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// Roots t0 <= t1 of |f + t d| = r. The discriminant comes from the perpendicular distance outside
// (no b'^2 - a c cancellation near the silhouette) and from b'^2 - a c inside (a sum of two
// non-negative terms: a ray from inside always hits). False if the line misses or a root is not
// finite. Inline: it is on every sphere and ellipsoid test.
inline bool sphereRoots(const double f[3], const double d[3], double r, double& t0, double& t1) {
  const double a = dot3(d, d);
  if (!(a > 0.0) || !std::isfinite(a)) return false;
  const double bp = dot3(f, d);
  const double c = dot3(f, f) - r * r;
  double disc;
  if (c < 0.0) {
    disc = bp * bp - a * c;
  } else {
    const double k = bp / a;
    const double perp[3] = {f[0] - k * d[0], f[1] - k * d[1], f[2] - k * d[2]};
    const double len = std::sqrt(dot3(perp, perp));
    disc = a * (r - len) * (r + len);
  }
  if (!(disc >= 0.0) || !std::isfinite(disc)) return false;
  const double q = -(bp + std::copysign(std::sqrt(disc), bp));
  t0 = q / a;
  t1 = (q != 0.0) ? c / q : t0;
  if (t0 > t1) std::swap(t0, t1);
  return std::isfinite(t0) && std::isfinite(t1);
}


}  // namespace specula
