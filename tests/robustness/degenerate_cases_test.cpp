// Case 8: degenerate and borderline inputs. Each test states the sensible answer it asserts; all
// of them also require every pixel to be finite.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "support/robustness_scenes.h"

namespace specula {
namespace {

using test::LD;
using test::LV;

// Radiance of a diffuse surface (rho) under a directional light of irradiance pi: rho max(0, n.l).
constexpr float kE = float(M_PI);

SceneDesc litScene(int w, int h, Vec3 lightDir) {
  SceneDesc d = test::baseScene(w, h);
  d.camera.up = {0, 1, 0};
  d.lights.push_back(DirectionalLightDesc{normalize(lightDir), Color(kE)});
  return d;
}

bool nearOneOf(float v, std::initializer_list<double> values, double rel) {
  for (double e : values)
    if (std::fabs(v - e) <= rel * std::max(e, 1e-3)) return true;
  return false;
}

// --------------------------------------------------------------------------------------------
// Coplanar geometry
// --------------------------------------------------------------------------------------------

TEST(DegenerateCasesTest, CoplanarSurfacesShowOneOfTheirLitValuesNeverAcne) {
  // Two overlapping rectangles and an infinite plane all in one plane (z-fighting by design), lit
  // from above. Correct answer: each pixel shows one of the surfaces, i.e. rho_i E cos / pi for one i
  // (within 1e-5); a shadow ray from one surface must not be stopped by its coplanar twin (acne would
  // be a darker value). Horizontal, and tilted with the rectangles' corners and edges rounded to
  // float (so the "same" plane differs by an ulp between surfaces).
  for (bool tilted : {false, true}) {
    SCOPED_TRACE(tilted ? "tilted" : "horizontal");
    const Vec3 n = tilted ? normalize(Vec3(1, 4, 2)) : Vec3(0, 1, 0);
    const Vec3 u = normalize(cross(n, Vec3(0, 0, 1))), v = cross(n, u);
    const Vec3 p0 = tilted ? Vec3(0.3f, 0.2f, -0.1f) : Vec3(0, 0, 0);
    const Vec3 l = normalize(n + u * 0.4f + v * 0.2f);  // towards the light
    SceneDesc d = litScene(48, 48, -l);
    d.camera.position = p0 + n * 4 + v * 1.5f;
    d.camera.lookAt = p0;
    const float rhos[3] = {0.3f, 0.5f, 0.7f};
    test::addPlane(d, p0, n, test::addMaterial(d, test::diffuse(rhos[0])));
    test::addRectangle(d, p0 - u * 1.0f - v * 1.0f, u * 1.6f, v * 1.6f, test::addMaterial(d, test::diffuse(rhos[1])));
    test::addRectangle(d, p0 - u * 0.4f - v * 0.6f, u * 1.5f, v * 1.7f, test::addMaterial(d, test::diffuse(rhos[2])));
    const FloatImage img = test::renderScene(d);
    ASSERT_EQ(test::countNonFinite(img), 0);
    const double c = dot(n, l);
    int bad = 0;
    for (int y = 0; y < 48; ++y)
      for (int x = 0; x < 48; ++x)
        if (!nearOneOf(img.at(x, y).x, {rhos[0] * c, rhos[1] * c, rhos[2] * c}, 1e-5)) ++bad;
    EXPECT_EQ(bad, 0) << "pixels that are none of the coplanar surfaces' lit values (acne)";
  }
}

// --------------------------------------------------------------------------------------------
// Touching geometry
// --------------------------------------------------------------------------------------------

// Long-double reference for spheres on the plane y = 0 under a directional light: first hit of the
// camera ray, then visibility towards the light. `ambiguous` when a silhouette (camera or shadow
// ray) passes within a relative 1e-4 of a sphere's rim, where float and exact may disagree.
struct SpheresOnPlane {
  std::vector<std::pair<LV, LD>> spheres;
  std::vector<float> rho;
  float planeRho;
  LV l;  // towards the light

