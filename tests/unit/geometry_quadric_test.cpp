// Known-answer tests for Sphere and Ellipsoid: random rays against a closed-form solve in long
// double (independent of the float implementation), and rays leaving the surface.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "core/geometry/ellipsoid.h"
#include "core/geometry/ray.h"
#include "core/geometry/sphere.h"
#include "support/long_double.h"

using namespace specula;

namespace {

using test::LD;
using test::LV;
using test::Rng;
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr LD kPiL = 3.141592653589793238462643383279502884L;

// Nearest root t > tmin of |f + t d| = 1 (unit sphere), plus how far the line passes from the
// silhouette (perpendicular distance - 1) and the half chord (both in unit-sphere units).
struct UnitSolve {
  bool hit = false;
  LD t = 0, tFar = 0, sil = 0, halfChord = 0;
  bool inside = false;
};
UnitSolve solveUnit(LV f, LV d, LD tmin) {
  UnitSolve s;
  const LD a = dotL(d, d), b = dotL(f, d), c = dotL(f, f) - 1;
  s.inside = c < 0;
  const LD perp2 = dotL(f, f) - b * b / a;
  s.sil = std::sqrt(std::max<LD>(perp2, 0)) - 1;
  const LD disc = b * b - a * c;
  if (disc < 0) return s;
  s.halfChord = std::sqrt(std::max<LD>(1 - perp2, 0));
  const LD sq = std::sqrt(disc);
  const LD q = -(b + (b < 0 ? -sq : sq));
  LD t0 = q / a, t1 = q != 0 ? c / q : t0;
  if (t0 > t1) std::swap(t0, t1);
  s.tFar = t1;
  if (t0 > tmin) {
    s.t = t0;
    s.hit = true;
  } else if (t1 > tmin) {
    s.t = t1;
    s.hit = true;
  }
  return s;
}

// Spherical parametrisation of the unit sphere: u = phi / 2pi, v = theta / pi about +y.
LV unitSpherePoint(LD u, LD v) {
  const LD th = kPiL * v, ph = 2 * kPiL * u;
  return {std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph)};
}
void unitSphereUV(LV p, LD& u, LD& v) {
  v = std::acos(std::clamp<LD>(p.y, -1, 1)) / kPiL;
  LD ph = std::atan2(p.z, p.x);
  if (ph < 0) ph += 2 * kPiL;
  u = ph / (2 * kPiL);
}
LD circularDiff(LD a, LD b) {  // u wraps at 1
  LD d = std::fabs(a - b);
  return std::min(d, 1 - d);
}

// Random direction w (unit, in float) with cos(w, n) in [cmin, cmax] (signed).
Vec3 directionWithCosine(Rng& rng, Vec3 n, LD cmin, LD cmax) {
  for (;;) {
    LV w = rng.dir();
    const LD c = dotL(w, LV(n));
    if (c >= cmin && c <= cmax) return toF(w);
  }
}

// ---------------- Sphere ----------------

struct SphereCase {
  Vec3 c;
  float r;
};
SphereCase randomSphere(Rng& rng, LD maxCenterOverRadius) {
  SphereCase s;
  s.r = float(rng.logUni(1e-2, 1e2));
  const LD cs = s.r * rng.logUni(1e-3, maxCenterOverRadius);
  s.c = toF(rng.dir() * cs);
  return s;
}

UnitSolve sphereRef(const SphereCase& s, Vec3 o, Vec3 d, LD tmin) {
  const LD r = s.r;
  return solveUnit((LV(o) - LV(s.c)) * (1 / r), LV(d) * (1 / r), tmin);
}

