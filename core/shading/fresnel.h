#pragma once
// Refraction and the exact dielectric Fresnel term (pbrt-v4 util/scattering.h conventions):
// wi points away from the surface, n is on wi's side, eta = eta_transmitted / eta_incident.
#include <cmath>

#include "core/math/vec.h"

namespace specula {

// Unpolarised reflectance for incidence cosine cosI >= 0. Returns 1 on total internal reflection.
inline float fresnelDielectric(float cosI, float eta) {
  cosI = std::clamp(cosI, 0.0f, 1.0f);
  const float sin2T = (1.0f - cosI * cosI) / (eta * eta);
  if (sin2T >= 1.0f) return 1.0f;
  const float cosT = safeSqrt(1.0f - sin2T);
  const float rPar = (eta * cosI - cosT) / (eta * cosI + cosT);
  const float rPerp = (cosI - eta * cosT) / (cosI + eta * cosT);
  return 0.5f * (rPar * rPar + rPerp * rPerp);
}

// Refracted direction wt (unit if wi and n are unit). False on total internal reflection.
inline bool refractDirection(Vec3 wi, Vec3 n, float eta, Vec3& wt) {
  const float cosI = dot(n, wi);
  const float sin2T = std::max(0.0f, 1.0f - cosI * cosI) / (eta * eta);
  if (sin2T >= 1.0f) return false;
  const float cosT = safeSqrt(1.0f - sin2T);
  wt = -wi / eta + n * (cosI / eta - cosT);
  return true;
}

}  // namespace specula
