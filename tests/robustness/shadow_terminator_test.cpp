// The shadow terminator: an 80-face icosphere with interpolated normals under a point light must
// shade like the analytic sphere it approximates, also where the light grazes it. Before the fix the
// light was cut off wherever a facet turned away from it although the interpolated normal still
// faced it (a shadow ray from the flat facet towards it starts below the smooth surface and meets the
// mesh): the terminator came too early, in facet-shaped steps. Now the shadow ray of a smooth mesh
// starts from the hit lifted towards the smooth surface (core/geometry/triangle_mesh.cpp,
// liftTowardsSmoothSurface) and decides alone (Integrator::direct).
//
// The scene: a grey Lambertian unit sphere at the origin seen from +z, lit by a point light from
// the side (so the terminator runs across the middle of the image), once as a `sphere` and once as
// the icosphere inscribed in it (vertices on the sphere, normals radial).
//
// The band compared: pixels whose centre ray meets the analytic sphere where its cosine to the light
// is in (0, 0.3] (72.5 to 90 degrees from the light), and whose four corners meet both shapes.
//
// The bound. At a pixel centre the exact radiance of each shape is known in closed form (computed
// here in long double, sharing nothing with the engine): the sphere's E_s = rho/pi I cos_s / d_s^2,
// and the icosphere's E_m the same with the interpolated normal at the facet's hit (a convex mesh
// whose shading normal faces the light is lit: nothing of it lies between). The renders R differ
// from these by pixel filtering, measured on the sphere as f = mean|R_s - E_s| / mean E_s over the
// band. So, all relative to mean E_s over the band,
//   mean|R_m - R_s| <= g + f + mean|R_m - E_m|,  g = mean|E_m - E_s| (the facets' own difference),
// and a correct terminator leaves mean|R_m - E_m| at the filtering error f plus the method's residual:
// the lifted point lies on the blend of the corners' tangent planes, below the sphere, so a few of
// its shadow rays still meet the mesh. That residual is allowed kResidual = 1% of the band. Hence:
//   the mesh against its closed form:  mean|R_m - E_m| <  f + kResidual,
//   the mesh against the sphere:       mean|R_m - R_s| <  g + 2 f + kResidual,
// and no pixel of the band whose icosphere closed form is clearly lit (E_m >= 0.2 of the band's
// largest) renders below half of it.
// Measured (docs/robustness.md): 0.43% and 5.6% against bounds of 1.14% and 7.0%; with the fix
// switched off 16.5% and 20.1%, with 389 lit pixels dark.
//
// A flat-shaded mesh (no normals) renders exactly as before: its lift is zero, so its shadow rays
// start where they did (Integrator::setShadowOrigin); the unit test of triangleSurface checks the
// zero lift.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "support/robustness_scenes.h"