TEST(SphereTest, RandomRaysMatchLongDoubleReference) {
  Rng rng(20240601);
  int hits = 0, misses = 0, disagreements = 0;
  LD maxRelT = 0, maxRelTGrazing = 0, maxSilDisagree = 0, maxN = 0, maxU = 0, maxV = 0, maxDpdu = 0, maxDpdv = 0;
  LD maxSurfDistOverBound = 0;
  for (int i = 0; i < 20000; ++i) {
    const SphereCase sc = randomSphere(rng, 1e3);
    const Sphere sphere(sc.c, sc.r);
    const bool inside = rng.uni(0, 1) < 0.25;
    const LV c(sc.c);
    const LV o = c + rng.dir() * (LD(sc.r) * (inside ? rng.uni(0, 0.95) : rng.uni(1.05, 20)));
    const LV target = c + rng.inBall() * (LD(sc.r) * 1.3);
    const Vec3 of = toF(o);
    const Vec3 df = toF((target - LV(of)) * rng.logUni(1e-2, 1e2) * (1 / LD(sc.r)));
    const Ray ray{of, df};
    float t = -1;
    const bool hit = sphere.intersect(ray, 0.0f, kInf, t);
    const UnitSolve ref = sphereRef(sc, of, df, 0);
    if (hit != ref.hit) {
      ++disagreements;
      maxSilDisagree = std::max(maxSilDisagree, std::fabs(ref.sil));
      EXPECT_LT(std::fabs(ref.sil), 1e-5L) << "hit/miss disagreement away from the silhouette, case " << i;
      continue;
    }
    if (!hit) {
      ++misses;
      continue;
    }
    ++hits;
    const LD relT = std::fabs(t - ref.t) / ref.t;
    if (ref.halfChord > 0.1) {
      maxRelT = std::max(maxRelT, relT);
      EXPECT_LT(relT, 1e-5L) << "case " << i;
    } else {
      maxRelTGrazing = std::max(maxRelTGrazing, relT);
    }
    const SurfaceHit h = sphere.surface(ray, t);
    const LV pRef = LV(of) + LV(df) * ref.t;
    const LV nRef = (pRef - c) * (1 / LD(sc.r));
    // The reported error box must reach the true surface along the normal.
    const LD surfDist = std::fabs(lengthL(LV(h.p) - c) - sc.r);
    const LD bound = dotL(absL(LV(h.ng)), LV(h.pError));
    maxSurfDistOverBound = std::max(maxSurfDistOverBound, surfDist / bound);
    EXPECT_LE(surfDist, bound) << "pError does not cover the hit, case " << i;
    EXPECT_EQ(h.ns, h.ng);
    EXPECT_TRUE(h.hasUV);
    EXPECT_NEAR(length(h.ng), 1.0f, 1e-6f);
    if (ref.halfChord <= 0.1) continue;
    maxN = std::max(maxN, diffL(h.ng, nRef));
    EXPECT_LT(diffL(h.ng, nRef), 1e-5L) << "case " << i;
    LD uRef, vRef;
    unitSphereUV(nRef, uRef, vRef);
    const LD sinTh = std::sin(kPiL * vRef);
    maxV = std::max(maxV, std::fabs(h.uv.y - vRef));
    EXPECT_LT(std::fabs(h.uv.y - vRef), 1e-5L) << "case " << i;
    if (sinTh > 0.1) {
      maxU = std::max(maxU, circularDiff(h.uv.x, uRef));
      EXPECT_LT(circularDiff(h.uv.x, uRef), 1e-5L) << "case " << i;
      // Tangents against central differences of p(u, v) = c + r S(u, v).
      const LD e = 1e-7L;
      const LV fdU = (unitSpherePoint(uRef + e, vRef) - unitSpherePoint(uRef - e, vRef)) * (LD(sc.r) / (2 * e));
      const LV fdV = (unitSpherePoint(uRef, vRef + e) - unitSpherePoint(uRef, vRef - e)) * (LD(sc.r) / (2 * e));
      const LD errU = diffL(h.dpdu, fdU) / (2 * kPiL * sc.r), errV = diffL(h.dpdv, fdV) / (kPiL * sc.r);
      maxDpdu = std::max(maxDpdu, errU);
      maxDpdv = std::max(maxDpdv, errV);
      EXPECT_LT(errU, 1e-5L) << "case " << i;
      // dp/dtheta depends on phi through x / rho: conditioned by the normal error over sin(theta).
      EXPECT_LT(errV, 1e-6L + 2 * diffL(h.ng, nRef) / sinTh) << "case " << i;
    }
  }
  EXPECT_GT(hits, 5000);
  EXPECT_GT(misses, 2000);
  std::printf("[sphere] hits %d misses %d disagreements %d (max |sil| %.2Le)\n", hits, misses, disagreements,
              maxSilDisagree);
  std::printf("[sphere] max rel t %.3Le (grazing %.3Le), normal %.3Le, u %.3Le, v %.3Le, dpdu %.3Le, dpdv %.3Le, "
              "surface distance / pError bound %.3Lf\n",
              maxRelT, maxRelTGrazing, maxN, maxU, maxV, maxDpdu, maxDpdv, maxSurfDistOverBound);
}

