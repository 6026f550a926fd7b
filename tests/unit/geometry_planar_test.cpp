// Known-answer tests for Plane and Rectangle (parallelogram): random rays against closed-form
// long-double solves, degenerate and grazing rays, bounds, and rays leaving the surface.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

#include "core/geometry/plane.h"
#include "core/geometry/ray.h"
#include "core/geometry/rectangle.h"
#include "support/long_double.h"

using namespace specula;

namespace {

using test::LD;
using test::LV;
using test::Rng;
constexpr float kInf = std::numeric_limits<float>::infinity();

// ---------------- Plane ----------------

struct PlaneCase {
  Vec3 point, normal, uAxis;
  Vec2 scale;
  LV n, u, v;  // reference frame (long double), from the spec
};

// Reference frame per the scene format: n = normal / |normal|; u = u_axis minus its normal part
// (or, when u_axis is zero, the world axis least aligned with n, Gram-Schmidt), v = n x u.
PlaneCase makePlane(Vec3 point, Vec3 normal, Vec3 uAxis, Vec2 scale) {
  PlaneCase pc{point, normal, uAxis, scale, {}, {}, {}};
  pc.n = normalizeL(LV(normal));
  LV ua = LV(uAxis);
  if (uAxis == Vec3(0.0f)) {
    const LV an = absL(pc.n);
    ua = an.x <= an.y && an.x <= an.z ? LV(1, 0, 0) : (an.y <= an.z ? LV(0, 1, 0) : LV(0, 0, 1));
  }
  pc.u = normalizeL(ua - pc.n * dotL(ua, pc.n));
  pc.v = crossL(pc.n, pc.u);
  return pc;
}

PlaneCase randomPlane(Rng& rng) {
  const Vec3 point = toF(rng.dir() * rng.logUni(1e-2, 1e3));
  Vec3 normal = toF(rng.dir() * rng.logUni(1e-2, 1e2));  // need not be unit
  const int kind = rng.integer(0, 5);
  if (kind == 0) normal = Vec3(0, float(rng.logUni(0.1, 10)), 0);  // axis-aligned
  if (kind == 1) normal = Vec3(0, 0, -1);
  Vec3 uAxis(0.0f);
  if (rng.integer(0, 1)) uAxis = toF(rng.dir() * rng.logUni(0.1, 10));
  const Vec2 scale(float(rng.logUni(0.05, 20)), float(rng.logUni(0.05, 20)));
  return makePlane(point, normal, uAxis, scale);
}

// t where o + t d meets the plane through `point` with normal `normal`, exactly (as long double).
LD planeT(const PlaneCase& pc, LV o, LV d) {
  return dotL(LV(pc.normal), LV(pc.point) - o) / dotL(LV(pc.normal), d);
}

TEST(PlaneTest, RandomRaysMatchLongDoubleReference) {
  Rng rng(1001);
  int hits = 0, misses = 0;
  LD maxRelT = 0, maxN = 0, maxUV = 0, maxD = 0, maxDistOverBound = 0;
  for (int i = 0; i < 20000; ++i) {
    const PlaneCase pc = randomPlane(rng);
    const Plane plane(pc.point, pc.normal, pc.uAxis, pc.scale);
    const LV o = LV(pc.point) + rng.dir() * rng.logUni(1e-2, 1e3);
    const Vec3 of = toF(o), df = toF(rng.dir() * rng.logUni(1e-2, 1e2));
    const Ray ray{of, df};
    float t = -1;
    const bool hit = plane.intersect(ray, 0, kInf, t);
    const LD tRef = planeT(pc, LV(of), LV(df));
    const bool hitRef = tRef > 0 && std::isfinite(double(tRef));
    ASSERT_EQ(hit, hitRef) << "case " << i << " tRef " << double(tRef);
    if (!hit) {
      ++misses;
      continue;
    }
    ++hits;
    const LD relT = std::fabs(t - tRef) / tRef;
    maxRelT = std::max(maxRelT, relT);
    EXPECT_LT(relT, 1e-6L) << "case " << i;
    const SurfaceHit h = plane.surface(ray, t);
    // On the plane to within the error box.
    const LD dist = std::fabs(dotL(pc.n, LV(h.p) - LV(pc.point)));
    const LD bound = dotL(absL(LV(h.ng)), LV(h.pError));
    maxDistOverBound = std::max(maxDistOverBound, dist / bound);
    EXPECT_LE(dist, bound) << "case " << i;
    maxN = std::max(maxN, diffL(h.ng, pc.n));
    EXPECT_LT(diffL(h.ng, pc.n), 1e-6L);
    EXPECT_EQ(h.ns, h.ng);
    EXPECT_TRUE(h.hasUV);
    // uv: world units along u and v times uv_scale, at the exact hit.
    const LV pRef = LV(of) + LV(df) * tRef;
    const LD uRef = dotL(pRef - LV(pc.point), pc.u) * pc.scale.x;
    const LD vRef = dotL(pRef - LV(pc.point), pc.v) * pc.scale.y;
    const LD uvScale = (1 + lengthL(pRef - LV(pc.point))) * std::max(pc.scale.x, pc.scale.y);
    const LD errUV = std::max(std::fabs(h.uv.x - uRef), std::fabs(h.uv.y - vRef)) / uvScale;
    maxUV = std::max(maxUV, errUV);
    EXPECT_LT(errUV, 1e-6L) << "case " << i;
    // Tangents: finite differences of P(u, v) = point + u_axis u / su + v_axis v / sv.
    auto P = [&](LD u, LD v) { return LV(pc.point) + pc.u * (u / pc.scale.x) + pc.v * (v / pc.scale.y); };
    const LD e = 1e-3L;
    const LV fdU = (P(uRef + e, vRef) - P(uRef - e, vRef)) * (1 / (2 * e));
    const LV fdV = (P(uRef, vRef + e) - P(uRef, vRef - e)) * (1 / (2 * e));
    const LD errD = std::max(diffL(h.dpdu, fdU) / lengthL(fdU), diffL(h.dpdv, fdV) / lengthL(fdV));
    maxD = std::max(maxD, errD);
    EXPECT_LT(errD, 1e-6L) << "case " << i;
  }
  EXPECT_GT(hits, 5000);
  EXPECT_GT(misses, 5000);
  std::printf("[plane] hits %d misses %d: max rel t %.3Le, normal %.3Le, uv (relative) %.3Le, tangents %.3Le, "
              "distance / pError bound %.3Lf\n",
              hits, misses, maxRelT, maxN, maxUV, maxD, maxDistOverBound);
}

TEST(PlaneTest, KnownFrameAndUV) {
  // Normal +y: least aligned axis is x (first of the ties), so u = +x, v = n x u = -z.
  const Plane p(Vec3(1, 2, 3), Vec3(0, 5, 0), Vec3(0, 0, 0), Vec2(2, 0.5f));
  const Ray r{Vec3(4, 7, 1), Vec3(0, -2, 0)};
  float t;
  ASSERT_TRUE(p.intersect(r, 0, kInf, t));
  EXPECT_FLOAT_EQ(t, 2.5f);
  const SurfaceHit h = p.surface(r, t);
  EXPECT_EQ(h.p, Vec3(4, 2, 1));
  EXPECT_EQ(h.ng, Vec3(0, 1, 0));
  EXPECT_FLOAT_EQ(h.uv.x, 3 * 2.0f);   // (p - point).u = 3
  EXPECT_FLOAT_EQ(h.uv.y, 2 * 0.5f);   // (p - point).(-z) = 2
  EXPECT_EQ(h.dpdu, Vec3(0.5f, 0, 0));
  EXPECT_EQ(h.dpdv, Vec3(0, 0, -2.0f));
  // The defined side: hitting from below still reports +y.
  const Ray below{Vec3(4, -7, 1), Vec3(0, 1, 0)};
  ASSERT_TRUE(p.intersect(below, 0, kInf, t));
  EXPECT_EQ(p.surface(below, t).ng, Vec3(0, 1, 0));
  // A given u axis is projected into the plane and normalised.
  const Plane q(Vec3(0, 0, 0), Vec3(0, 0, 1), Vec3(3, 0, 4), Vec2(1, 1));
  const Ray r2{Vec3(2, 5, 1), Vec3(0, 0, -1)};
  ASSERT_TRUE(q.intersect(r2, 0, kInf, t));
  const SurfaceHit h2 = q.surface(r2, t);
  EXPECT_FLOAT_EQ(h2.uv.x, 2.0f);  // u = +x
  EXPECT_FLOAT_EQ(h2.uv.y, 5.0f);  // v = z x x = +y
  // tmax window.
  EXPECT_FALSE(p.intersect(r, 0, 2.0f, t));
  EXPECT_FALSE(p.intersect(r, 3.0f, kInf, t));
}

TEST(PlaneTest, ParallelRayIsAMissWithoutNaN) {
  const Plane p(Vec3(0, 1, 0), Vec3(0, 1, 0), Vec3(0.0f), Vec2(1, 1));
  float t = 123.0f;
  EXPECT_FALSE(p.intersect({Vec3(0, 2, 0), Vec3(1, 0, 0)}, 0, kInf, t));
  EXPECT_FALSE(p.intersect({Vec3(0, 1, 0), Vec3(0, 0, 1)}, 0, kInf, t));  // in the plane
  EXPECT_FALSE(p.intersect({Vec3(0, 1, 0), Vec3(0, 0, 0)}, 0, kInf, t));  // zero direction
  // Tilted normal with an exactly perpendicular direction.
  const Plane q(Vec3(1, 2, 3), Vec3(1, 1, 0), Vec3(0.0f), Vec2(1, 1));
  EXPECT_FALSE(q.intersect({Vec3(0, 0, 0), Vec3(1, -1, 0)}, 0, kInf, t));
  EXPECT_FALSE(q.intersect({Vec3(0, 0, 0), Vec3(0, 0, 1)}, 0, kInf, t));
  EXPECT_EQ(t, 123.0f);
  // Unusable inputs do not produce NaN frames.
  const Plane bad(Vec3(0, 0, 0), Vec3(0, 0, 0), Vec3(0, 0, 0), Vec2(1, 1));
  EXPECT_TRUE(isFinite(bad.normal()));
  const Plane parallelU(Vec3(0, 0, 0), Vec3(0, 0, 2), Vec3(0, 0, 7), Vec2(1, 1));
  ASSERT_TRUE(parallelU.intersect({Vec3(1, 1, 1), Vec3(0, 0, -1)}, 0, kInf, t));
  const SurfaceHit h = parallelU.surface({Vec3(1, 1, 1), Vec3(0, 0, -1)}, t);
  EXPECT_TRUE(isFinite(h.dpdu) && isFinite(h.dpdv) && std::isfinite(h.uv.x) && std::isfinite(h.uv.y));
  EXPECT_NEAR(length(h.dpdu), 1.0f, 1e-6f);
  EXPECT_NEAR(dot(h.dpdu, h.ng), 0.0f, 1e-6f);
}

TEST(PlaneTest, GrazingRayFarAwayHasFiniteExactT) {
  Rng rng(3);
  LD maxRel = 0;
  for (int i = 0; i < 2000; ++i) {
    const PlaneCase pc = randomPlane(rng);
    const Plane plane(pc.point, pc.normal, pc.uAxis, pc.scale);
    const LD h = rng.uni(0.5, 2);
    const LD slope = rng.logUni(1e-7, 1e-5);
    const Vec3 o = toF(LV(pc.point) + pc.n * h + pc.u * rng.uni(-10, 10));
    const LV tang = normalizeL(pc.u * rng.uni(-1, 1) + pc.v * rng.uni(-1, 1));
    const Vec3 d = toF(normalizeL(tang - pc.n * slope));
    float t = -1;
    ASSERT_TRUE(plane.intersect({o, d}, 0, kInf, t)) << "case " << i;
    ASSERT_TRUE(std::isfinite(t));
    const LD tRef = planeT(pc, LV(o), LV(d));
    ASSERT_GT(tRef, 1e4L);
    const LD rel = std::fabs(t - tRef) / tRef;
    maxRel = std::max(maxRel, rel);
    EXPECT_LT(rel, 1e-6L) << "case " << i;
    const SurfaceHit hit = plane.surface({o, d}, t);
    EXPECT_TRUE(isFinite(hit.p) && isFinite(hit.pError));
    EXPECT_LE(std::fabs(dotL(pc.n, LV(hit.p) - LV(pc.point))), dotL(absL(LV(hit.ng)), LV(hit.pError)));
  }
  // The classic case: unit height, slope 1e-6 -> t = 1e6.
  const Plane p(Vec3(0, 0, 0), Vec3(0, 1, 0), Vec3(0.0f), Vec2(1, 1));
  const Vec3 d = normalize(Vec3(1, -1e-6f, 0));
  float t;
  ASSERT_TRUE(p.intersect({Vec3(0, 1, 0), d}, 0, kInf, t));
  EXPECT_NEAR(t / (1.0 / (-double(d.y))), 1.0, 1e-7);
  EXPECT_NEAR(t, 1e6f, 1.0f);
  std::printf("[plane] grazing rays (t ~ 1e5..1e7): max rel t %.3Le\n", maxRel);
}

TEST(PlaneTest, BoundsAreFiniteAndContainThePlane) {
  Rng rng(8);
  for (int i = 0; i < 500; ++i) {
    PlaneCase pc = randomPlane(rng);
    if (i % 3 == 0) pc = makePlane(pc.point, Vec3(0, 0, float(rng.uni(0.5, 2))), Vec3(0.0f), Vec2(1, 1));
    if (i % 3 == 1) pc = makePlane(pc.point, Vec3(-1, 0, 0), Vec3(0.0f), Vec2(1, 1));
    const Plane plane(pc.point, pc.normal, pc.uAxis, pc.scale);
    const Bounds3 b = plane.bounds();
    ASSERT_TRUE(isFinite(b.lo) && isFinite(b.hi));
    ASSERT_TRUE(b.valid());
    for (int j = 0; j < 3; ++j) {
      EXPECT_GE(b.lo[j], -1.8e18f);  // Embree's limit
      EXPECT_LE(b.hi[j], 1.8e18f);
    }
    for (LD su : {-1e6L, 0.0L, 1e6L})
      for (LD sv : {-1e6L, 0.0L, 1e6L}) {
        const LV q = LV(pc.point) + pc.u * su + pc.v * sv;
        for (int j = 0; j < 3; ++j) {
          EXPECT_LE(b.lo[j], q[j]) << "case " << i;
          EXPECT_GE(b.hi[j], q[j]) << "case " << i;
        }
      }
    // Axis-aligned normal: thin along that axis.
    int zeros = 0, axis = 0;
    for (int j = 0; j < 3; ++j) (pc.normal[j] == 0 ? ++zeros : axis = j);
    if (zeros == 2) {
      EXPECT_LT(b.hi[axis] - b.lo[axis], 2.01e-3f * std::fabs(pc.point[axis]) + 1e-5f);
      EXPECT_LE(b.lo[axis], pc.point[axis]);
      EXPECT_GE(b.hi[axis], pc.point[axis]);
    }
  }
}

// From a hit, any ray leaving by either side (offset with offsetRayOrigin) must not hit the
// plane again, and the offset origin must be strictly on the side it leaves by.
TEST(PlaneTest, RaysLeavingTheSurfaceNeverSelfIntersect) {
  Rng rng(4);
  int tested = 0;
  for (int i = 0; i < 5000; ++i) {
    const PlaneCase pc = randomPlane(rng);
    const Plane plane(pc.point, pc.normal, pc.uAxis, pc.scale);
    const Vec3 of = toF(LV(pc.point) + rng.dir() * rng.logUni(1e-2, 1e4));
    const Vec3 df = toF(LV(pc.point) + pc.u * rng.uni(-1e3, 1e3) + pc.v * rng.uni(-1e3, 1e3) - LV(of));
    float t;
    if (!plane.intersect({of, df}, 0, kInf, t)) continue;
    const SurfaceHit h = plane.surface({of, df}, t);
    for (int k = 0; k < 4; ++k) {
      LV w = rng.dir();
      if (k >= 2) w = normalizeL(w - pc.n * (dotL(w, pc.n) * (1 - 1e-3)));  // grazing
      const Vec3 wf = toF(w * rng.logUni(1e-2, 1e2));
      const Vec3 o2 = offsetRayOrigin(h.p, h.pError, h.ng, wf);
      const LD side = dotL(pc.n, LV(o2) - LV(pc.point)) * dotL(pc.n, LV(wf));
      EXPECT_GT(side, 0) << "offset origin on the wrong side, case " << i;
      float t2 = -1;
      EXPECT_FALSE(plane.intersect({o2, wf}, 0, kInf, t2)) << "self-hit, case " << i << " t=" << t2;
      ++tested;
    }
  }
  EXPECT_GT(tested, 8000);
}

// ---------------- Rectangle ----------------

struct RectCase {
  Vec3 corner, eu, ev;
};

RectCase randomRect(Rng& rng) {
  RectCase rc;
  rc.corner = toF(rng.dir() * rng.logUni(1e-2, 1e3));
  const LD size = rng.logUni(1e-2, 1e2);
  const LV a = rng.dir();
  LV b = rng.dir();
  // Angle between the edges anywhere from 10 to 170 degrees: a general parallelogram.
  const LD angle = rng.uni(10, 170) * 3.14159265358979323846L / 180;
  b = normalizeL(b - a * dotL(a, b));
  const LV bv = a * std::cos(angle) + b * std::sin(angle);
  rc.eu = toF(a * (size * rng.logUni(0.1, 10)));
  rc.ev = toF(bv * (size * rng.logUni(0.1, 10)));
  return rc;
}

// Exact (s, t, rayT) of o + rayT d in the parallelogram's plane: Gram-matrix solve in long double.
struct RectRef {
  LD t, s, v;
};
RectRef rectRef(const RectCase& rc, LV o, LV d) {
  const LV eu(rc.eu), ev(rc.ev), n = crossL(eu, ev);
  RectRef r;
  r.t = dotL(n, LV(rc.corner) - o) / dotL(n, d);
  const LV q = o + d * r.t - LV(rc.corner);
  const LD g11 = dotL(eu, eu), g12 = dotL(eu, ev), g22 = dotL(ev, ev);
  const LD b1 = dotL(eu, q), b2 = dotL(ev, q), det = g11 * g22 - g12 * g12;
  r.s = (b1 * g22 - b2 * g12) / det;
  r.v = (g11 * b2 - g12 * b1) / det;
  return r;
}

TEST(RectangleTest, RandomRaysMatchLongDoubleReference) {
  Rng rng(2024);
  int hits = 0, misses = 0, disagreements = 0;
  LD maxRelT = 0, maxN = 0, maxUV = 0, maxP = 0, maxDistOverBound = 0, maxEdgeDisagree = 0;
  for (int i = 0; i < 20000; ++i) {
    const RectCase rc = randomRect(rng);
    const Rectangle rect(rc.corner, rc.eu, rc.ev);
    const LV n = normalizeL(crossL(LV(rc.eu), LV(rc.ev)));
    // Aim at (s, t) in [-0.25, 1.25]^2 from either side.
    const LV target = LV(rc.corner) + LV(rc.eu) * rng.uni(-0.25, 1.25) + LV(rc.ev) * rng.uni(-0.25, 1.25);
    const LD size = lengthL(LV(rc.eu)) + lengthL(LV(rc.ev));
    const LV o = target + normalizeL(n * rng.uni(-1, 1) + rng.dir() * 0.7) * (size * rng.logUni(0.05, 20));
    const Vec3 of = toF(o), df = toF((target - LV(of)) * rng.logUni(1e-2, 1e2));
    const Ray ray{of, df};
    float t = -1;
    const bool hit = rect.intersect(ray, 0, kInf, t);
    const RectRef ref = rectRef(rc, LV(of), LV(df));
    const bool hitRef = ref.t > 0 && ref.s >= 0 && ref.s <= 1 && ref.v >= 0 && ref.v <= 1;
    if (hit != hitRef) {
      ++disagreements;
      const LD edge = std::min({std::fabs(ref.s), std::fabs(ref.s - 1), std::fabs(ref.v), std::fabs(ref.v - 1)});
      maxEdgeDisagree = std::max(maxEdgeDisagree, edge);
      EXPECT_LT(edge, 1e-6L) << "hit/miss disagreement away from the edges, case " << i;
      continue;
    }
    if (!hit) {
      ++misses;
      continue;
    }
    ++hits;
    const LD relT = std::fabs(t - ref.t) / ref.t;
    maxRelT = std::max(maxRelT, relT);
    EXPECT_LT(relT, 1e-6L) << "case " << i;
    const SurfaceHit h = rect.surface(ray, t);
    maxN = std::max(maxN, diffL(h.ng, n));
    EXPECT_LT(diffL(h.ng, n), 1e-6L);
    EXPECT_EQ(h.ns, h.ng);
    EXPECT_TRUE(h.hasUV);
    // surface() gets t rounded to float: the point slides ~eps t |d| along the ray, and (s, t)
    // move by that times the dual-basis lengths 1 / (|edge| sin(angle)).
    const LV nn = crossL(LV(rc.eu), LV(rc.ev));
    const LD dual = std::max(lengthL(crossL(LV(rc.ev), nn)), lengthL(crossL(nn, LV(rc.eu)))) / dotL(nn, nn);
    const LD tolUV = 1e-6L + 2 * (std::numeric_limits<float>::epsilon() / 2) * ref.t * lengthL(LV(df)) * dual;
    const LD errUV = std::max(std::fabs(h.uv.x - ref.s), std::fabs(h.uv.y - ref.v));
    maxUV = std::max(maxUV, errUV / tolUV);
    EXPECT_LT(errUV, tolUV) << "case " << i;
    // dp/du, dp/dv are the edges (finite differences of the affine map are exact).
    EXPECT_EQ(h.dpdu, rc.eu);
    EXPECT_EQ(h.dpdv, rc.ev);
    // Point: on the parallelogram within pError; close to the exact hit.
    const LV pRef = LV(of) + LV(df) * ref.t;
    maxP = std::max(maxP, diffL(h.p, pRef) / (size + lengthL(LV(rc.corner))));
    EXPECT_LT(diffL(h.p, pRef) / (size + lengthL(LV(rc.corner))), 1e-6L) << "case " << i;
    const LD dist = std::fabs(dotL(n, LV(h.p) - LV(rc.corner)));
    const LD bound = dotL(absL(LV(h.ng)), LV(h.pError));
    maxDistOverBound = std::max(maxDistOverBound, dist / bound);
    EXPECT_LE(dist, bound) << "case " << i;
  }
  EXPECT_GT(hits, 5000);
  EXPECT_GT(misses, 2000);
  std::printf("[rectangle] hits %d misses %d disagreements %d (max edge distance %.2Le): max rel t %.3Le, "
              "normal %.3Le, uv err / conditioned tol %.3Lf, point (relative) %.3Le, distance / pError bound %.3Lf\n",
              hits, misses, disagreements, maxEdgeDisagree, maxRelT, maxN, maxUV, maxP, maxDistOverBound);
}

// intersectLanes (the camera packets' test) against intersect() lane by lane: the same hit and, bit
// for bit, the same t, on random rays and on every early exit of intersect(): parallel rays, a zero
// direction, non-finite components, the plane behind or under the origin, tmin > 0, a short tmax.
TEST(RectangleTest, PacketTestMatchesTheSingleRayTestBitForBit) {
  Rng rng(580);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  int hits = 0, lanes = 0;
  for (int packet = 0; packet < 4000; ++packet) {
    const RectCase rc = randomRect(rng);
    const Rectangle rect(rc.corner, rc.eu, rc.ev);
    const LV n = normalizeL(crossL(LV(rc.eu), LV(rc.ev)));
    const LD size = lengthL(LV(rc.eu)) + lengthL(LV(rc.ev));
    const int count = rng.integer(1, RayLanes::kMaxLanes);
    float ox[8], oy[8], oz[8], dx[8], dy[8], dz[8], tmin[8], tmax[8];
    for (int i = 0; i < count; ++i) {
      const LV target = LV(rc.corner) + LV(rc.eu) * rng.uni(-0.25, 1.25) + LV(rc.ev) * rng.uni(-0.25, 1.25);
      const LV o = target + normalizeL(n * rng.uni(-1, 1) + rng.dir() * 0.7) * (size * rng.logUni(0.05, 20));
      Vec3 of = toF(o), df = toF((target - LV(of)) * rng.logUni(1e-2, 1e2));
      tmin[i] = 0.0f;
      tmax[i] = kInf;
      switch (rng.integer(0, 9)) {
        case 0: df = -df; break;                                    // the plane behind the origin
        case 1: df = toF(crossL(n, rng.dir())); break;              // (nearly) parallel to the plane
        case 2: df = Vec3(0.0f); break;
        case 3: of = toF(target); break;                            // starts on the plane
        case 4: tmin[i] = float(rng.uni(0.2, 1.2)); break;          // tmin > 0: no sign shortcut
        case 5: tmax[i] = float(rng.uni(0.5, 1.5)); break;          // may end before the plane
        case 6: (rng.integer(0, 1) ? df.y : of.x) = rng.integer(0, 1) ? nan : kInf; break;
        default: break;
      }
      ox[i] = of.x, oy[i] = of.y, oz[i] = of.z, dx[i] = df.x, dy[i] = df.y, dz[i] = df.z;
    }
    int hit[8];
    float t[8];
    rect.intersectLanes({ox, oy, oz, dx, dy, dz, tmin, tmax}, count, hit, t);
    for (int i = 0; i < count; ++i, ++lanes) {
      float tOne = -1;
      const bool one = rect.intersect({{ox[i], oy[i], oz[i]}, {dx[i], dy[i], dz[i]}}, tmin[i], tmax[i], tOne);
      ASSERT_EQ(hit[i] != 0, one) << "packet " << packet << " lane " << i;
      if (!one) continue;
      ++hits;
      uint32_t a, b;
      std::memcpy(&a, &t[i], 4);
      std::memcpy(&b, &tOne, 4);
      EXPECT_EQ(a, b) << "packet " << packet << " lane " << i;
    }
  }
  EXPECT_GT(hits, lanes / 5);
  EXPECT_LT(hits, lanes * 4 / 5);
}

TEST(RectangleTest, KnownParallelogram) {
  // Skewed: corner (1,0,0), eu = (2,0,0), ev = (1,1,0); normal +z, area 2.
  const Rectangle r(Vec3(1, 0, 0), Vec3(2, 0, 0), Vec3(1, 1, 0));
  EXPECT_EQ(r.normal(), Vec3(0, 0, 1));
  EXPECT_FLOAT_EQ(r.area(), 2.0f);
  EXPECT_EQ(r.pointAt(0.5f, 0.5f), Vec3(2.5f, 0.5f, 0));
  float t;
  // (s, t) = (0.25, 0.5) -> (1 + 0.5 + 0.5, 0.5, 0) = (2, 0.5, 0).
  const Ray ray{Vec3(2, 0.5f, 3), Vec3(0, 0, -1)};
  ASSERT_TRUE(r.intersect(ray, 0, kInf, t));
  EXPECT_FLOAT_EQ(t, 3.0f);
  const SurfaceHit h = r.surface(ray, t);
  EXPECT_FLOAT_EQ(h.uv.x, 0.25f);
  EXPECT_FLOAT_EQ(h.uv.y, 0.5f);
  EXPECT_EQ(h.p, Vec3(2, 0.5f, 0));
  // (1.2, 0.5, 0) is inside the bounding box but outside the skewed parallelogram (s < 0).
  EXPECT_FALSE(r.intersect({Vec3(1.2f, 0.5f, 3), Vec3(0, 0, -1)}, 0, kInf, t));
  // (3.4, 0.5): s = (3.4 - 1 - 0.5) / 2 = 0.95, inside; (4.2, 0.9): s = (4.2 - 1 - 0.9) / 2 = 1.15, out.
  ASSERT_TRUE(r.intersect({Vec3(3.4f, 0.5f, 3), Vec3(0, 0, -1)}, 0, kInf, t));
  EXPECT_NEAR(r.surface({Vec3(3.4f, 0.5f, 3), Vec3(0, 0, -1)}, t).uv.x, 0.95f, 1e-6f);
  EXPECT_FALSE(r.intersect({Vec3(4.2f, 0.9f, 3), Vec3(0, 0, -1)}, 0, kInf, t));
  // Parallel and zero-area cases miss without NaN.
  EXPECT_FALSE(r.intersect({Vec3(2, 0.5f, 3), Vec3(1, 0, 0)}, 0, kInf, t));
  const Rectangle flat(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0));
  EXPECT_FALSE(flat.intersect({Vec3(0.5f, 0, 1), Vec3(0, 0, -1)}, 0, kInf, t));
  EXPECT_TRUE(isFinite(flat.normal()));
  const Bounds3 b = r.bounds();
  EXPECT_LE(b.lo.x, 1.0f);
  EXPECT_GE(b.hi.x, 4.0f);
  EXPECT_GE(b.hi.y, 1.0f);
  EXPECT_LE(b.lo.z, 0.0f);
  EXPECT_GE(b.hi.z, 0.0f);
}