  bool occluded(LV p, bool& ambiguous) const {
    for (const auto& s : spheres) {
      const LV f = p - s.first;
      const LD b = test::dotL(f, l), c = test::dotL(f, f) - s.second * s.second;
      const LD disc = b * b - c;
      if (std::fabs(disc) < 1e-4L * s.second * s.second) ambiguous = true;
      if (disc > 0 && -b + std::sqrt(disc) > 1e-6L * s.second) {
        if (c > 1e-6L * s.second * s.second) return true;  // in front of p (p outside this sphere)
      }
    }
    return false;
  }
  double radiance(const Ray& ray, bool& ambiguous) const {
    ambiguous = false;
    LD tBest = std::numeric_limits<LD>::infinity();
    LV n;
    float rhoHit = 0;
    const LV o(ray.o), d(ray.d);
    for (size_t i = 0; i < spheres.size(); ++i) {
      LD t0, t1;
      if (!test::sphereRootsL(o, d, spheres[i].first, spheres[i].second, t0, t1)) continue;
      if (t1 - t0 < 1e-2L * spheres[i].second) ambiguous = true;  // silhouette
      if (t0 > 0 && t0 < tBest) {
        tBest = t0;
        n = test::normalizeL(o + d * t0 - spheres[i].first);
        rhoHit = rho[i];
      }
    }
    if (d.y < 0) {
      const LD t = -o.y / d.y;
      if (t < tBest) {
        tBest = t;
        n = LV(0, 1, 0);
        rhoHit = planeRho;
      }
    }
    if (!std::isfinite(double(tBest))) return 0;
    const LV p = o + d * tBest;
    const LD cosL = test::dotL(n, l);
    if (cosL <= 0) return 0;
    return occluded(p, ambiguous) ? 0.0 : double(rhoHit * cosL);
  }
};

TEST(DegenerateCasesTest, TouchingSpheresAndPlaneMatchTheClosedForm) {
  // Two unit spheres touching each other at (0, 1, 0) and both resting on the plane y = 0 (touching
  // it at a point), lit from the upper left. Correct answer: rho max(0, n.l) V with V from the exact
  // geometry, at every pixel except within 1e-2 of a silhouette or 1e-4 of a shadow boundary; the
  // contact regions (crevice between the spheres, the points under them) are in shadow or unlit,
  // not speckled.
  for (float scale : {1.0f, 1e-3f, 1e3f}) {
    SCOPED_TRACE("scale " + std::to_string(scale));
    SpheresOnPlane ref;
    ref.spheres = {{LV(-1, 1, 0) * LD(scale), LD(scale)}, {LV(1, 1, 0) * LD(scale), LD(scale)}};
    ref.rho = {0.6f, 0.4f};
    ref.planeRho = 0.5f;
    const Vec3 l = normalize(Vec3(-1, 1.5f, 0.3f));
    ref.l = LV(l);
    SceneDesc d = litScene(64, 48, -l);
    d.camera.position = Vec3(0.3f, 1.6f, 5) * scale;
    d.camera.lookAt = Vec3(0, 0.8f, 0) * scale;
    test::addPlane(d, {0, 0, 0}, {0, 1, 0}, test::addMaterial(d, test::diffuse(ref.planeRho)));
    test::addSphere(d, Vec3(-1, 1, 0) * scale, scale, test::addMaterial(d, test::diffuse(ref.rho[0])));
    test::addSphere(d, Vec3(1, 1, 0) * scale, scale, test::addMaterial(d, test::diffuse(ref.rho[1])));
    const PreparedScene prepared(d);
    const FloatImage img = test::renderScene(d);
    ASSERT_EQ(test::countNonFinite(img), 0);
    int compared = 0, bad = 0;
    for (int y = 0; y < 48; ++y)
      for (int x = 0; x < 64; ++x) {
        bool ambiguous;
        const double e = ref.radiance(prepared.camera().generate(x + 0.5f, y + 0.5f), ambiguous);
        if (ambiguous) continue;
        ++compared;
        if (std::fabs(img.at(x, y).x - e) > 1e-5 + 1e-5 * e) {
          ++bad;
          ADD_FAILURE() << x << "," << y << ": " << img.at(x, y).x << " expected " << e;
        }
      }
    EXPECT_GT(compared, 64 * 48 * 3 / 4);
    EXPECT_EQ(bad, 0);
  }
}

// --------------------------------------------------------------------------------------------
// Lights on surfaces, zero-area lights
// --------------------------------------------------------------------------------------------

TEST(DegenerateCasesTest, PointLightExactlyOnAPlane) {
  // The light lies in the plane y = 0: plane points see it at cos = 0 (exactly 0: toLight.y = 0),
  // and the sphere above is lit by rho/pi I cos / d^2 unblocked (the shadow ray ends on the plane,
  // just past tmax). Correct answer: plane pixels exactly 0, sphere pixels the closed form.
  SceneDesc d = test::baseScene(48, 48);
  d.camera.position = {0, 1, 5};
  d.camera.lookAt = {0, 0.8f, 0};
  d.camera.up = {0, 1, 0};
  test::addPlane(d, {0, 0, 0}, {0, 1, 0}, test::addMaterial(d, test::diffuse(0.5f)));
  const Vec3 c(0, 1.5f, 0);
  test::addSphere(d, c, 1.0f, test::addMaterial(d, test::diffuse(0.8f)));
  const Vec3 lp(0.25f, 0, 0.5f);
  d.lights.push_back(PointLightDesc{lp, Color(3.0f)});
  const PreparedScene prepared(d);
  const FloatImage img = test::renderScene(d);
  ASSERT_EQ(test::countNonFinite(img), 0);
  int sphere = 0, plane = 0, bad = 0;
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 48; ++x) {
      const Ray r = prepared.camera().generate(x + 0.5f, y + 0.5f);
      LD t0, t1;
      const float v = img.at(x, y).x;
      if (test::sphereRootsL(LV(r.o), LV(r.d), LV(c), 1, t0, t1)) {
        if (t1 - t0 < 1e-2L) continue;
        ++sphere;
        const LV p = LV(r.o) + LV(r.d) * t0, n = test::normalizeL(p - LV(c));
        const LV to = LV(lp) - p;
        const LD d2 = test::dotL(to, to), cosS = test::dotL(n, to) / std::sqrt(d2);
        const double e = cosS > 0 ? double(0.8L / LD(M_PI) * 3 * cosS / d2) : 0.0;
        if (std::fabs(v - e) > 1e-5 * e + 1e-7) ++bad;
      } else if (r.d.y < 0) {
        ++plane;
        if (v != 0.0f) ++bad;
      }
    }
  EXPECT_GT(sphere, 200);
  EXPECT_GT(plane, 300);
  EXPECT_EQ(bad, 0);
}

SceneDesc roomWithCeilingLight(bool ceiling, bool floorLight) {
  SceneDesc d = test::baseScene(32, 32);
  d.render.lightSamples = 4;
  d.camera.position = {0, 1, 3};
  d.camera.lookAt = {0, 0.3f, 0};
  d.camera.up = {0, 1, 0};
  d.camera.fovDeg = 40;  // the ceiling (y = 2) stays out of view
  test::addPlane(d, {0, 0, 0}, {0, 1, 0}, test::addMaterial(d, test::diffuse(0.5f)));
  test::addSphere(d, {0.6f, 0.4f, 0}, 0.4f, test::addMaterial(d, test::diffuse(0.7f)));
  if (ceiling) test::addRectangle(d, {-3, 2, -3}, {0, 0, 6}, {6, 0, 0}, test::addMaterial(d, test::diffuse(0.5f)));
  // Lying on the floor, facing up; or flush with the ceiling, facing down: edge_u x edge_v = -y.
  d.lights.push_back(floorLight ? test::areaLight({-0.9f, 0, -0.4f}, {0.5f, 0, 0}, {0, 0, -0.5f}, Color(5.0f))
                                : test::areaLight({-0.5f, 2, -0.5f}, {1, 0, 0}, {0, 0, 1}, Color(5.0f)));
  return d;
}

TEST(DegenerateCasesTest, AreaLightFlushWithASurfaceIsNotBlockedByIt) {
  // Correct answer: a surface the light lies on never occludes it (shadow rays end on the light,
  // just short of the surface), so the image is the same with and without that surface wherever
  // the surface itself is not seen: same light samples, same visibility. Checked for a light flush
  // with a ceiling (the ceiling is out of view) and for a light lying on the floor, where floor and
  // light are coplanar: those pixels show either the light (radiance 5) or the floor, which the
  // light reaches at cos = 0 (black).
  {
    const FloatImage with = test::renderScene(roomWithCeilingLight(true, false));
    const FloatImage without = test::renderScene(roomWithCeilingLight(false, false));
    ASSERT_EQ(test::countNonFinite(with), 0);
    int differ = 0, lit = 0;
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 32; ++x) {
        lit += with.at(x, y).x > 0 ? 1 : 0;
        differ += std::fabs(with.at(x, y).x - without.at(x, y).x) > 1e-6f * without.at(x, y).x ? 1 : 0;
      }
    EXPECT_GT(lit, 500);
    EXPECT_EQ(differ, 0);
  }
  {
    SceneDesc withFloor = roomWithCeilingLight(false, true);
    const FloatImage img = test::renderScene(withFloor);
    ASSERT_EQ(test::countNonFinite(img), 0);
    withFloor.objects.erase(withFloor.objects.begin());  // no floor: the sphere's light is the same
    const FloatImage noFloor = test::renderScene(withFloor);
    const PreparedScene prepared(withFloor);
    int sphere = 0, bad = 0;
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 32; ++x) {
        const Ray r = prepared.camera().generate(x + 0.5f, y + 0.5f);
        LD t0, t1;
        const float v = img.at(x, y).x;
        if (test::sphereRootsL(LV(r.o), LV(r.d), LV(0.6, 0.4, 0), LD(0.4f), t0, t1)) {
          if (t1 - t0 < 1e-2L) continue;
          ++sphere;
          if (std::fabs(v - noFloor.at(x, y).x) > 1e-6f * noFloor.at(x, y).x) ++bad;
        } else if (r.d.y < 0 && !(v == 0.0f || v == 5.0f)) {
          ++bad;  // floor or light: black or the light's radiance, nothing in between
        }
      }
    EXPECT_GT(sphere, 50);
    EXPECT_EQ(bad, 0);
  }
}