TEST(SphereTest, PolesAndSeamAreFinite) {
  const Sphere s(Vec3(1, 2, 3), 2.0f);
  // Straight down onto the north pole, and onto the seam phi = 0 (+x side).
  const Ray down{Vec3(1, 10, 3), Vec3(0, -1, 0)};
  float t;
  ASSERT_TRUE(s.intersect(down, 0, kInf, t));
  EXPECT_FLOAT_EQ(t, 6.0f);
  SurfaceHit h = s.surface(down, t);
  EXPECT_EQ(h.ng, Vec3(0, 1, 0));
  EXPECT_FLOAT_EQ(h.uv.y, 0.0f);
  EXPECT_TRUE(isFinite(h.dpdu) && isFinite(h.dpdv));
  EXPECT_LT(length(h.dpdu), 1e-5f);  // dp/dphi vanishes at the pole
  const Ray side{Vec3(10, 2, 3), Vec3(-1, 0, 0)};
  ASSERT_TRUE(s.intersect(side, 0, kInf, t));
  EXPECT_FLOAT_EQ(t, 7.0f);
  h = s.surface(side, t);
  EXPECT_FLOAT_EQ(h.uv.x, 0.0f);
  EXPECT_FLOAT_EQ(h.uv.y, 0.5f);
  EXPECT_NEAR(h.dpdu.z, 2 * kPi * 2, 1e-5f);  // d/du (r cos 2pi u, ., r sin 2pi u) at u = 0
  EXPECT_NEAR(h.dpdv.y, -kPi * 2, 1e-5f);
  // Tangent ray and a ray starting inside going out; zero direction is a miss.
  EXPECT_FALSE(s.intersect({Vec3(1, 2, 3), Vec3(0, 0, 0)}, 0, kInf, t));
  ASSERT_TRUE(s.intersect({Vec3(1, 2, 3), Vec3(0, 0, 0.5f)}, 0, kInf, t));
  EXPECT_FLOAT_EQ(t, 4.0f);
  // tmin/tmax window: only the far root lies in it.
  ASSERT_TRUE(s.intersect(side, 7.5f, kInf, t));
  EXPECT_FLOAT_EQ(t, 11.0f);
  EXPECT_FALSE(s.intersect(side, 0, 6.5f, t));
  const Bounds3 b = s.bounds();
  EXPECT_LE(b.lo.x, -1.0f);
  EXPECT_GE(b.hi.y, 4.0f);
}

// Rays leaving a hit point, with the origin offset by offsetRayOrigin along the travel side.
TEST(SphereTest, RaysLeavingTheSurfaceNeverSelfIntersect) {
  Rng rng(777);
  int inward = 0;
  LD maxRelTFar = 0, maxRelTFarGrazing = 0;
  for (int i = 0; i < 5000; ++i) {
    const SphereCase sc = randomSphere(rng, 1e4);
    const Sphere sphere(sc.c, sc.r);
    const LV c(sc.c);
    const Vec3 of = toF(c + rng.dir() * (LD(sc.r) * rng.uni(1.5, 10)));
    const Vec3 df = toF(c + rng.inBall() * (LD(sc.r) * 0.9) - LV(of));
    float t;
    if (!sphere.intersect({of, df}, 0, kInf, t)) continue;
    const SurfaceHit h = sphere.surface({of, df}, t);
    // Grazing angles included (cos down to 1e-3).
    for (int k = 0; k < 4; ++k) {
      const LD cmin = k < 2 ? 0.05 : 1e-3, cmax = k < 2 ? 1.0 : 0.05;
      const Vec3 win = directionWithCosine(rng, h.ng, -cmax, -cmin) * float(rng.logUni(1e-2, 1e2));
      const Vec3 oin = offsetRayOrigin(h.p, h.pError, h.ng, win);
      const UnitSolve refIn = sphereRef(sc, oin, win, 0);
      EXPECT_TRUE(refIn.inside) << "offset origin is not inside, case " << i;
      float tin = -1;
      ASSERT_TRUE(sphere.intersect({oin, win}, 0, kInf, tin)) << "inward ray missed, case " << i;
      ASSERT_TRUE(refIn.hit);
      const LD rel = std::fabs(tin - refIn.t) / refIn.t;
      // Leaving at a grazing angle the chord is ill-conditioned: an origin error of ~eps r along
      // the normal (below the float spacing of the origin itself) changes it by ~eps / cos^2.
      const LD cosIn = std::fabs(dotL(normalizeL(LV(win)), LV(h.ng)));
      const LD tol = 1e-4L + 1e-7L / (cosIn * cosIn);
      if (cosIn >= 0.05) maxRelTFar = std::max(maxRelTFar, rel);
      else maxRelTFarGrazing = std::max(maxRelTFarGrazing, rel * cosIn * cosIn);
      EXPECT_LT(rel, tol) << "inward ray did not find the far side, case " << i << " t=" << tin
                          << " cos=" << double(cosIn) << " ref=" << double(refIn.t);
      EXPECT_GT(tin, 0.5 * refIn.t) << "self-hit, case " << i;
      ++inward;
      const Vec3 wout = directionWithCosine(rng, h.ng, cmin, cmax) * float(rng.logUni(1e-2, 1e2));
      const Vec3 oout = offsetRayOrigin(h.p, h.pError, h.ng, wout);
      EXPECT_FALSE(sphereRef(sc, oout, wout, 0).inside);
      float tout = -1;
      EXPECT_FALSE(sphere.intersect({oout, wout}, 0, kInf, tout)) << "self-hit leaving outward, case " << i
                                                                  << " t=" << tout;
    }
  }
  EXPECT_GT(inward, 10000);
  std::printf("[sphere] leaving rays: %d inward, max rel t (far side) %.3Le for cos >= 0.05; grazing max "
              "rel t * cos^2 %.3Le\n", inward, maxRelTFar, maxRelTFarGrazing);
}

