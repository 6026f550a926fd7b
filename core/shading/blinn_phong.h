#pragma once
// The scene format's BRDF: Lambert rho/pi plus a normalised Blinn-Phong lobe
// k_s (n + 8) / (8 pi) max(0, n.h)^n. All vectors unit; wi and wo on the normal's side.
#include <cmath>

#include "core/math/vec.h"

namespace specula {

inline Color blinnPhong(Color rho, Color ks, float shininess, Vec3 n, Vec3 wo, Vec3 wi) {
  Color f = rho * kInvPi;
  if (!isBlack(ks)) {
    const Vec3 h = safeNormalize(wi + wo, n);
    const float nh = std::max(0.0f, dot(n, h));
    f += ks * ((shininess + 8.0f) / (8.0f * kPi) * std::pow(nh, shininess));
  }
  return f;
}

}  // namespace specula