TEST(DegenerateCasesTest, ZeroAreaLightEmitsNothingAndIsNeverHit) {
  // Core (a SceneDesc built directly; the loader rejects such a light, finite_pixels_test): a
  // parallelogram light with parallel, zero or subnormal edges has zero area. Correct answer: it
  // emits nothing and is never hit, so the image equals the one without it, even at radiance 1e30.
  SceneDesc d = test::baseScene(24, 24);
  d.camera.position = {0, 2, 3};
  d.camera.lookAt = {0, 0, 0};
  d.camera.up = {0, 1, 0};
  test::addPlane(d, {0, 0, 0}, {0, 1, 0}, test::addMaterial(d, test::diffuse(0.5f)));
  d.lights.push_back(PointLightDesc{{1, 2, 1}, Color(4.0f)});
  const FloatImage without = test::renderScene(d);
  for (Vec3 ev : {Vec3(2, 0, 0), Vec3(0, 0, 0), Vec3(1e-30f, 0, 0)}) {
    SceneDesc withLight = d;
    // edge_v parallel to edge_u, zero, or a subnormal sliver.
    withLight.lights.push_back(test::areaLight({-0.5f, 1, 0}, {1, 0, 0}, ev, Color(1e30f)));
    const FloatImage img = test::renderScene(withLight);
    ASSERT_EQ(test::countNonFinite(img), 0);
    for (int y = 0; y < 24; ++y)
      for (int x = 0; x < 24; ++x) EXPECT_EQ(img.at(x, y), without.at(x, y)) << x << "," << y;
  }
}