// ---------------- Ellipsoid ----------------

// Semi-axes with exactly orthogonal float vectors: columns of an integer-quaternion rotation
// (integer entries below 2^10) times scales with 12-bit mantissas, so every product is exact.
struct EllipsoidCase {
  Vec3 c;
  Vec3 a[3];
  LD len2[3];
  LD inv[3][3];  // exact M^-1 (rows), M = [a0 a1 a2]
  void finish() {
    LV col[3] = {LV(a[0]), LV(a[1]), LV(a[2])};
    const LV r[3] = {crossL(col[1], col[2]), crossL(col[2], col[0]), crossL(col[0], col[1])};
    const LD det = dotL(col[0], r[0]);
    for (int i = 0; i < 3; ++i) {
      len2[i] = dotL(col[i], col[i]);
      inv[i][0] = r[i].x / det, inv[i][1] = r[i].y / det, inv[i][2] = r[i].z / det;
    }
  }
};
float shortMantissa(LD s) {
  int e;
  const LD m = std::frexp(s, &e);
  return float(std::ldexp(std::round(m * 4096) / 4096, e));
}
EllipsoidCase randomEllipsoid(Rng& rng, LD maxRatio, LD maxCenterOverSize) {
  EllipsoidCase ec;
  int w, x, y, z;
  do {
    w = rng.integer(-15, 15), x = rng.integer(-15, 15), y = rng.integer(-15, 15), z = rng.integer(-15, 15);
  } while (w * w + x * x + y * y + z * z == 0);
  const int n2 = w * w + x * x + y * y + z * z;
  const int col[3][3] = {{w * w + x * x - y * y - z * z, 2 * (x * y + w * z), 2 * (x * z - w * y)},
                         {2 * (x * y - w * z), w * w - x * x + y * y - z * z, 2 * (y * z + w * x)},
                         {2 * (x * z + w * y), 2 * (y * z - w * x), w * w - x * x - y * y + z * z}};
  const LD size = rng.logUni(1e-1, 1e1);
  LD lens[3];
  const int shape = rng.integer(0, 3);  // random, needle, pancake, random
  for (int i = 0; i < 3; ++i) lens[i] = size * rng.logUni(1 / maxRatio, 1);
  if (shape == 1) {
    const int k = rng.integer(0, 2);
    for (int i = 0; i < 3; ++i) lens[i] = i == k ? size : size / maxRatio * rng.uni(1, 1.5);
  } else if (shape == 2) {
    const int k = rng.integer(0, 2);
    for (int i = 0; i < 3; ++i) lens[i] = i == k ? size / maxRatio : size * rng.uni(0.7, 1);
  }
  for (int i = 0; i < 3; ++i) {
    const float s = shortMantissa(lens[i] / n2);
    ec.a[i] = Vec3(float(col[i][0]) * s, float(col[i][1]) * s, float(col[i][2]) * s);
  }
  ec.finish();
  ec.c = toF(rng.dir() * (size * rng.logUni(1e-3, maxCenterOverSize)));
  return ec;
}
LV toLocalRef(const EllipsoidCase& e, LV v) {
  const LV r0(e.inv[0][0], e.inv[0][1], e.inv[0][2]), r1(e.inv[1][0], e.inv[1][1], e.inv[1][2]),
      r2(e.inv[2][0], e.inv[2][1], e.inv[2][2]);
  return {dotL(v, r0), dotL(v, r1), dotL(v, r2)};
}
LV gradientRef(const EllipsoidCase& e, LV l) {  // M^-T p' (half the gradient of |M^-1 x|^2)
  return LV(e.inv[0][0], e.inv[0][1], e.inv[0][2]) * l.x + LV(e.inv[1][0], e.inv[1][1], e.inv[1][2]) * l.y +
         LV(e.inv[2][0], e.inv[2][1], e.inv[2][2]) * l.z;
}
LV toWorldRef(const EllipsoidCase& e, LV l) { return LV(e.a[0]) * l.x + LV(e.a[1]) * l.y + LV(e.a[2]) * l.z; }
LV normalRef(const EllipsoidCase& e, LV l) { return normalizeL(gradientRef(e, l)); }
UnitSolve ellipsoidRefL(const EllipsoidCase& e, LV o, LV d, LD tmin) {
  return solveUnit(toLocalRef(e, o - LV(e.c)), toLocalRef(e, d), tmin);
}
UnitSolve ellipsoidRef(const EllipsoidCase& e, Vec3 o, Vec3 d, LD tmin) { return ellipsoidRefL(e, LV(o), LV(d), tmin); }