namespace specula::test {
namespace {

constexpr int kSize = 160;
constexpr int kSpp = 16;
constexpr float kRho = 0.8f;
constexpr float kIntensity = 150.0f;
constexpr double kBandCos = 0.3;
constexpr double kResidual = 0.01;

const LV kCamera(0, 0, 6);
const LV kLight(6, 2.5, 1.5);

SceneDesc terminatorScene(bool mesh) {
  SceneDesc s = baseScene(kSize, kSize);
  s.render.spp = kSpp;
  s.render.sampler = SamplerType::Stratified;
  s.camera.position = toF(kCamera);
  s.camera.lookAt = {0, 0, 0};
  s.camera.up = {0, 1, 0};
  s.camera.fovDeg = 24;
  const int grey = addMaterial(s, diffuse(kRho));
  if (mesh) {
    TriangleMesh m = icosphereMesh({0, 0, 0}, 1.0f, 1);
    for (const Vec3& p : m.positions) m.normals.push_back(normalize(p));
    s.objects.push_back({MeshDesc{m}, grey});
  } else {
    addSphere(s, {0, 0, 0}, 1.0f, grey);
  }
  s.lights.push_back(PointLightDesc{toF(kLight), Color(kIntensity)});
  return s;
}

// The camera ray through film position (px, py), in long double (Camera's construction).
LV cameraDirection(double px, double py) {
  const LV forward = normalizeL(LV(0, 0, 0) - kCamera);
  const LV right = normalizeL(crossL(forward, LV(0, 1, 0)));
  const LV up = crossL(right, forward);
  const LD half = std::tan(0.5L * 24 * 3.14159265358979323846L / 180);
  const LD sx = (2 * px / kSize - 1) * half, sy = (1 - 2 * py / kSize) * half;
  return normalizeL(forward + right * sx + up * sy);
}

// Exact radiance of a Lambertian point with unit normal n at p under the point light.
LD lambert(LV p, LV n) {
  const LV toLight = kLight - p;
  const LD d2 = dotL(toLight, toLight);
  const LD c = dotL(n, toLight) / std::sqrt(d2);
  return c > 0 ? LD(kRho) / 3.14159265358979323846L * kIntensity * c / d2 : 0;
}

struct Hit {
  bool hit = false;
  LV p, n;
};

// Mean of the channels (the scene is grey).
LD grey(Color c) { return (LD(c.x) + c.y + c.z) / 3; }

Hit hitSphere(LV d) {
  LD t0, t1;
  Hit h;
  if (!sphereRootsL(kCamera, d, LV(0, 0, 0), 1, t0, t1) || t0 <= 0) return h;
  h.hit = true;
  h.p = kCamera + d * t0;
  h.n = normalizeL(h.p);
  return h;
}

// Closest hit on the mesh (Moller-Trumbore in long double), with its interpolated unit normal.
Hit hitMesh(const TriangleMesh& m, LV d) {
  Hit h;
  LD best = INFINITY;
  for (const auto& tri : m.indices) {
    const LV p0(m.positions[tri[0]]), p1(m.positions[tri[1]]), p2(m.positions[tri[2]]);
    const LV e1 = p1 - p0, e2 = p2 - p0, q = crossL(d, e2);
    const LD det = dotL(e1, q);
    if (std::fabs(det) < 1e-18L) continue;
    const LV s = kCamera - p0;
    const LD u = dotL(s, q) / det;
    const LV r = crossL(s, e1);
    const LD v = dotL(d, r) / det;
    const LD t = dotL(e2, r) / det;
    if (u < 0 || v < 0 || u + v > 1 || t <= 0 || t >= best) continue;
    best = t;
    h.hit = true;
    h.p = kCamera + d * t;
    const LV n = LV(m.normals[tri[0]]) * (1 - u - v) + LV(m.normals[tri[1]]) * u + LV(m.normals[tri[2]]) * v;
    h.n = normalizeL(n);
  }
  return h;
}

TEST(ShadowTerminator, IcosphereShadesLikeTheSphereAcrossTheTerminator) {
  const SceneDesc meshScene = terminatorScene(true);
  const TriangleMesh& mesh = std::get<MeshDesc>(meshScene.objects[0].shape).mesh;
  const FloatImage sphereImg = renderScene(terminatorScene(false));
  const FloatImage meshImg = renderScene(meshScene);

  LD sumEs = 0, sumGeo = 0, sumFilter = 0, sumOwn = 0, sumDiff = 0, maxEm = 0;
  int band = 0;
  struct Px { LD em, rm; };
  std::vector<Px> pixels;
  for (int y = 0; y < kSize; ++y) {
    for (int x = 0; x < kSize; ++x) {
      const LV d = cameraDirection(x + 0.5, y + 0.5);
      const Hit s = hitSphere(d), m = hitMesh(mesh, d);
      if (!s.hit || !m.hit) continue;
      const LD cosS = dotL(s.n, normalizeL(kLight - s.p));
      if (cosS <= 0 || cosS > kBandCos) continue;
      bool inside = true;
      for (int c = 0; c < 4 && inside; ++c)
        inside = hitMesh(mesh, cameraDirection(x + (c & 1), y + (c >> 1))).hit;
      if (!inside) continue;
      const LD es = lambert(s.p, s.n), em = lambert(m.p, m.n);
      const LD rs = grey(sphereImg.at(x, y)), rm = grey(meshImg.at(x, y));
      sumEs += es;
      sumGeo += std::fabs(em - es);
      sumFilter += std::fabs(rs - es);
      sumOwn += std::fabs(rm - em);
      sumDiff += std::fabs(rm - rs);
      maxEm = std::max(maxEm, em);
      pixels.push_back({em, rm});
      ++band;
    }
  }
  ASSERT_GT(band, 300);
  const double g = double(sumGeo / sumEs), f = double(sumFilter / sumEs);
  const double own = double(sumOwn / sumEs), diff = double(sumDiff / sumEs);
  int dark = 0;
  for (const Px& p : pixels) dark += (p.em >= 0.2L * maxEm && p.rm < 0.5L * p.em) ? 1 : 0;
  std::printf("terminator band: %d pixels; filtering f %.4f, geometry g %.4f; icosphere vs its closed form %.4f"
              " (bound %.4f), vs the sphere %.4f (bound %.4f); lit pixels dark: %d\n",
              band, f, g, own, f + kResidual, diff, g + 2 * f + kResidual, dark);
  EXPECT_LT(f, 0.01) << "the sphere itself is off its closed form: the bound's premise fails";
  EXPECT_LT(own, f + kResidual);
  EXPECT_LT(diff, g + 2 * f + kResidual);
  EXPECT_EQ(dark, 0);
}

}  // namespace
}  // namespace specula::test