// --------------------------------------------------------------------------------------------
// Degenerate triangles, normal maps, shading normals
// --------------------------------------------------------------------------------------------

TEST(DegenerateCasesTest, DegenerateTrianglesAreNeverSeen) {
  // A quad (two triangles) plus zero-area triangles across its face: collinear, coincident, a needle
  // sliver of width 1e-30, and one whose vertex normals cancel. Correct answer: zero-area triangles
  // have no surface, so the image is the quad's alone, pixel for pixel.
  SceneDesc d = litScene(32, 32, {0.3f, -1, -0.5f});
  d.camera.position = {0, 0.5f, 3};
  d.camera.lookAt = {0, 0, 0};
  TriangleMesh quad;
  quad.positions = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
  quad.indices = {{0, 1, 2}, {0, 2, 3}};
  SceneDesc plain = d;
  test::addMesh(plain, quad, test::addMaterial(plain, test::diffuse(0.6f)));
  TriangleMesh bad = quad;
  const uint32_t b = uint32_t(bad.positions.size());
  bad.positions.insert(bad.positions.end(), {{-2, -0.5f, 0.2f}, {0, 0, 0.2f}, {2, 0.5f, 0.2f},  // collinear
                                             {0.3f, 0.3f, 0.3f}, {0.3f, 0.3f, 0.3f}, {0.3f, 0.3f, 0.3f},
                                             {-1, 0, 0.1f}, {1, 0, 0.1f}, {1, 1e-30f, 0.1f}});
  bad.indices.push_back({b, b + 1, b + 2});
  bad.indices.push_back({b + 3, b + 4, b + 5});
  bad.indices.push_back({b + 6, b + 7, b + 8});
  bad.indices.push_back({0, 2, 0});  // repeated index
  SceneDesc withBad = d;
  test::addMesh(withBad, bad, test::addMaterial(withBad, test::diffuse(0.6f)));
  const FloatImage a = test::renderScene(plain), c = test::renderScene(withBad);
  ASSERT_EQ(test::countNonFinite(c), 0);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) EXPECT_EQ(a.at(x, y), c.at(x, y)) << x << "," << y;

  // Vertex normals that cancel (n and -n) or are zero: the shading normal falls back to the
  // geometric one, so the quad shades exactly as without normals.
  TriangleMesh cancel = quad;
  cancel.normals = {{0, 0, 1}, {0, 0, -1}, {0, 0, 0}, {0, 0, -1}};
  SceneDesc withCancel = d;
  test::addMesh(withCancel, cancel, test::addMaterial(withCancel, test::diffuse(0.6f)));
  const FloatImage e = test::renderScene(withCancel);
  ASSERT_EQ(test::countNonFinite(e), 0);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      EXPECT_TRUE(std::fabs(e.at(x, y).x - a.at(x, y).x) <= 1e-6f * a.at(x, y).x || a.at(x, y).x == 0)
          << x << "," << y << ": " << e.at(x, y).x << " vs " << a.at(x, y).x;
    }
}

