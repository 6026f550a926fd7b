#pragma once
// Display transform for 8-bit output: exposure, tone curve, sRGB encoding.
#include <cstdint>

#include "core/math/vec.h"

namespace specula {

enum class Tonemap { Clamp, Exposure };  // Exposure: 1 - exp(-2c), the curve of the CSCI 580 engine (README.md)
enum class ImageFormat { Png, Exr };

float srgbToLinear(float v);  // exact piecewise sRGB EOTF
float linearToSrgb(float v);  // exact piecewise inverse, input clamped to [0, 1]
// Radiance -> display value in [0, 1] (before sRGB encoding). NaN maps to 0.
float tonemapValue(float radiance, float exposure, Tonemap curve);
uint8_t toSrgb8(float radiance, float exposure, Tonemap curve);

}  // namespace specula
