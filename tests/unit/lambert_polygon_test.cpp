// clippedCosineIntegral (core/shading/lambert_polygon.h) against answers it shares no code with: the
// classic form factor of a rectangle to a point below its corner, the far-field limit, and a
// long-double midpoint quadrature over the light's area for random lights, points and normals,
// including lights the point's horizon cuts.
#include <gtest/gtest.h>

#include <cmath>

#include "core/shading/lambert_polygon.h"
#include "support/long_double.h"

namespace specula {
namespace {

using test::LD;
using test::LV;

constexpr LD kPi = 3.14159265358979323846L;

// The integral of max(0, n . w) dw over the parallelogram c + [0,1] eu + [0,1] ev seen from x, as
// the area integral of max(0, n . d) |N . d| / |d|^4 (d = y - x, N = eu x ev / |eu x ev|), by the
// midpoint rule on k x k cells.
LD quadrature(LV c, LV eu, LV ev, LV x, LV n, int k) {
  const LV cr = test::crossL(eu, ev);
  const LD area = test::lengthL(cr);
  const LV N = cr * (1 / area);
  LD sum = 0;
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j) {
      const LV d = c + eu * ((i + 0.5L) / k) + ev * ((j + 0.5L) / k) - x;
      const LD d2 = test::dotL(d, d);
      const LD cosX = test::dotL(n, d);
      if (cosX > 0) sum += cosX * std::fabs(test::dotL(N, d)) / (d2 * d2);
    }
  return sum * area / (LD(k) * k);
}

double integral(LV c, LV eu, LV ev, LV x, LV n) {
  auto D = [](LV v) { return DVec3(double(v.x), double(v.y), double(v.z)); };
  const DVec3 corners[4] = {D(c), D(c + eu), D(c + eu + ev), D(c + ev)};
  return clippedCosineIntegral(corners, 4, D(x), D(n));
}

TEST(LambertPolygon, RectangleAboveACornerMatchesTheClassicFormFactor) {
  // A rectangle a x b parallel to the receiver at height 1, one corner straight above x:
  // F = 1/(2 pi) [a/sqrt(1+a^2) atan(b/sqrt(1+a^2)) + b/sqrt(1+b^2) atan(a/sqrt(1+b^2))],
  // and the cosine integral is pi F.
  for (LD a : {0.1L, 0.5L, 1.0L, 3.0L, 20.0L})
    for (LD b : {0.2L, 1.0L, 7.0L}) {
      const LD sa = std::sqrt(1 + a * a), sb = std::sqrt(1 + b * b);
      const LD f = (a / sa * std::atan(b / sa) + b / sb * std::atan(a / sb)) / (2 * kPi);
      const double got = integral(LV(0, 1, 0), LV(a, 0, 0), LV(0, 0, b), LV(0, 0, 0), LV(0, 1, 0));
      EXPECT_NEAR(got, double(kPi * f), 1e-12 * double(kPi * f) + 1e-15) << a << " x " << b;
    }
}

TEST(LambertPolygon, SmallFarLightIsItsAreaTimesTheCosines) {
  // A 1e-3 square 10 away along a direction 60 degrees off the normal, facing x at 30 degrees:
  // A cos_x cos_l / d^2 to second order in its size.
  const LD d = 10, s = 1e-3L;
  const LV dir(std::sin(kPi / 3), std::cos(kPi / 3), 0);
  const LV centre = dir * d;
  // The light's normal at 30 degrees to -dir, in the plane of dir and z.
  const LV nl = test::normalizeL(dir * -std::cos(kPi / 6) + LV(0, 0, 1) * std::sin(kPi / 6));
  const LV eu = test::normalizeL(test::crossL(nl, LV(0, 0, 1))) * s;
  const LV ev = test::crossL(nl, eu);
  const double got = integral(centre - eu * 0.5L - ev * 0.5L, eu, ev, LV(0, 0, 0), LV(0, 1, 0));
  const LD expected = s * s * std::cos(kPi / 3) * std::cos(kPi / 6) / (d * d);
  EXPECT_NEAR(got, double(expected), 1e-6 * double(expected));
}

TEST(LambertPolygon, LightBelowTheHorizonGivesNothing) {
  EXPECT_EQ(integral(LV(-1, -2, -1), LV(2, 0, 0), LV(0, 0, 2), LV(0, 0, 0), LV(0, 1, 0)), 0.0);
  // Edge on the horizon, the rest below.
  EXPECT_EQ(integral(LV(-1, 0, 1), LV(2, 0, 0), LV(0, -1, 0), LV(0, 0, 0), LV(0, 1, 0)), 0.0);
}

TEST(LambertPolygon, RandomLightsMatchQuadratureAlsoWhereTheHorizonCutsThem) {
  test::Rng rng(580);
  int cut = 0;
  for (int i = 0; i < 40;) {
    const LV x(rng.uni(-1, 1), rng.uni(-1, 1), rng.uni(-1, 1));
    const LV n = rng.dir();
    const LV c = x + rng.dir() * rng.uni(1.5, 4);
    const LV eu(rng.uni(-1, 1), rng.uni(-1, 1), rng.uni(-1, 1));
    const LV ev(rng.uni(-1, 1), rng.uni(-1, 1), rng.uni(-1, 1));
    // Keep the light's plane at least 0.7 from x, so that the quadrature's cells (at most 1/300 of
    // an edge) stay small against the distance.
    if (std::fabs(test::dotL(test::normalizeL(test::crossL(eu, ev)), c - x)) < 0.7L) continue;
    ++i;
    bool above = false, below = false;
    for (LV corner : {c, c + eu, c + eu + ev, c + ev}) (test::dotL(n, corner - x) > 0 ? above : below) = true;
    cut += above && below;
    const LD ref = quadrature(c, eu, ev, x, n, 600);
    const double got = integral(c, eu, ev, x, n);
    EXPECT_NEAR(got, double(ref), 2e-5 * double(ref) + 1e-9) << "case " << i;
  }
  EXPECT_GE(cut, 8) << "too few cases straddle the horizon to test the clipping";
}

}  // namespace
}  // namespace specula
