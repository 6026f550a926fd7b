#pragma once
// Helpers for tests/robustness: image and float checks, shape and material builders beyond
// scene_builders.h, closed meshes, and long-double reference solves (on long_double.h's vector
// type) that do not share any arithmetic with the float engine.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "core/render/renderer.h"
#include "support/long_double.h"
#include "support/scene_builders.h"

namespace specula::test {

// ---------------------------------------------------------------------------------------------
// Images and floats
// ---------------------------------------------------------------------------------------------

// Number of pixels with a NaN or infinite channel.
inline int countNonFinite(const FloatImage& img) {
  int bad = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) bad += isFinite(img.at(x, y)) ? 0 : 1;
  return bad;
}

// Distance from |x| to the next float up: the resolution of a coordinate of that magnitude.
inline double ulpOf(double x) {
  const float f = float(std::fabs(x));
  return double(std::nextafter(f, std::numeric_limits<float>::infinity())) - double(f);
}

// ---------------------------------------------------------------------------------------------
// Materials and shapes
// ---------------------------------------------------------------------------------------------

inline Material mirrorMaterial() {
  Material m = diffuse(0.0f);
  m.reflect = 1.0f;
  return m;
}

inline Material glassMaterial(float ior, bool fresnel = true) {
  Material m = diffuse(0.0f);
  m.transmit = 1.0f;
  m.ior = ior;
  m.fresnel = fresnel;
  return m;
}

inline void addEllipsoid(SceneDesc& s, Vec3 c, Vec3 a0, Vec3 a1, Vec3 a2, int material) {
  EllipsoidDesc e;
  e.center = c;
  e.axes[0] = a0;
  e.axes[1] = a1;
  e.axes[2] = a2;
  s.objects.push_back({e, material});
}

inline void addRectangle(SceneDesc& s, Vec3 corner, Vec3 eu, Vec3 ev, int material) {
  s.objects.push_back({RectangleDesc{corner, eu, ev}, material});
}

inline void addMesh(SceneDesc& s, const TriangleMesh& mesh, int material) {
  s.objects.push_back({MeshDesc{mesh}, material});
}

// A constant-colour image texture (w x h texels), e.g. a normal map; returns its index.
inline int addConstantImage(SceneDesc& s, Color texel, int w = 2, int h = 2) {
  auto img = std::make_shared<FloatImage>(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) img->set(x, y, texel);
  ImageTexture t;
  t.image = img;
  s.textures.push_back(Texture::image(t));
  return int(s.textures.size()) - 1;
}

