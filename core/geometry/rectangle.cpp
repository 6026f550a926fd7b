// Parallelogram: plane hit and (s, t) from the dual basis of (edge_u, edge_v), in double.
#include "core/geometry/rectangle.h"

#include <cmath>
#include <limits>

namespace specula {

namespace {

inline void crossD(const double a[3], const double b[3], double out[3]) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}
inline double dotD(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline double dotD(const double a[3], Vec3 b) { return a[0] * b.x + a[1] * b.y + a[2] * b.z; }

}  // namespace

Rectangle::Rectangle(Vec3 corner, Vec3 edgeU, Vec3 edgeV) : corner_(corner), eu_(edgeU), ev_(edgeV) {
  const double eu[3] = {eu_.x, eu_.y, eu_.z};
  const double ev[3] = {ev_.x, ev_.y, ev_.z};
  crossD(eu, ev, nd_);
  const double n2 = dotD(nd_, nd_);
  const double len = std::sqrt(n2);
  area_ = float(len);
  if (n2 > 0.0 && std::isfinite(n2)) {
    n_ = Vec3(float(nd_[0] / len), float(nd_[1] / len), float(nd_[2] / len));
    crossD(ev, nd_, dud_);
    crossD(nd_, eu, dvd_);
    for (int i = 0; i < 3; ++i) {
      dud_[i] /= n2;
      dvd_[i] /= n2;
    }
  } else {  // degenerate (zero-area) parallelogram: never hit
    n_ = Vec3(0.0f, 0.0f, 1.0f);
    for (int i = 0; i < 3; ++i) nd_[i] = dud_[i] = dvd_[i] = 0.0;
  }
  kd_ = dotD(nd_, corner_);
}

Bounds3 Rectangle::bounds() const {
  Bounds3 b;
  b.extend(corner_);
  b.extend(corner_ + eu_);
  b.extend(corner_ + ev_);
  b.extend(corner_ + eu_ + ev_);
  // A few ulps of padding: the corners above were rounded.
  const Vec3 pad = max(abs(b.lo), abs(b.hi)) * gammaBound(4);
  b.lo = b.lo - pad;
  b.hi = b.hi + pad;
  return b;
}

bool Rectangle::intersect(const Ray& ray, float tmin, float tmax, float& tHit) const {
  const double denom = dotD(nd_, ray.d);
  if (denom == 0.0 || !std::isfinite(denom)) return false;
  const double num = kd_ - dotD(nd_, ray.o);
  // The plane behind the origin (t <= 0) is known from the signs, before the division: most shadow
  // rays test the plane they leave from, or one below them.
  if (tmin >= 0.0f && (num == 0.0 || (num < 0.0) != (denom < 0.0))) return false;
  const double t = num / denom;
  if (!std::isfinite(t)) return false;
  const float tf = float(t);
  if (!(tf > tmin && tf < tmax)) return false;
  double q[3];
  for (int i = 0; i < 3; ++i) q[i] = double(ray.o[i]) + t * ray.d[i] - corner_[i];
  const double s = dotD(dud_, q), v = dotD(dvd_, q);
  if (!(s >= 0.0 && s <= 1.0 && v >= 0.0 && v <= 1.0)) return false;
  tHit = tf;
  return true;
}

void Rectangle::intersectLanes(const RayLanes& r, int n, int* hit, float* tHit) const {
  // The operations of intersect(), in its order, for every lane; its early exits become masks
  // combined with & and | (a branch in the loop would stop the vectoriser).
  constexpr double kMax = std::numeric_limits<double>::max();  // |x| <= kMax: finite, not NaN
  for (int i = 0; i < n; ++i) {
    const double dx = r.dx[i], dy = r.dy[i], dz = r.dz[i];
    const double ox = r.ox[i], oy = r.oy[i], oz = r.oz[i];
    const float tmin = r.tmin[i], tmax = r.tmax[i];
    const double denom = nd_[0] * dx + nd_[1] * dy + nd_[2] * dz;
    const double num = kd_ - (nd_[0] * ox + nd_[1] * oy + nd_[2] * oz);
    const bool behind = (tmin >= 0.0f) & ((num == 0.0) | ((num < 0.0) != (denom < 0.0)));
    const double t = num / denom;
    const float tf = float(t);
    const double qx = ox + t * dx - corner_.x, qy = oy + t * dy - corner_.y, qz = oz + t * dz - corner_.z;
    const double s = dud_[0] * qx + dud_[1] * qy + dud_[2] * qz;
    const double v = dvd_[0] * qx + dvd_[1] * qy + dvd_[2] * qz;
    const bool ok = (denom != 0.0) & (std::fabs(denom) <= kMax) & !behind & (std::fabs(t) <= kMax) &
                    (tf > tmin) & (tf < tmax) & (s >= 0.0) & (s <= 1.0) & (v >= 0.0) & (v <= 1.0);
    hit[i] = ok;
    tHit[i] = tf;
  }
}

SurfaceHit Rectangle::surface(const Ray& ray, float tHit, bool) const {  // uv is cheap here: always
  SurfaceHit h;
  double q[3];
  for (int i = 0; i < 3; ++i) q[i] = double(ray.o[i]) + double(tHit) * ray.d[i] - corner_[i];
  const double s = std::clamp(dotD(dud_, q), 0.0, 1.0);
  const double t = std::clamp(dotD(dvd_, q), 0.0, 1.0);
  // Reproject onto the parallelogram (rounded once from double).
  // Built whole, not h.p[i] = ... (h.p read back at once as a vector waits for scalar stores).
  auto at = [&](int i) { return float(corner_[i] + s * eu_[i] + t * ev_[i]); };
  h.p = Vec3(at(0), at(1), at(2));
  // p comes from double arithmetic (on the plane to ~1e-16 of the summands) and is rounded once to
  // float, so the bound is half an ulp per coordinate (gamma1 |p|; it was gamma3, a margin that
  // tripled the ray offsets) plus a relative 1e-12 of the summands. A float evaluation would need gamma7 (|corner| + |s eu| + |t ev|), which is ~10x
  // wider and swallows thin geometry (and contact shadows) far from the origin.
  const float sf = float(s), tf = float(t);
  h.pError = abs(h.p) * gammaBound(1) + (abs(corner_) + abs(eu_ * sf) + abs(ev_ * tf)) * 1e-12f;
  h.ng = n_;
  h.ns = n_;
  h.uv = Vec2(sf, tf);
  h.dpdu = eu_;
  h.dpdv = ev_;
  h.hasUV = true;
  return h;
}

}  // namespace specula