// Conditioning of t: the largest change of the exact root nearest to tRef when the origin moves by
// delta along any axis or the direction turns by eps. A float solve is backward stable when its
// error is a small multiple of this (the float origin itself is only known to ~eps |o|).
LD tSensitivity(const EllipsoidCase& e, LV o, LV d, LD tRef, LD delta) {
  const LD epsF = std::numeric_limits<float>::epsilon() / 2;
  LD worst = 0;
  for (int axis = 0; axis < 3; ++axis) {
    for (int sgn = -1; sgn <= 1; sgn += 2) {
      LV step;
      if (axis == 0) step = LV(1, 0, 0);
      if (axis == 1) step = LV(0, 1, 0);
      if (axis == 2) step = LV(0, 0, 1);
      for (int which = 0; which < 2; ++which) {
        const LV o2 = which == 0 ? o + step * (sgn * delta) : o;
        const LV d2 = which == 1 ? d + step * (sgn * epsF * lengthL(d)) : d;
        const UnitSolve r = ellipsoidRefL(e, o2, d2, -std::numeric_limits<LD>::infinity());
        LD change = std::numeric_limits<LD>::infinity();  // tangent-broken: no root at all
        if (r.hit) change = std::min(std::fabs(r.t - tRef), std::fabs(r.tFar - tRef));
        worst = std::max(worst, change);
      }
    }
  }
  return worst;
}
LD maxAxisLength(const EllipsoidCase& e) { return std::sqrt(std::max({e.len2[0], e.len2[1], e.len2[2]})); }
// First-order distance of a world point to the surface: (|x'|^2 - 1) / |grad|.
LD surfaceDistanceRef(const EllipsoidCase& e, LV p) {
  const LV l = toLocalRef(e, p - LV(e.c));
  return std::fabs(dotL(l, l) - 1) / (2 * lengthL(gradientRef(e, l)));
}

struct EllipsoidStats {
  int hits = 0, misses = 0, disagreements = 0;
  LD maxSil = 0, maxRelT = 0, maxN = 0, maxNOverTol = 0, maxUV = 0, maxD = 0, maxBound = 0, maxBackward = 0;
};

