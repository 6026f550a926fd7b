#include "core/shading/shading_normal.h"

#include "core/math/frame.h"

namespace specula {

Vec3 applyNormalMap(const SurfaceHit& hit, Color texel) {
  const Vec3 n = hit.ns;
  const Vec3 m = texel * 2.0f - Vec3(1.0f);
  // A texel whose vector is (nearly) null carries no direction. An 8-bit map cannot even encode the
  // null vector: grey 128 decodes to (0.0039, 0.0039, 0.0039), and normalising that quantisation
  // noise tilted the normal by 55 degrees (tests/robustness/degenerate_cases_test). Below 1/16, nine
  // times the longest 8-bit decode of a null texel (sqrt(3) / 255), keep the normal. Genuine texels
  // have |m| ~ 1; bilinear blends of two of them fall below 1/16 only when they are 173+ degrees
  // apart, where no direction between them is meaningful either.
  constexpr float kMinTexelLength = 1.0f / 16.0f;
  if (!(lengthSquared(m) >= kMinTexelLength * kMinTexelLength) || !isFinite(m)) return n;
  // Tangent: dpdu made orthogonal to n; fall back to dpdv, then to any perpendicular.
  Vec3 t = hit.dpdu - n * dot(n, hit.dpdu);
  Vec3 b;
  if (lengthSquared(t) > 1e-20f * std::max(1e-30f, lengthSquared(hit.dpdu))) {
    t = safeNormalize(t, Vec3(0.0f));
  } else {
    t = Vec3(0.0f);
  }
  if (lengthSquared(t) == 0.0f) {
    const Vec3 v = hit.dpdv - n * dot(n, hit.dpdv);
    const Vec3 vn = safeNormalize(v, Vec3(0.0f));
    if (lengthSquared(vn) > 0.0f) {
      t = cross(vn, n);
    } else {
      orthonormalBasis(n, t, b);
    }
  }
  b = cross(n, t);
  // Keep the bitangent pointing along +v so green means "towards increasing v".
  if (dot(b, hit.dpdv) < 0.0f) b = -b;
  const Vec3 perturbed = t * m.x + b * m.y + n * m.z;
  Vec3 result = safeNormalize(perturbed, n);
  if (dot(result, hit.ng) * dot(n, hit.ng) < 0.0f) result = n;  // never flip to the other side
  return result;
}

Vec3 ensureValidReflection(Vec3 ng, Vec3 wo, Vec3 n) {
  const float cosNgWo = dot(ng, wo);
  const float threshold = std::min(0.9f * cosNgWo, 0.01f);
  if (dot(ng, reflect(wo, n)) >= threshold) return n;
  // Bisect the blend between n (invalid) and ng (valid: its mirror direction has cos = cosNgWo).
  float lo = 0.0f, hi = 1.0f;
  Vec3 best = ng;
  for (int i = 0; i < 12; ++i) {
    const float mid = 0.5f * (lo + hi);
    const Vec3 cand = safeNormalize(n * (1.0f - mid) + ng * mid, ng);
    if (dot(ng, reflect(wo, cand)) >= threshold) {
      hi = mid;
      best = cand;
    } else {
      lo = mid;
    }
  }
  return best;
}

}  // namespace specula
