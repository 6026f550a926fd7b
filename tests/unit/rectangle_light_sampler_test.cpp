// Area-light sampling against closed forms: the spherical rectangle's solid angle (Van Oosterom
// and Strackee), uniformity of the samples in solid angle (each sub-rectangle receives its share
// Omega_cell / Omega), and both strategies converging to Lambert's polygon irradiance.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "core/shading/rectangle_light_sampler.h"
#include "support/closed_forms.h"
#include "support/long_double.h"

namespace specula {
namespace {

using test::LD;
using test::LV;

// Solid angle of triangle (a, b, c) seen from the origin (Van Oosterom & Strackee 1983).
double triangleSolidAngle(LV a, LV b, LV c) {
  const LD num = std::fabs(dotL(a, crossL(b, c)));
  const LD la = lengthL(a), lb = lengthL(b), lc = lengthL(c);
  const LD den = la * lb * lc + dotL(a, b) * lc + dotL(a, c) * lb + dotL(b, c) * la;
  const LD omega = 2 * std::atan2(num, den);
  return double(omega < 0 ? omega + 2 * M_PI : omega);
}

double rectSolidAngle(Vec3 corner, Vec3 eu, Vec3 ev, Vec3 x) {
  const LV o(x), a = LV(corner) - o, b = LV(corner + eu) - o, c = LV(corner + eu + ev) - o, d = LV(corner + ev) - o;
  return triangleSolidAngle(a, b, c) + triangleSolidAngle(a, c, d);
}

// A 2 x 1 light at height 3; edge_u x edge_v = (0, -2, 0): it emits downwards.
const Rectangle kLight({-1.0f, 3.0f, -0.5f}, {2.0f, 0, 0}, {0, 0, 1.0f});

TEST(RectangleLightSamplerTest, SolidAngleMatchesTheClosedForm) {
  ASSERT_LT(kLight.normal().y, 0.0f);  // edge_u x edge_v points down: emits towards y < 3
  for (Vec3 x : {Vec3(0, 0, 0), Vec3(0.9f, 2.5f, 0.3f), Vec3(-3, -1, 4), Vec3(0.2f, 2.99f, 0.0f)}) {
    const RectangleLightSampler s(kLight, false, x, LightSampling::SolidAngle);
    ASSERT_TRUE(s.lit());
    ASSERT_TRUE(s.usesSolidAngle());
    const double ref = rectSolidAngle(kLight.corner(), kLight.edgeU(), kLight.edgeV(), x);
    EXPECT_NEAR(s.solidAngle(), ref, 1e-9 * std::max(1.0, ref)) << x.x << "," << x.y << "," << x.z;
  }
}

TEST(RectangleLightSamplerTest, SamplesAreUniformInSolidAngle) {
  const Vec3 x(0.7f, 1.2f, -0.2f);
  const RectangleLightSampler s(kLight, false, x, LightSampling::SolidAngle);
  const double omega = s.solidAngle();
  constexpr int G = 4, N = 200000;
  std::vector<int> counts(G * G, 0);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> U(0.0f, 0.99999994f);
  for (int i = 0; i < N; ++i) {
    Vec3 y, wi;
    float w;
    ASSERT_TRUE(s.sample({U(rng), U(rng)}, y, wi, w));
    EXPECT_FLOAT_EQ(w, float(omega));
    const float a = (y.x - kLight.corner().x) / 2.0f, b = (y.z - kLight.corner().z) / 1.0f;
    ASSERT_NEAR(y.y, 3.0f, 1e-5f);
    ASSERT_GE(a, -1e-5f);
    ASSERT_LE(a, 1 + 1e-5f);
    ASSERT_GE(b, -1e-5f);
    ASSERT_LE(b, 1 + 1e-5f);
    counts[std::min(G - 1, int(a * G)) + G * std::min(G - 1, int(b * G))]++;
  }
  // pdf = 1/Omega: every cell gets Omega_cell / Omega of the samples (and the pdf integrates to 1).
  double total = 0;
  for (int j = 0; j < G; ++j)
    for (int i = 0; i < G; ++i) {
      const Vec3 c = kLight.corner() + kLight.edgeU() * (float(i) / G) + kLight.edgeV() * (float(j) / G);
      const double share = rectSolidAngle(c, kLight.edgeU() / float(G), kLight.edgeV() / float(G), x) / omega;
      total += share;
      const double got = double(counts[i + G * j]) / N;
      EXPECT_NEAR(got, share, 5 * std::sqrt(share / N)) << i << "," << j;
    }
  EXPECT_NEAR(total, 1.0, 1e-9);
}

double estimateIrradiance(LightSampling strategy, Vec3 x, int n, uint32_t seed) {
  const RectangleLightSampler s(kLight, false, x, strategy);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> U(0.0f, 0.99999994f);
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    Vec3 y, wi;
    float w;
    if (!s.sample({U(rng), U(rng)}, y, wi, w)) continue;
    // The sampler's own direction to y, checked against y (the integrator uses it as it is).
    EXPECT_LT(length(wi - normalize(y - x)), 1e-6f);
    sum += std::max(0.0f, wi.y) * w;  // receiver normal +y, L = 1
  }
  return sum / n;
}

TEST(RectangleLightSamplerTest, BothStrategiesConvergeToLambertAndSolidAngleHasLessVariance) {
  const Vec3 x(0.4f, 2.0f, 0.1f);  // close to the light: area sampling's 1/d^2 varies a lot
  const std::vector<Vec3> poly = {kLight.corner(), kLight.corner() + kLight.edgeU(),
                                  kLight.corner() + kLight.edgeU() + kLight.edgeV(), kLight.corner() + kLight.edgeV()};
  const double ref = test::polygonIrradiance(poly, x, {0, 1, 0}, 1.0);
  EXPECT_NEAR(estimateIrradiance(LightSampling::SolidAngle, x, 400000, 1), ref, 2e-3 * ref);
  EXPECT_NEAR(estimateIrradiance(LightSampling::Area, x, 400000, 2), ref, 5e-3 * ref);
  double seSolid = 0, seArea = 0;
  for (uint32_t t = 0; t < 200; ++t) {
    seSolid += std::pow(estimateIrradiance(LightSampling::SolidAngle, x, 16, 100 + t) - ref, 2);
    seArea += std::pow(estimateIrradiance(LightSampling::Area, x, 16, 900 + t) - ref, 2);
  }
  EXPECT_LT(seSolid, seArea / 4);
}

// The sample map is the inverse of the solid-angle CDF: for the point y drawn from u, the part of
// the rectangle left of y (along edge_u) subtends u.x of the solid angle, and within the strip
// through y the part below it (along edge_v) holds u.y of the strip's projected extent. Checked in
// long double with the closed form Omega([a,b] x [c,d]) = F(b,d) - F(a,d) - F(b,c) + F(a,c),
// F(x,y) = atan(x y / (z sqrt(x^2 + y^2 + z^2))), over random lights, points and u, for solid
// angles from 1e-3 sr (double-precision path) to nearly 2 pi (single-precision path), less the
// rounding of y to float.
long double cornerF(long double x, long double y, long double z) {
  return std::atan(x * y / (z * std::sqrt(x * x + y * y + z * z)));
}

TEST(RectangleLightSamplerTest, SamplesInvertTheSolidAngleCdf) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> U(0.0f, 0.99999994f), S(0.2f, 3.0f), P(-4.0f, 4.0f), H(0.01f, 60.0f);
  double worst[2] = {0, 0};  // by path: [0] Omega < 0.05 (double), [1] Omega >= 0.05 (float)
  int configs[2] = {0, 0};
  for (int c = 0; c < 20000; ++c) {
    const float lu = S(rng), lv = S(rng), h = H(rng);
    const Rectangle light({-0.5f * lu, h, -0.5f * lv}, {lu, 0, 0}, {0, 0, lv});  // emits to -y
    const Vec3 x(P(rng), 0.0f, P(rng));
    const RectangleLightSampler s(light, true, x, LightSampling::SolidAngle);
    if (!s.usesSolidAngle()) continue;
    const int path = s.solidAngle() >= 0.05 ? 1 : 0;
    ++configs[path];
    // Local frame: u along +x, v along +z, the light at height z = h above x.
    const long double x0 = light.corner().x - x.x, y0 = light.corner().z - x.z, z = h;
    const long double x1 = x0 + lu, y1 = y0 + lv;
    const long double omega = cornerF(x1, y1, z) - cornerF(x0, y1, z) - cornerF(x1, y0, z) + cornerF(x0, y0, z);
    for (int k = 0; k < 8; ++k) {
      const Vec2 u(U(rng), U(rng));
      Vec3 y, wi;
      float w;
      ASSERT_TRUE(s.sample(u, y, wi, w));
      const long double xs = std::clamp<long double>((long double)y.x - x.x, x0, x1);
      const long double ys = std::clamp<long double>((long double)y.z - x.z, y0, y1);
      const long double left = cornerF(xs, y1, z) - cornerF(x0, y1, z) - cornerF(xs, y0, z) + cornerF(x0, y0, z);
      const long double d = std::sqrt(xs * xs + z * z);
      auto hgt = [&](long double t) { return t / std::sqrt(d * d + t * t); };
      const long double below = (hgt(ys) - hgt(y0)) / (hgt(y1) - hgt(y0));
      // y is rounded to float: allow for its rounding, relative to the light's size.
      const long double slack = 4e-7L * (std::fabs(x.x) + std::fabs(x.z) + h + lu + lv) / std::min(lu, lv);
      const double err = double(std::max(std::fabs(left / omega - u.x), std::fabs(below - u.y)) - slack);
      worst[path] = std::max(worst[path], err);
    }
  }
  ASSERT_GT(configs[0], 100);
  ASSERT_GT(configs[1], 100);
  // Measured: 3e-7 and 1.6e-5; a stratum of 4096 samples along one axis is 2.4e-4 wide.
  EXPECT_LT(worst[0], 2e-6) << "double path, " << configs[0] << " configurations";
  EXPECT_LT(worst[1], 6e-5) << "float path, " << configs[1] << " configurations";
  std::printf("worst CDF error: double path %.2e (%d), float path %.2e (%d)\n", worst[0], configs[0], worst[1], configs[1]);
}