TEST(DegenerateCasesTest, NormalMapTexelThatDecodesToZeroKeepsTheNormal) {
  // A normal map whose texel is the null vector: (0.5, 0.5, 0.5) exactly (float maps), and the
  // 8-bit grey 128/255 = 0.50196, which decodes to (0.0039, 0.0039, 0.0039): a direction that is
  // pure quantisation noise (normalising it would tilt the normal by 55 degrees). Correct answer:
  // such a texel carries no direction, the surface keeps its normal, and the image equals the one
  // without the map. A texel pointing into the surface (0.5, 0.5, 0) is as meaningless: same answer.
  SceneDesc d = litScene(32, 32, {0.3f, -1, -0.5f});
  d.camera.position = {0, 2, 3};
  d.camera.lookAt = {0, 0.4f, 0};
  test::addPlane(d, {0, 0, 0}, {0, 1, 0}, test::addMaterial(d, test::diffuse(0.5f)));
  test::addSphere(d, {0, 0.6f, 0}, 0.6f, test::addMaterial(d, test::diffuse(0.7f)));
  const FloatImage ref = test::renderScene(d);
  for (Color texel : {Color(0.5f), Color(128.0f / 255.0f), Color(127.0f / 255.0f), Color(0.5f, 0.5f, 0.0f)}) {
    SCOPED_TRACE("texel " + std::to_string(texel.x) + "," + std::to_string(texel.z));
    SceneDesc m = d;
    const int tex = test::addConstantImage(m, texel);
    for (Material& mat : m.materials) mat.normalMap = tex;
    const FloatImage img = test::renderScene(m);
    ASSERT_EQ(test::countNonFinite(img), 0);
    int differ = 0;
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 32; ++x) differ += img.at(x, y) == ref.at(x, y) ? 0 : 1;
    EXPECT_EQ(differ, 0);
  }
}