void runEllipsoidRays(unsigned seed, LD maxRatio, int n, bool strict, EllipsoidStats& st) {
  Rng rng(seed);
  for (int i = 0; i < n; ++i) {
    const EllipsoidCase ec = randomEllipsoid(rng, maxRatio, 1e2);
    const Ellipsoid ell(ec.c, ec.a[0], ec.a[1], ec.a[2]);
    const bool inside = rng.uni(0, 1) < 0.25;
    const LV c(ec.c);
    const Vec3 of = toF(c + toWorldRef(ec, rng.dir() * (inside ? rng.uni(0, 0.9) : rng.uni(1.1, 6))));
    const LV target = c + toWorldRef(ec, rng.inBall() * 1.3);
    const Vec3 df = toF((target - LV(of)) * rng.logUni(1e-1, 1e1));
    const Ray ray{of, df};
    float t = -1;
    const bool hit = ell.intersect(ray, 0, kInf, t);
    const UnitSolve ref = ellipsoidRef(ec, of, df, 0);
    if (hit != ref.hit) {
      ++st.disagreements;
      st.maxSil = std::max(st.maxSil, std::fabs(ref.sil));
      EXPECT_LT(std::fabs(ref.sil), strict ? 1e-5L : 1e-4L) << "disagreement away from the silhouette, case " << i;
      continue;
    }
    if (!hit) {
      ++st.misses;
      continue;
    }
    ++st.hits;
    const SurfaceHit h = ell.surface(ray, t);
    const LD dist = surfaceDistanceRef(ec, LV(h.p)), bound = dotL(absL(LV(h.ng)), LV(h.pError));
    st.maxBound = std::max(st.maxBound, dist / bound);
    EXPECT_LE(dist, bound) << "pError does not cover the hit, case " << i;
    EXPECT_NEAR(length(h.ng), 1.0f, 1e-6f);
    // Backward error of t in units of eps (|o - c| + t |d| + largest semi-axis) of origin motion.
    const LD epsF = std::numeric_limits<float>::epsilon() / 2;
    const LD unit = epsF * (lengthL(LV(of) - c) + ref.t * lengthL(LV(df)) + maxAxisLength(ec));
    const LD sens = tSensitivity(ec, LV(of), LV(df), ref.t, unit);
    const LD backward = std::fabs(t - ref.t) / (sens + 1e-7L * ref.t);
    st.maxBackward = std::max(st.maxBackward, backward);
    EXPECT_LT(backward, 4) << "t error beyond the conditioning, case " << i << " t=" << t << " ref=" << double(ref.t);
    if (ref.halfChord <= 0.1) continue;
    const LD relT = std::fabs(t - ref.t) / ref.t;
    st.maxRelT = std::max(st.maxRelT, relT);
    EXPECT_LT(relT, 1e-5L) << "case " << i;
    const LV pRef = LV(of) + LV(df) * ref.t;
    const LV lRef = toLocalRef(ec, pRef - c);
    const LV nRef = normalRef(ec, lRef);
    // The normal is as well conditioned as the position allows: |dn/dx| <= |A| / |A x| with
    // A = M^-T M^-1. Strict 1e-5 where that sensitivity times the position error is negligible.
    const LD minLen2 = std::min({ec.len2[0], ec.len2[1], ec.len2[2]});
    const LV g = gradientRef(ec, lRef);
    const LD sensN = (1 / minLen2) / lengthL(g);
    const LD posErr = std::fabs(t - ref.t) * lengthL(LV(df)) + lengthL(LV(h.pError));
    const LD tolN = 1e-5L + 4 * sensN * posErr;
    const LD errN = diffL(h.ng, nRef);
    st.maxNOverTol = std::max(st.maxNOverTol, errN / tolN);
    st.maxN = std::max(st.maxN, errN);
    EXPECT_LT(errN, strict ? 1e-5L : tolN) << "case " << i;
    // uv and tangents in the ellipsoid's frame.
    LD uRef, vRef;
    unitSphereUV(lRef, uRef, vRef);
    const LD sinTh = std::sin(kPiL * vRef);
    const LD localErr = 2 * lengthL(toLocalRef(ec, LV(h.p) - pRef));  // conditioning allowance
    const LD tolUV = 1e-5L + localErr / std::max<LD>(sinTh, 1e-3);
    EXPECT_LT(std::fabs(h.uv.y - vRef), tolUV) << "case " << i;
    if (sinTh > 0.1) {
      EXPECT_LT(circularDiff(h.uv.x, uRef), tolUV) << "case " << i;
      st.maxUV = std::max({st.maxUV, circularDiff(h.uv.x, uRef), std::fabs(h.uv.y - vRef)});
      const LD e = 1e-7L;
      const LV fdU = toWorldRef(ec, (unitSpherePoint(uRef + e, vRef) - unitSpherePoint(uRef - e, vRef)) * (1 / (2 * e)));
      const LV fdV = toWorldRef(ec, (unitSpherePoint(uRef, vRef + e) - unitSpherePoint(uRef, vRef - e)) * (1 / (2 * e)));
      const LD scale = std::sqrt(ec.len2[0] + ec.len2[1] + ec.len2[2]);
      const LD errD = std::max(diffL(h.dpdu, fdU) / (2 * kPiL), diffL(h.dpdv, fdV) / kPiL) / scale;
      st.maxD = std::max(st.maxD, errD);
      // The implementation evaluates at its own (u, v), off by ~localErr / sin(theta).
      EXPECT_LT(errD, 1e-5L + 8 * localErr / sinTh) << "case " << i;
    }
  }
}

TEST(EllipsoidTest, RandomRaysMatchLongDoubleReference) {
  EllipsoidStats st;
  runEllipsoidRays(99, 10, 20000, true, st);
  EXPECT_GT(st.hits, 5000);
  EXPECT_GT(st.misses, 2000);
  std::printf("[ellipsoid ratio<=10] hits %d misses %d disagreements %d (max |sil| %.2Le); max rel t %.3Le, "
              "t backward error %.2Lf, normal %.3Le (/ conditioned tol %.3Lf), uv %.3Le, tangents %.3Le, "
              "surface distance / pError bound %.3Lf\n",
              st.hits, st.misses, st.disagreements, st.maxSil, st.maxRelT, st.maxBackward, st.maxN, st.maxNOverTol,
              st.maxUV, st.maxD, st.maxBound);
}

