// Case 3: ray origins on and very near a sphere, an ellipsoid, a plane, a rectangle and a closed
// triangle mesh, at sizes 1e-3 .. 1e3, centred at the origin, near it (|c| ~ 20) and far from it
// (|c| ~ 2e4). Shapes smaller than 64 ulps of their position are skipped: below that the error box
// of a point on the shape is as large as the shape, and "the far side" has no float meaning.
//
// Correct answers (every reference is a long-double solve on the same float inputs):
//  * A ray leaving a hit point (origin = offsetRayOrigin(p, pError, ng, w), as the integrator does)
//    never hits its own surface again when it leaves outward (all shapes here are convex or flat;
//    the reference confirms the offset origin is on the leaving side), and a ray leaving inward
//    through a closed shape hits the far side at the reference distance, within
//    1e-6 t + 4 |o - p| / |cos|: the offset |o - p| moves the start of a chord of inclination cos
//    by |o - p| / |cos|. Offsets (measured, in ulps of the hit point's largest coordinate): <= 8
//    for the analytic shapes, <= 16 for triangles (pbrt's gamma7 bound, which Embree's float
//    triangle test needs).
//  * A float origin at a signed distance of k ulps (k = 1 .. 4096) from the surface, in any
//    direction, finds exactly the next hit of the long-double reference: the same hit / miss, and the
//    same t to 1e-6 relative. The analytic solves run in double on the ray relative to the shape,
//    so even one ulp off the surface is on a definite side.
//  * Thin gaps: a second surface parallel to the first, kGapUlps = 4 ulps of the coordinates away,
//    is found by rays leaving the first one (the offset never jumps it; at 2 ulps it does).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>

#include "core/embree/embree_scene.h"
#include "core/geometry/ellipsoid.h"
#include "core/geometry/plane.h"
#include "core/geometry/rectangle.h"
#include "core/geometry/sphere.h"
#include "support/robustness_scenes.h"