TEST(RectangleLightSamplerTest, FallbacksAndSides) {
  // Behind a one-sided light: nothing; two-sided: lit.
  EXPECT_FALSE(RectangleLightSampler(kLight, false, {0, 5, 0}, LightSampling::SolidAngle).lit());
  EXPECT_TRUE(RectangleLightSampler(kLight, true, {0, 5, 0}, LightSampling::SolidAngle).lit());
  // In the light's plane: no light either way.
  EXPECT_FALSE(RectangleLightSampler(kLight, true, {5, 3, 0}, LightSampling::SolidAngle).lit());
  // Far away (tiny solid angle) and non-rectangular parallelograms: area sampling.
  EXPECT_FALSE(RectangleLightSampler(kLight, false, {0, -200, 0}, LightSampling::SolidAngle).usesSolidAngle());
  const Rectangle skew({-1, 3, -0.5f}, {2, 0, 0}, {0.5f, 0, 1});
  EXPECT_FALSE(RectangleLightSampler(skew, false, {0, 0, 0}, LightSampling::SolidAngle).usesSolidAngle());
  EXPECT_FALSE(RectangleLightSampler(kLight, false, {0, 0, 0}, LightSampling::Area).usesSolidAngle());
  // A zero-area light is never lit and never produces a NaN weight.
  const Rectangle zero({0, 3, 0}, {1, 0, 0}, {2, 0, 0});
  EXPECT_FALSE(RectangleLightSampler(zero, true, {0, 0, 0}, LightSampling::SolidAngle).lit());
}

}  // namespace
}  // namespace specula
