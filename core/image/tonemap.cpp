#include "core/image/tonemap.h"

#include <cmath>

namespace specula {

float srgbToLinear(float v) {
  if (v <= 0.04045f) return v / 12.92f;
  return static_cast<float>(std::pow((double(v) + 0.055) / 1.055, 2.4));
}

float linearToSrgb(float v) {
  if (!(v > 0.0f)) return 0.0f;  // also NaN
  if (v >= 1.0f) return 1.0f;
  if (v <= 0.0031308f) return v * 12.92f;
  return static_cast<float>(1.055 * std::pow(double(v), 1.0 / 2.4) - 0.055);
}

float tonemapValue(float radiance, float exposure, Tonemap curve) {
  const float c = radiance * exposure;
  if (std::isnan(c)) return 0.0f;
  switch (curve) {
    case Tonemap::Exposure:
      if (!(c > 0.0f)) return 0.0f;
      return 1.0f - std::exp(-2.0f * c);  // exp(-inf) = 0, so +inf -> 1
    case Tonemap::Clamp:
    default:
      return c < 0.0f ? 0.0f : (c > 1.0f ? 1.0f : c);
  }
}

uint8_t toSrgb8(float radiance, float exposure, Tonemap curve) {
  const float s = linearToSrgb(tonemapValue(radiance, exposure, curve));  // in [0, 1]
  return static_cast<uint8_t>(std::lround(s * 255.0f));
}

}  // namespace specula