namespace specula {
namespace {

using test::LD;
using test::LV;
using test::Rng;
using test::toF;
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr double kGapUlps = 4;

// A shape under test: the engine's float solve and reconstruction, and the long-double reference.
struct Subject {
  std::string name;
  bool closed;  // closed convex (inward rays must find the far side) or flat (one surface)
  std::function<bool(const Ray&, float, float, float&)> intersect;
  std::function<SurfaceHit(const Ray&, float)> surface;
  std::function<LD(LV)> signedDistanceish;  // > 0 outside / above, < 0 inside / below (any monotone measure)
  std::function<bool(LV, LV, LD&)> nextHit;  // first root t > 0 of the exact surface
  std::function<LV(Rng&)> samplePoint;      // exact point on the surface
  std::function<LV(LV)> normalAt;           // exact outward unit normal at a surface point
  LD size;                                  // characteristic length
  LV center;
};

Subject sphereSubject(Vec3 c, float r) {
  auto s = std::make_shared<Sphere>(c, r);
  Subject sub;
  sub.name = "sphere r=" + std::to_string(r) + " c.x=" + std::to_string(c.x);
  sub.closed = true;
  sub.intersect = [s](const Ray& ray, float a, float b, float& t) { return s->intersect(ray, a, b, t); };
  sub.surface = [s](const Ray& ray, float t) { return s->surface(ray, t); };
  const LV C(c);
  const LD R = r;
  sub.signedDistanceish = [C, R](LV p) { return test::lengthL(p - C) - R; };
  sub.nextHit = [C, R](LV o, LV d, LD& t) {
    LD t0, t1;
    if (!test::sphereRootsL(o, d, C, R, t0, t1)) return false;
    if (t0 > 0) t = t0;
    else if (t1 > 0) t = t1;
    else return false;
    return true;
  };
  sub.samplePoint = [C, R](Rng& rng) { return C + rng.dir() * R; };
  sub.normalAt = [C](LV p) { return test::normalizeL(p - C); };
  sub.size = R;
  sub.center = C;
  return sub;
}

// Ellipsoid c + M u, |u| = 1, M = [a0 a1 a2]; the reference inverts M exactly in long double.
Subject ellipsoidSubject(Vec3 c, Vec3 a0, Vec3 a1, Vec3 a2) {
  auto e = std::make_shared<Ellipsoid>(c, a0, a1, a2);
  Subject sub;
  sub.name = "ellipsoid |a|=" + std::to_string(length(a0)) + "," + std::to_string(length(a1)) + "," +
             std::to_string(length(a2)) + " c.x=" + std::to_string(c.x);
  sub.closed = true;
  sub.intersect = [e](const Ray& ray, float a, float b, float& t) { return e->intersect(ray, a, b, t); };
  sub.surface = [e](const Ray& ray, float t) { return e->surface(ray, t); };
  const LV C(c), A0(a0), A1(a1), A2(a2);
  const LD det = test::dotL(A0, test::crossL(A1, A2));
  const LV r0 = test::crossL(A1, A2) * (1 / det), r1 = test::crossL(A2, A0) * (1 / det),
           r2 = test::crossL(A0, A1) * (1 / det);
  auto toLocal = [r0, r1, r2](LV v) { return LV(test::dotL(r0, v), test::dotL(r1, v), test::dotL(r2, v)); };
  sub.signedDistanceish = [C, toLocal](LV p) { return test::lengthL(toLocal(p - C)) - 1; };
  sub.nextHit = [C, toLocal](LV o, LV d, LD& t) {
    LD t0, t1;
    if (!test::sphereRootsL(toLocal(o - C), toLocal(d), LV(0, 0, 0), 1, t0, t1)) return false;
    if (t0 > 0) t = t0;
    else if (t1 > 0) t = t1;
    else return false;
    return true;
  };
  sub.samplePoint = [C, A0, A1, A2](Rng& rng) {
    const LV u = rng.dir();
    return C + A0 * u.x + A1 * u.y + A2 * u.z;
  };
  sub.normalAt = [C, r0, r1, r2, toLocal](LV p) {
    const LV u = toLocal(p - C);  // M^-T u
    return test::normalizeL(LV(r0.x * u.x + r1.x * u.y + r2.x * u.z, r0.y * u.x + r1.y * u.y + r2.y * u.z,
                               r0.z * u.x + r1.z * u.y + r2.z * u.z));
  };
  sub.size = std::min({test::lengthL(A0), test::lengthL(A1), test::lengthL(A2)});
  sub.center = C;
  return sub;
}

Subject planeSubject(Vec3 point, Vec3 normal, LD size) {
  auto pl = std::make_shared<Plane>(point, normal, Vec3(0.0f), Vec2(1, 1));
  Subject sub;
  sub.name = "plane point.x=" + std::to_string(point.x);
  sub.closed = false;
  sub.intersect = [pl](const Ray& ray, float a, float b, float& t) { return pl->intersect(ray, a, b, t); };
  sub.surface = [pl](const Ray& ray, float t) { return pl->surface(ray, t); };
  const LV P(point), N = test::normalizeL(LV(normal));
  sub.signedDistanceish = [P, N](LV p) { return test::dotL(N, p - P); };
  sub.nextHit = [P, N](LV o, LV d, LD& t) {
    const LD den = test::dotL(N, d);
    if (den == 0) return false;
    t = test::dotL(N, P - o) / den;
    return t > 0;
  };
  LV u = test::normalizeL(test::crossL(N, std::fabs(N.x) < 0.9 ? LV(1, 0, 0) : LV(0, 1, 0)));
  LV v = test::crossL(N, u);
  sub.samplePoint = [P, u, v, size](Rng& rng) { return P + u * (rng.uni(-1, 1) * size) + v * (rng.uni(-1, 1) * size); };
  sub.normalAt = [N](LV) { return N; };
  sub.size = size;
  sub.center = P;
  return sub;
}

Subject rectangleSubject(Vec3 corner, Vec3 eu, Vec3 ev) {
  auto rc = std::make_shared<Rectangle>(corner, eu, ev);
  Subject sub;
  sub.name = "rectangle |eu|=" + std::to_string(length(eu)) + " corner.x=" + std::to_string(corner.x);
  sub.closed = false;
  sub.intersect = [rc](const Ray& ray, float a, float b, float& t) { return rc->intersect(ray, a, b, t); };
  sub.surface = [rc](const Ray& ray, float t) { return rc->surface(ray, t); };
  const LV C(corner), U(eu), V(ev);
  const LV Nraw = test::crossL(U, V);
  const LV N = test::normalizeL(Nraw);
  sub.signedDistanceish = [C, N](LV p) { return test::dotL(N, p - C); };
  sub.nextHit = [C, U, V, Nraw](LV o, LV d, LD& t) {
    const LD den = test::dotL(Nraw, d);
    if (den == 0) return false;
    t = test::dotL(Nraw, C - o) / den;
    if (!(t > 0)) return false;
    const LV q = o + d * t - C;
    const LD n2 = test::dotL(Nraw, Nraw);
    const LD s = test::dotL(test::crossL(V, Nraw), q) / n2, w = test::dotL(test::crossL(Nraw, U), q) / n2;
    return s >= 0 && s <= 1 && w >= 0 && w <= 1;
  };
  sub.samplePoint = [C, U, V](Rng& rng) { return C + U * rng.uni(0.02, 0.98) + V * rng.uni(0.02, 0.98); };
  sub.normalAt = [N](LV) { return N; };
  sub.size = std::min(test::lengthL(U), test::lengthL(V));
  sub.center = C + U * 0.5 + V * 0.5;
  return sub;
}

// Centres: the origin, near it, and far from it. A shape is only meaningful where it is much larger
// than the float grid at its position: sizes below kMinSizeUlps ulps of |c| are skipped (a sphere of
// radius 1e-3 at 2e4 is half an ulp wide: the error box of a point on it is larger than the sphere).
constexpr double kMinSizeUlps = 64;
const Vec3 kCentres[] = {Vec3(0, 0, 0), Vec3(20, -15, 7), Vec3(2e4f, -1.5e4f, 7e3f)};
bool resolvable(Vec3 c, double size) { return size >= kMinSizeUlps * test::ulpOf(maxComponent(abs(c)) + size); }

std::vector<Subject> subjects() {
  std::vector<Subject> out;
  for (Vec3 c : kCentres) {
    for (float r : {1e-3f, 1.0f, 1e3f}) {
      if (!resolvable(c, r)) continue;
      out.push_back(sphereSubject(c + Vec3(0.1f * r, -0.2f * r, 0.3f * r), r));
      // Rotated ellipsoid with axis ratio 10.
      const Vec3 a0 = normalize(Vec3(1, 1, 0)) * r, a1 = normalize(Vec3(-1, 1, 1)) * (0.1f * r);
      const Vec3 a2 = normalize(cross(a0, a1)) * (0.5f * r);
      out.push_back(ellipsoidSubject(c, a0, a1, a2));
      out.push_back(rectangleSubject(c + Vec3(-r, 0.2f * r, -0.5f * r), Vec3(2 * r, 0.3f * r, 0.1f * r),
                                     Vec3(-0.2f * r, 0.4f * r, 1.7f * r)));
    }
    out.push_back(planeSubject(c, normalize(Vec3(0.2f, 1, -0.3f)), 100));
    out.push_back(planeSubject(c, Vec3(0, 1, 0), 100));
  }
  return out;
}

// A hit point of `sub` reached from outside: a random ray aimed at a random surface point.
bool sampleHit(const Subject& sub, Rng& rng, Ray& ray, float& t, SurfaceHit& h) {
  const LV target = sub.samplePoint(rng);
  LV n = sub.normalAt(target);
  LV from = target + (n * 2 + rng.dir()) * (sub.size * 2);
  ray = {toF(from), toF(target - from)};
  if (!sub.intersect(ray, 0, kInf, t)) return false;
  h = sub.surface(ray, t);
  return true;
}

TEST(SurfaceOriginTest, RaysLeavingAHitNeverSelfIntersectAndFindTheFarSide) {
  Rng rng(11);
  for (const Subject& sub : subjects()) {
    SCOPED_TRACE(sub.name);
    int outward = 0, inward = 0, selfHits = 0, missedFar = 0, badT = 0;
    double maxOffsetUlps = 0;
    for (int i = 0; i < 300; ++i) {
      Ray ray;
      float t;
      SurfaceHit h;
      if (!sampleHit(sub, rng, ray, t, h)) continue;
      const double pMag = std::max({std::fabs(h.p.x), std::fabs(h.p.y), std::fabs(h.p.z), 1e-30f});
      for (int j = 0; j < 8; ++j) {
        const Vec3 w = toF(rng.dir());
        const float cosW = dot(w, h.ng);
        if (std::fabs(cosW) < 1e-3f) continue;
        const Vec3 o = offsetRayOrigin(h.p, h.pError, h.ng, w);
        maxOffsetUlps = std::max(maxOffsetUlps, double(length(o - h.p)) / test::ulpOf(pMag));
        float tt;
        const bool hit = sub.intersect({o, w}, 0, kInf, tt);
        LD tRef = 0;
        const bool hitRef = sub.nextHit(LV(o), LV(w), tRef);
        if (cosW > 0 || !sub.closed) {
          ++outward;
          // The reference agrees the offset origin is on the leaving side: no hit at all.
          EXPECT_FALSE(hitRef) << "offset origin on the wrong side";
          if (hit) ++selfHits;
        } else {
          ++inward;
          ASSERT_TRUE(hitRef);
          if (!hit) {
            ++missedFar;
            continue;
          }
          // Relative 1e-6, plus the conditioning of short chords: the offset moves the origin by
          // |o - p| along the normal, which shifts a chord of inclination cos by |o - p| / |cos|.
          const LD tol = 1e-6L * tRef + 4 * test::lengthL(LV(o) - LV(h.p)) / std::fabs(cosW);
          if (std::fabs(LD(tt) - tRef) > tol) ++badT;
        }
      }
    }
    std::printf("[%s] outward %d inward %d: self-hits %d, far side missed %d, bad t %d, max offset %.1f ulp\n",
                sub.name.c_str(), outward, inward, selfHits, missedFar, badT, maxOffsetUlps);
    EXPECT_GT(outward, 500);
    EXPECT_EQ(selfHits, 0);
    EXPECT_EQ(missedFar, 0);
    EXPECT_EQ(badT, 0);
    EXPECT_LE(maxOffsetUlps, 8.0) << "offsets grew beyond the documented scale";
  }
}

TEST(SurfaceOriginTest, OriginsUlpsFromTheSurfaceFindTheTrueNextHit) {
  Rng rng(12);
  for (const Subject& sub : subjects()) {
    SCOPED_TRACE(sub.name);
    int cases = 0, wrongHit = 0, badT = 0;
    for (int i = 0; i < 400; ++i) {
      const LV q = sub.samplePoint(rng);
      const LV n = sub.normalAt(q);
      const double ulp = test::ulpOf(std::max({std::fabs(double(q.x)), std::fabs(double(q.y)), std::fabs(double(q.z))}));
      for (double k : {1.0, 2.0, 8.0, 64.0, 4096.0}) {
        for (double sign : {-1.0, 1.0}) {
          const Vec3 o = toF(q + n * (sign * k * ulp));
          const LD sd = sub.signedDistanceish(LV(o));
          if (sd == 0) continue;  // rounded exactly onto the surface: no side to be on
          for (int j = 0; j < 4; ++j) {
            const Vec3 w = toF(rng.dir());
            LD tRef = 0;
            const bool hitRef = sub.nextHit(LV(o), LV(w), tRef);
            float t = 0;
            const bool hit = sub.intersect({o, w}, 0, kInf, t);
            ++cases;
            if (hit != hitRef) {
              // A rectangle edge or a sphere silhouette within 1e-9 of the line decides by rounding.
              ++wrongHit;
              ADD_FAILURE() << "k=" << k << " sign=" << sign << " hit=" << hit << " ref=" << hitRef
                            << " tRef=" << double(tRef) << " sd=" << double(sd);
              continue;
            }
            if (hit && std::fabs(LD(t) - tRef) > 1e-6L * tRef) ++badT;
          }
        }
      }
    }
    std::printf("[%s] near-surface origins: %d cases, wrong hit/miss %d, bad t %d\n", sub.name.c_str(), cases, wrongHit,
                badT);
    EXPECT_EQ(wrongHit, 0);
    EXPECT_EQ(badT, 0);
  }
}

// Concentric spheres and parallel planes kGapUlps ulps apart: a ray leaving the inner / lower one
// finds the outer / upper one at the reference distance.
TEST(SurfaceOriginTest, ThinGapsAreNotJumpedByTheOffset) {
  Rng rng(13);
  for (Vec3 c : kCentres) {
    for (float r : {1e-2f, 1.0f, 1e2f}) {
      if (!resolvable(c, r)) continue;
      const double mag = std::max(double(r), double(maxComponent(abs(c)))) + r;
      const float gap = float(kGapUlps * test::ulpOf(mag));
      SCOPED_TRACE("c.x=" + std::to_string(c.x) + " r=" + std::to_string(r) + " gap=" + std::to_string(gap));
      const Sphere inner(c, r), outer(c, r + gap);
      const Plane lower(c, Vec3(0, 1, 0), Vec3(0.0f), Vec2(1, 1));
      const Plane upper(c + Vec3(0, gap, 0), Vec3(0, 1, 0), Vec3(0.0f), Vec2(1, 1));
      int found = 0, missed = 0;
      for (int i = 0; i < 200; ++i) {
        // Sphere pair.
        const LV target = LV(c) + rng.dir() * LD(r);
        const Ray in{toF(LV(c)), toF(target - LV(c))};  // from the centre outwards: hits inner at t ~ 1
        float t;
        if (!inner.intersect(in, 0, kInf, t)) continue;
        const SurfaceHit h = inner.surface(in, t);
        const Vec3 w = toF(test::normalizeL(LV(h.ng) + rng.dir() * 0.5L));
        if (dot(w, h.ng) <= 0.05f) continue;
        const Ray out{offsetRayOrigin(h.p, h.pError, h.ng, w), w};
        float t2;
        LD t0r, t1r;
        ASSERT_TRUE(test::sphereRootsL(LV(out.o), LV(out.d), LV(c), LD(r + gap), t0r, t1r));
        if (outer.intersect(out, 0, kInf, t2) && std::fabs(LD(t2) - t1r) <= 1e-3L * t1r + 1e-6L * LD(r)) ++found;
        else ++missed;
        // Plane pair: from a point on the lower plane, upwards.
        const Vec3 px = c + Vec3(float(rng.uni(-1, 1) * r), 0, float(rng.uni(-1, 1) * r));
        const Ray down{px + Vec3(0, r, 0), Vec3(0, -1, 0)};
        if (!lower.intersect(down, 0, kInf, t)) continue;
        const SurfaceHit hp = lower.surface(down, t);
        const Vec3 wu = toF(test::normalizeL(LV(0, 1, 0) + rng.dir() * 0.5L));
        if (wu.y <= 0.05f) continue;
        const Ray up{offsetRayOrigin(hp.p, hp.pError, hp.ng, wu), wu};
        const LD tRef = (LD(c.y) + LD(gap) - LD(up.o.y)) / LD(wu.y);
        if (upper.intersect(up, 0, kInf, t2) && std::fabs(LD(t2) - tRef) <= 1e-3L * tRef) ++found;
        else ++missed;
      }
      EXPECT_GT(found, 200);
      EXPECT_EQ(missed, 0);
    }
  }
}

// The same through Embree, for a closed triangle mesh (icosphere): rays leaving a triangle inward
// hit another triangle (never the same one again), rays leaving outward hit nothing (convex).
TEST(SurfaceOriginTest, MeshHitsThroughEmbreeNeverSelfIntersect) {
  Rng rng(14);
  for (Vec3 c : kCentres) {
    for (float r : {1e-2f, 1.0f, 1e3f}) {
      if (!resolvable(c, r / 4)) continue;  // triangle edges are ~r / 4
      SCOPED_TRACE("c.x=" + std::to_string(c.x) + " r=" + std::to_string(r));
      GeometrySet g;
      g.meshes.push_back(test::icosphereMesh(c, r, 2));
      g.meshObjects.push_back(0);
      const EmbreeScene scene(std::move(g));
      int inward = 0, outward = 0, selfHits = 0, missedFar = 0;
      double maxOffsetUlps = 0;
      for (int i = 0; i < 300; ++i) {
        const LV target = LV(c) + rng.dir() * LD(r * 0.9f);
        const LV from = LV(c) + rng.dir() * LD(3 * r);
        const Ray ray{toF(from), toF(target - from)};
        HitRecord rec;
        if (!scene.intersect(ray, 0, kInf, RayKind::Camera, rec)) continue;
        const SurfaceHit h = scene.surface(rec, ray);
        for (int j = 0; j < 8; ++j) {
          const Vec3 w = toF(rng.dir());
          const float cosW = dot(w, h.ng);
          if (std::fabs(cosW) < 1e-3f) continue;
          const Ray out{offsetRayOrigin(h.p, h.pError, h.ng, w), w};
          const double pMag = std::max({std::fabs(h.p.x), std::fabs(h.p.y), std::fabs(h.p.z), 1e-30f});
          maxOffsetUlps = std::max(maxOffsetUlps, double(length(out.o - h.p)) / test::ulpOf(pMag));
          HitRecord r2;
          const bool hit = scene.intersect(out, 0, kInf, RayKind::Secondary, r2);
          if (cosW > 0) {
            ++outward;
            if (hit) ++selfHits;
          } else {
            ++inward;
            if (!hit) ++missedFar;
            else if (r2.primID == rec.primID) ++selfHits;
          }
        }
      }
      std::printf("[mesh r=%g c.x=%g] inward %d outward %d: self-hits %d, far side missed %d, max offset %.1f ulp\n", r,
                  c.x, inward, outward, selfHits, missedFar, maxOffsetUlps);
      EXPECT_GT(inward, 500);
      EXPECT_GT(outward, 500);
      EXPECT_EQ(selfHits, 0);
      EXPECT_EQ(missedFar, 0);
      EXPECT_LE(maxOffsetUlps, 16.0) << "offsets grew beyond the documented scale";
    }
  }
}

}  // namespace
}  // namespace specula
