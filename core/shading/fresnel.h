#pragma once
// Refraction and the exact dielectric Fresnel term (pbrt-v4 util/scattering.h conventions):
// wi points away from the surface, n is on wi's side, eta = eta_transmitted / eta_incident.
//
// Both evaluate sin^2(theta_t) and cos_t in double, the same way, so they agree on where total
// internal reflection starts. Near the critical angle cos_t = sqrt(1 - sin2T) turns the rounding of
// 1 - sin2T into its square root: in float that is ~sqrt(eps) = 2.4e-4 in cos_t and up to 1.4e-3
// in F, which a camera inside glass raises to the power of the bounce count (tests/robustness/
// critical_angle_test and glass_furnace_test measured 2e-3 of the pixel). In double the same
// effect is ~1e-8. A non-positive or non-finite eta (1 / ior underflows to 0 for ior near FLT_MAX
// under flush-to-zero) is the limit of an infinitely dense outside: total reflection, never NaN.
#include <cmath>

#include "core/math/vec.h"

namespace specula {

namespace detail {

// sin^2 of the transmitted angle for incidence cosine cosI and relative index eta (> 0).
inline double sin2Transmitted(double cosI, double eta) {
  return std::max(0.0, 1.0 - cosI * cosI) / (eta * eta);
}

inline bool usableEta(float eta) { return eta > 0.0f && std::isfinite(eta); }

}  // namespace detail

// Unpolarised reflectance for incidence cosine cosI >= 0. Returns 1 on total internal reflection.
inline float fresnelDielectric(float cosI, float eta) {
  if (!detail::usableEta(eta)) return 1.0f;
  const double c = std::clamp(double(cosI), 0.0, 1.0), e = eta;
  const double sin2T = detail::sin2Transmitted(c, e);
  if (!(sin2T < 1.0)) return 1.0f;
  const double cosT = std::sqrt(1.0 - sin2T);
  // Denominators vanish only for c = cosT = 0, i.e. sin2T = 1, excluded above.
  const double rPar = (e * c - cosT) / (e * c + cosT);
  const double rPerp = (c - e * cosT) / (c + e * cosT);
  return float(0.5 * (rPar * rPar + rPerp * rPerp));
}

// Refracted direction wt (unit if wi and n are unit). False on total internal reflection.
inline bool refractDirection(Vec3 wi, Vec3 n, float eta, Vec3& wt) {
  if (!detail::usableEta(eta)) return false;
  const double cosI = dot(n, wi), e = eta;
  const double sin2T = detail::sin2Transmitted(cosI, e);
  if (!(sin2T < 1.0)) return false;
  const double cosT = std::sqrt(1.0 - sin2T);
  const double k = cosI / e - cosT;
  wt = Vec3(float(-wi.x / e + n.x * k), float(-wi.y / e + n.y * k), float(-wi.z / e + n.z * k));
  return true;
}

}  // namespace specula