// Axis-aligned box [lo, hi] as 12 outward-wound triangles over 8 shared (indexed) vertices.
inline TriangleMesh boxMesh(Vec3 lo, Vec3 hi) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i)
    m.positions.push_back({(i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z});
  // Faces as quads (a, b, c, d) counter-clockwise seen from outside.
  const uint32_t quads[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  for (const auto& q : quads) {
    m.indices.push_back({q[0], q[1], q[2]});
    m.indices.push_back({q[0], q[2], q[3]});
  }
  return m;
}

// Icosphere (subdivided icosahedron, vertices projected onto the sphere), indexed and closed,
// outward winding.
inline TriangleMesh icosphereMesh(Vec3 center, float radius, int subdivisions) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<std::array<double, 3>> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                                          {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<std::array<uint32_t, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                            {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                            {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                            {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  auto norm = [](std::array<double, 3> a) {
    const double l = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    return std::array<double, 3>{a[0] / l, a[1] / l, a[2] / l};
  };
  for (auto& p : v) p = norm(p);
  for (int s = 0; s < subdivisions; ++s) {
    std::vector<std::array<uint32_t, 3>> next;
    std::vector<std::pair<uint64_t, uint32_t>> cache;
    auto mid = [&](uint32_t a, uint32_t b) {
      const uint64_t key = (uint64_t(std::min(a, b)) << 32) | std::max(a, b);
      for (const auto& e : cache)
        if (e.first == key) return e.second;
      v.push_back(norm({(v[a][0] + v[b][0]) / 2, (v[a][1] + v[b][1]) / 2, (v[a][2] + v[b][2]) / 2}));
      cache.push_back({key, uint32_t(v.size() - 1)});
      return uint32_t(v.size() - 1);
    };
    for (const auto& tri : f) {
      const uint32_t a = mid(tri[0], tri[1]), b = mid(tri[1], tri[2]), c = mid(tri[2], tri[0]);
      next.push_back({tri[0], a, c});
      next.push_back({tri[1], b, a});
      next.push_back({tri[2], c, b});
      next.push_back({a, b, c});
    }
    f = next;
  }
  TriangleMesh m;
  for (const auto& p : v)
    m.positions.push_back({float(center.x + radius * p[0]), float(center.y + radius * p[1]),
                           float(center.z + radius * p[2])});
  m.indices = f;
  return m;
}

// ---------------------------------------------------------------------------------------------
// Long-double reference arithmetic
// ---------------------------------------------------------------------------------------------

// Roots of |o + t d - c| = r in long double (t0 <= t1); false if the line misses.
inline bool sphereRootsL(LV o, LV d, LV c, LD r, LD& t0, LD& t1) {
  const LV f = o - c;
  const LD a = dotL(d, d), b = dotL(f, d), cc = dotL(f, f) - r * r;
  const LD disc = b * b - a * cc;
  if (disc < 0) return false;
  const LD sq = std::sqrt(disc);
  const LD q = -(b + (b < 0 ? -sq : sq));
  t0 = q / a;
  t1 = q != 0 ? cc / q : t0;
  if (t0 > t1) std::swap(t0, t1);
  return true;
}

// Ellipsoid c + M u, |u| = 1, M = [a0 a1 a2], with M inverted exactly in long double.
struct EllipsoidL {
  LV c, a0, a1, a2, r0, r1, r2;  // r_i: rows of M^-1
  EllipsoidL(Vec3 center, Vec3 x, Vec3 y, Vec3 z) : c(center), a0(x), a1(y), a2(z) {
    const LD det = dotL(a0, crossL(a1, a2));
    r0 = crossL(a1, a2) * (1 / det);
    r1 = crossL(a2, a0) * (1 / det);
    r2 = crossL(a0, a1) * (1 / det);
  }
  LV toLocal(LV v) const { return {dotL(r0, v), dotL(r1, v), dotL(r2, v)}; }
  // Roots of the ray against the ellipsoid, and how far the line passes inside the silhouette
  // (1 - perpendicular distance in the unit-sphere frame; <= 0 misses).
  bool roots(LV o, LV d, LD& t0, LD& t1, LD& margin) const {
    const LV f = toLocal(o - c), dl = toLocal(d);
    const LD k = dotL(f, dl) / dotL(dl, dl);
    margin = 1 - lengthL(f - dl * k);
    return sphereRootsL(f, dl, LV(0, 0, 0), 1, t0, t1);
  }
  LV normal(LV p) const {  // M^-T u, normalised
    const LV u = toLocal(p - c);
    return normalizeL(LV(r0.x * u.x + r1.x * u.y + r2.x * u.z, r0.y * u.x + r1.y * u.y + r2.y * u.z,
                         r0.z * u.x + r1.z * u.y + r2.z * u.z));
  }
};

// Exact dielectric Fresnel reflectance in long double (docs/numerics.md, "Refraction and Fresnel"), for incidence cosine
// cosI >= 0 and eta = eta_t / eta_i; 1 on total internal reflection.
inline LD fresnelL(LD cosI, LD eta) {
  const LD sin2T = (1 - cosI * cosI) / (eta * eta);
  if (sin2T >= 1) return 1;
  const LD cosT = std::sqrt(1 - sin2T);
  const LD rPar = (eta * cosI - cosT) / (eta * cosI + cosT);
  const LD rPerp = (cosI - eta * cosT) / (cosI + eta * cosT);
  return (rPar * rPar + rPerp * rPerp) / 2;
}

}  // namespace specula::test