TEST(EllipsoidTest, NeedlesAndPancakesUpToRatio1e3) {
  EllipsoidStats st;
  runEllipsoidRays(4242, 1e3, 20000, false, st);
  EXPECT_GT(st.hits, 5000);
  std::printf("[ellipsoid ratio<=1e3] hits %d misses %d disagreements %d (max |sil| %.2Le); max rel t %.3Le "
              "(local half chord > 0.1), t backward error %.2Lf, normal err / conditioned tol %.3Lf, uv %.3Le, "
              "surface distance / pError bound %.3Lf\n",
              st.hits, st.misses, st.disagreements, st.maxSil, st.maxRelT, st.maxBackward, st.maxNOverTol, st.maxUV,
              st.maxBound);
}

TEST(EllipsoidTest, AxisAlignedKnownValues) {
  // x^2/4 + y^2/9 + z^2 = 1 centred at (1, 1, 1).
  const Ellipsoid e(Vec3(1, 1, 1), Vec3(2, 0, 0), Vec3(0, 3, 0), Vec3(0, 0, 1));
  float t;
  const Ray r{Vec3(1, 1, 10), Vec3(0, 0, -1)};
  ASSERT_TRUE(e.intersect(r, 0, kInf, t));
  EXPECT_FLOAT_EQ(t, 8.0f);
  SurfaceHit h = e.surface(r, t);
  EXPECT_EQ(h.ng, Vec3(0, 0, 1));
  EXPECT_FLOAT_EQ(h.uv.x, 0.25f);  // local (0, 0, 1): phi = pi/2
  EXPECT_FLOAT_EQ(h.uv.y, 0.5f);
  EXPECT_NEAR(h.dpdu.x, -2 * kPi * 2, 1e-5f);  // M (2 pi (-z', 0, x')) = 2 pi (-1) a0
  // Oblique: hit at local (1/sqrt2, 1/sqrt2, 0) -> world (1+sqrt2, 1+3/sqrt2, 1); normal ~ (1/2, 1/3, 0).
  const float s = std::sqrt(0.5f);
  const Ray r2{Vec3(1 + 2 * s + 2, 1 + 3 * s, 1), Vec3(-1, 0, 0)};
  ASSERT_TRUE(e.intersect(r2, 0, kInf, t));
  EXPECT_NEAR(t, 2.0f, 1e-5f);
  h = e.surface(r2, t);
  const Vec3 nExp = normalize(Vec3(0.5f, 1.0f / 3.0f, 0));
  EXPECT_LT(length(h.ng - nExp), 1e-6f);
  const Bounds3 b = e.bounds();
  EXPECT_LE(b.lo.x, -1.0f);
  EXPECT_GE(b.hi.y, 4.0f);
  EXPECT_LE(b.lo.z, 0.0f);
  EXPECT_LT(b.hi.z, 2.01f);
}

TEST(EllipsoidTest, BoundsContainRandomSurfacePoints) {
  Rng rng(5);
  for (int i = 0; i < 200; ++i) {
    const EllipsoidCase ec = randomEllipsoid(rng, 1e3, 10);
    const Bounds3 b = Ellipsoid(ec.c, ec.a[0], ec.a[1], ec.a[2]).bounds();
    for (int k = 0; k < 50; ++k) {
      const LV p = LV(ec.c) + toWorldRef(ec, rng.dir());
      for (int j = 0; j < 3; ++j) {
        EXPECT_LE(b.lo[j], p[j]);
        EXPECT_GE(b.hi[j], p[j]);
      }
    }
  }
}