// A closed parallelepiped built from six parallelograms (outward normals): a ray entering from a
// hit on one face must reach the far face at the exact t; any ray leaving must miss everything.
TEST(RectangleTest, RaysLeavingTheSurfaceNeverSelfIntersect) {
  Rng rng(55);
  int inward = 0;
  LD maxRel = 0;
  for (int i = 0; i < 2000; ++i) {
    const RectCase rc = randomRect(rng);
    const LV a(rc.eu), b(rc.ev);
    LV c = normalizeL(crossL(a, b)) * (lengthL(a) * rng.logUni(0.1, 10));
    c = c + a * rng.uni(-0.3, 0.3);  // slanted third edge
    const Vec3 o0 = rc.corner, ea = rc.eu, eb = rc.ev, ec = toF(c);
    const Vec3 o1 = toF(LV(o0) + a + b + c);  // opposite corner
    // Only boxes that float resolves: every thickness at least ~1000 ulps of the coordinates.
    const LD vol = std::fabs(dotL(crossL(a, b), c));
    const LD thin = std::min({vol / lengthL(crossL(a, b)), vol / lengthL(crossL(b, c)), vol / lengthL(crossL(c, a))});
    if (thin < 1e3L * std::numeric_limits<float>::epsilon() * (lengthL(LV(o0)) + lengthL(a) + lengthL(b) + lengthL(c))) continue;
    // Faces with outward normals (eu x ev points out).
    const Rectangle faces[6] = {Rectangle(o0, eb, ea), Rectangle(o0, ea, ec), Rectangle(o0, ec, eb),
                                Rectangle(o1, -ea, -eb), Rectangle(o1, -ec, -ea), Rectangle(o1, -eb, -ec)};
    auto trace = [&](Vec3 o, Vec3 d, int& face) {
      float best = kInf, t;
      face = -1;
      for (int f = 0; f < 6; ++f)
        if (faces[f].intersect({o, d}, 0, best, t)) best = t, face = f;
      return best;
    };
    const LV center = LV(o0) + (a + b + c) * 0.5L;
    const Vec3 of = toF(center + rng.dir() * (3 * (lengthL(a) + lengthL(b) + lengthL(c))));
    const Vec3 df = toF(center + (a * rng.uni(-0.4, 0.4) + b * rng.uni(-0.4, 0.4) + c * rng.uni(-0.4, 0.4)) - LV(of));
    int f0;
    const float t0 = trace(of, df, f0);
    ASSERT_GE(f0, 0);
    const SurfaceHit h = faces[f0].surface({of, df}, t0);
    // At an edge with an acute dihedral angle the offset along this face's normal can leave the
    // box through the neighbouring face: only hits clear of the edges are used.
    if (std::min({h.uv.x, 1 - h.uv.x, h.uv.y, 1 - h.uv.y}) < 1e-4f) continue;
    for (int k = 0; k < 4; ++k) {
      LV w = rng.dir();
      if (dotL(w, LV(h.ng)) > 0) w = w * -1;
      const Vec3 win = toF(w);
      const Vec3 oin = offsetRayOrigin(h.p, h.pError, h.ng, win);
      // Exact: nearest positive hit over the faces, by the long-double reference.
      LD tRef = std::numeric_limits<LD>::infinity(), edgeDist = 1;
      for (int f = 0; f < 6; ++f) {
        const RectCase fc{faces[f].corner(), faces[f].edgeU(), faces[f].edgeV()};
        const RectRef r = rectRef(fc, LV(oin), LV(win));
        if (r.t > 0 && r.s >= -1e-6 && r.s <= 1 + 1e-6 && r.v >= -1e-6 && r.v <= 1 + 1e-6 && r.t < tRef) {
          tRef = r.t;
          edgeDist = std::min({std::fabs(r.s), std::fabs(r.s - 1), std::fabs(r.v), std::fabs(r.v - 1)});
        }
      }
      int f1;
      const float t1 = trace(oin, win, f1);
      // The six faces are separate primitives with rounded corners: not watertight along edges.
      if (f1 < 0 && edgeDist < 1e-5) continue;
      ASSERT_GE(f1, 0) << "inward ray escaped, case " << i << " edge distance " << double(edgeDist);
      EXPECT_NE(f1, f0) << "self-hit, case " << i;
      maxRel = std::max(maxRel, std::fabs(t1 - tRef) / tRef);
      EXPECT_LT(std::fabs(t1 - tRef) / tRef, 1e-5L) << "case " << i;
      ++inward;
      const Vec3 wout = -win;
      const Vec3 oout = offsetRayOrigin(h.p, h.pError, h.ng, wout);
      int f2;
      trace(oout, wout, f2);
      EXPECT_EQ(f2, -1) << "leaving ray hit face " << f2 << ", case " << i;
      float tt;
      EXPECT_FALSE(faces[f0].intersect({offsetRayOrigin(h.p, h.pError, h.ng, win), win}, 0, kInf, tt));
    }
  }
  EXPECT_GT(inward, 7000);
  std::printf("[rectangle] box of six parallelograms: %d inward rays, far face max rel t %.3Le\n", inward, maxRel);
}

}  // namespace