TEST(DegenerateCasesTest, ShadingNormalsBelowTheHorizonStayFiniteAndMirrorsSeeTheSky) {
  // A box whose vertex normals are skewed hard towards +x (normalize(corner - centre + (3, 0, 0))):
  // on the faces seen at a grazing angle the interpolated shading normal points away from the
  // viewer, below the horizon. Correct answers: as a lossless mirror in a uniform background the
  // box shows exactly the background (the corrected mirror direction stays above the geometric
  // surface of a convex box, so it escapes); as a diffuse surface under a directional light every
  // pixel is finite and within [0, rho E / pi] (cos <= 1).
  TriangleMesh box = test::boxMesh({-1, -1, -1}, {1, 1, 1});
  for (const Vec3& p : box.positions) box.normals.push_back(normalize(p + Vec3(3, 0, 0)));
  for (Vec3 cam : {Vec3(4, 1, 3), Vec3(-4, 0.5f, 1), Vec3(0.5f, 4, 0.2f)}) {
    SCOPED_TRACE("camera " + std::to_string(cam.x) + "," + std::to_string(cam.y));
    SceneDesc d = litScene(32, 32, {0.2f, -1, -0.4f});
    d.background = Color(0.6f);
    d.camera.position = cam;
    d.camera.lookAt = {0, 0, 0};
    SceneDesc mirror = d;
    test::addMesh(mirror, box, test::addMaterial(mirror, test::mirrorMaterial()));
    const FloatImage mi = test::renderScene(mirror);
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 32; ++x) EXPECT_EQ(mi.at(x, y), Color(0.6f)) << x << "," << y;
    SceneDesc diff = d;
    test::addMesh(diff, box, test::addMaterial(diff, test::diffuse(0.8f)));
    const FloatImage di = test::renderScene(diff);
    ASSERT_EQ(test::countNonFinite(di), 0);
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 32; ++x) {
        const float v = di.at(x, y).x;
        EXPECT_TRUE(v == 0.6f || (v >= 0.0f && v <= 0.8f * (1 + 1e-6f))) << x << "," << y << ": " << v;
      }
  }
}

// --------------------------------------------------------------------------------------------
// Needle and pancake ellipsoids
// --------------------------------------------------------------------------------------------