// Exactly orthogonal axes (integer quaternions) and float-rounded rotations (as a scene file gives).
TEST(EllipsoidTest, RaysLeavingTheSurfaceNeverSelfIntersect) {
  Rng rng(31337);
  int inward = 0;
  LD maxRel = 0, maxBackward = 0;
  for (int i = 0; i < 6000; ++i) {
    EllipsoidCase ec = randomEllipsoid(rng, 1e3, 1e3);
    const bool rounded = i % 2 == 1;
    if (rounded) {  // re-rotate by a float rotation: axes orthogonal only to rounding
      const Mat3 rot = Mat3::rotationXYZDegrees(Vec3(float(rng.uni(0, 360)), float(rng.uni(0, 360)), float(rng.uni(0, 360))));
      for (auto& a : ec.a) a = rot * a;
      ec.finish();
    }
    // Known limit: offsetting along the normal only works where float resolves the surface, i.e.
    // the smallest radius of curvature a_min^2 / a_max (a pancake's rim, a needle's tip) exceeds
    // a few times the error box ~gamma2 |p|. Keep the centre close enough for that (at ratio 1e3
    // this allows |c| up to about a_max; at ratio 10, |c| up to ~2e4 a_max).
    const LD aMax = maxAxisLength(ec), aMin = std::sqrt(std::min({ec.len2[0], ec.len2[1], ec.len2[2]}));
    const LD maxC = std::max<LD>(aMin * aMin / aMax / (4 * gammaBound(2)) - aMax, 0);
    if (lengthL(LV(ec.c)) > maxC) ec.c = toF(LV(ec.c) * (maxC / lengthL(LV(ec.c))));
    const Ellipsoid ell(ec.c, ec.a[0], ec.a[1], ec.a[2]);
    const LV c(ec.c);
    const Vec3 of = toF(c + toWorldRef(ec, rng.dir() * rng.uni(1.5, 6)));
    const Vec3 df = toF(c + toWorldRef(ec, rng.inBall() * 0.9) - LV(of));
    float t;
    if (!ell.intersect({of, df}, 0, kInf, t)) continue;
    const SurfaceHit h = ell.surface({of, df}, t);
    for (int k = 0; k < 4; ++k) {
      const LD cmin = k < 2 ? 0.05 : 1e-3, cmax = k < 2 ? 1.0 : 0.05;
      const Vec3 win = directionWithCosine(rng, h.ng, -cmax, -cmin);
      const Vec3 oin = offsetRayOrigin(h.p, h.pError, h.ng, win);
      const UnitSolve refIn = ellipsoidRef(ec, oin, win, 0);
      EXPECT_TRUE(refIn.inside) << "offset origin not inside, case " << i;
      float tin = -1;
      ASSERT_TRUE(ell.intersect({oin, win}, 0, kInf, tin))
          << "inward ray missed, case " << i << " rounded=" << rounded << " k=" << k
          << " cos=" << dot(normalize(win), h.ng) << " inside=" << refIn.inside << " refT=" << double(refIn.t)
          << " lens " << std::sqrt(double(ec.len2[0])) << " " << std::sqrt(double(ec.len2[1])) << " "
          << std::sqrt(double(ec.len2[2])) << " |c|=" << length(ec.c) << " p=" << h.p.x << "," << h.p.y << ","
          << h.p.z << " pErr=" << h.pError.x << "," << h.pError.y << "," << h.pError.z
          << " uv=" << h.uv.x << "," << h.uv.y;
      ASSERT_TRUE(refIn.hit);
      const LD rel = std::fabs(tin - refIn.tFar) / refIn.tFar;
      const LD epsF = std::numeric_limits<float>::epsilon() / 2;
      const LD unit = epsF * (lengthL(LV(oin) - LV(ec.c)) + refIn.tFar * lengthL(LV(win)) + maxAxisLength(ec));
      const LD backward = std::fabs(tin - refIn.tFar) / (tSensitivity(ec, LV(oin), LV(win), refIn.tFar, unit) +
                                                        1e-7L * refIn.tFar);
      maxRel = std::max(maxRel, rel);
      maxBackward = std::max(maxBackward, backward);
      EXPECT_LT(backward, 4) << "inward ray did not find the far side, case " << i << " t=" << tin
                              << " ref=" << double(refIn.tFar);
      EXPECT_GT(tin, 0.5 * refIn.tFar) << "self-hit, case " << i;
      ++inward;
      const Vec3 wout = directionWithCosine(rng, h.ng, cmin, cmax);
      const Vec3 oout = offsetRayOrigin(h.p, h.pError, h.ng, wout);
      EXPECT_FALSE(ellipsoidRef(ec, oout, wout, 0).inside) << "case " << i;
      float tout = -1;
      EXPECT_FALSE(ell.intersect({oout, wout}, 0, kInf, tout))
          << "self-hit leaving outward, case " << i << " t=" << tout << " rounded=" << rounded << " k=" << k
          << " cos=" << dot(normalize(wout), h.ng) << " lens " << std::sqrt(double(ec.len2[0])) << " "
          << std::sqrt(double(ec.len2[1])) << " " << std::sqrt(double(ec.len2[2])) << " |c|=" << length(ec.c)
          << " uv=" << h.uv.x << "," << h.uv.y << " refOutside=" << !ellipsoidRef(ec, oout, wout, 0).inside;
    }
  }
  EXPECT_GT(inward, 10000);
  std::printf("[ellipsoid] leaving rays: %d inward, far side max rel t %.3Le, backward error %.2Lf\n", inward, maxRel,
              maxBackward);
}

}  // namespace