TEST(DegenerateCasesTest, NeedleAndPancakeEllipsoidsMatchTheClosedForm) {
  // Axis ratio 1e3, rotated off the world axes, lit by a directional light. Correct answer:
  // rho max(0, n.l) with n = normalize(M^-T u) from a long-double solve of the same float ray, at
  // every pixel not within 1e-3 of the silhouette (in the unit-sphere frame); no self-shadowing
  // (convex), so no speckles. Tolerance 1e-5 absolute (L <= 0.8): the normal M^-T u amplifies an
  // error of the hit along the thin axis by up to the axis ratio, 1e3 x a few 1e-8 (the solve is in
  // double); measured <= 1.1e-7.
  const Mat3 rot = Mat3::rotationXYZDegrees({20, 35, -15});
  struct Shape {
    const char* name;
    Vec3 a0, a1, a2;
    float fov;
    Vec3 camera;
  };
  // The needle through a narrow fov (it is 2e-3 wide at distance 4), the pancake face-on-ish and
  // edge-on (the camera 1 degree above its plane: every ray grazes the thin rim region).
  const Vec3 edgeOn = rot * Vec3(4 * std::cos(0.0175f), 4 * std::sin(0.0175f), 0.1f);
  for (const Shape& s : {Shape{"needle", {1e-3f, 0, 0}, {0, 1, 0}, {0, 0, 1e-3f}, 0.3f, {0.2f, 0.3f, 4}},
                         Shape{"pancake", {1, 0, 0}, {0, 1e-3f, 0}, {0, 0, 1}, 40.0f, {0.2f, 0.3f, 4}},
                         Shape{"pancake edge-on", {1, 0, 0}, {0, 1e-3f, 0}, {0, 0, 1}, 30.0f, edgeOn}}) {
    SCOPED_TRACE(s.name);
    const Vec3 a0 = rot * s.a0, a1 = rot * s.a1, a2 = rot * s.a2;
    const Vec3 l = normalize(Vec3(0.5f, 0.7f, 0.6f));
    SceneDesc d = litScene(48, 48, -l);
    d.background = Color(0, 0, 1);
    d.camera.position = s.camera;
    d.camera.lookAt = {0, 0, 0};
    d.camera.fovDeg = s.fov;
    Material m;
    m.color.constant = Color(0.8f, 0.8f, 0);
    test::addEllipsoid(d, {0, 0, 0}, a0, a1, a2, test::addMaterial(d, m));
    const PreparedScene prepared(d);
    const FloatImage img = test::renderScene(d);
    ASSERT_EQ(test::countNonFinite(img), 0);
    const test::EllipsoidL ref({0, 0, 0}, a0, a1, a2);
    int hits = 0, bad = 0;
    double worst = 0;
    for (int y = 0; y < 48; ++y)
      for (int x = 0; x < 48; ++x) {
        const Ray r = prepared.camera().generate(x + 0.5f, y + 0.5f);
        LD t0, t1, margin;
        const bool hit = ref.roots(LV(r.o), LV(r.d), t0, t1, margin);
        if (std::fabs(margin) < 1e-3L) continue;
        const Color c = img.at(x, y);
        if (!hit) {
          if (c != Color(0, 0, 1)) ++bad;
          continue;
        }
        ++hits;
        const LV n = ref.normal(LV(r.o) + LV(r.d) * t0);
        const double e = 0.8 * std::max<double>(0, double(test::dotL(n, LV(l))));
        worst = std::max(worst, std::fabs(c.x - e));
        if (std::fabs(c.x - e) > 1e-5) ++bad;
      }
    std::printf("[%s] %d hits, worst error %.2e\n", s.name, hits, worst);
    EXPECT_GT(hits, 20);
    EXPECT_EQ(bad, 0);
  }
}

TEST(DegenerateCasesTest, GlassNeedleAndPancakeInAFurnace) {
  // The same shapes as Fresnel glass in a uniform background: every pixel finite and <= B (energy
  // is conserved at each interaction; the depth cut only removes), never negative.
  for (Vec3 thin : {Vec3(1e-3f, 1, 1e-3f), Vec3(1, 1e-3f, 1)}) {
    SceneDesc d = test::baseScene(32, 32);
    d.background = Color(0.5f);
    d.render.maxDepth = 16;
    d.camera.position = {0.3f, 0.4f, 3};
    d.camera.lookAt = {0, 0, 0};
    d.camera.up = {0, 1, 0};
    const Mat3 rot = Mat3::rotationXYZDegrees({10, -25, 40});
    test::addEllipsoid(d, {0, 0, 0}, rot * Vec3(thin.x, 0, 0), rot * Vec3(0, thin.y, 0), rot * Vec3(0, 0, thin.z),
                       test::addMaterial(d, test::glassMaterial(1.5f)));
    const FloatImage img = test::renderScene(d);
    ASSERT_EQ(test::countNonFinite(img), 0);
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 32; ++x) {
        EXPECT_GE(img.at(x, y).x, 0.0f);
        EXPECT_LE(img.at(x, y).x, 0.5f * (1 + 1e-5f)) << x << "," << y;
      }
  }
}

}  // namespace
}  // namespace specula
