#include "core/shading/texture.h"

#include <cmath>
#include <utility>

namespace specula {
namespace {

// Parity (0 even, 1 odd) of floor(a) + floor(b), robust for negative and large values.
int checkerParity(double a, double b) {
  const double s = std::floor(a) + std::floor(b);
  if (!std::isfinite(s)) return 0;
  const double r = s - 2.0 * std::floor(s * 0.5);  // in {0, 1}
  return r >= 0.5 ? 1 : 0;
}

// Continuous texel coordinate x = t * n - 0.5 (texel centres at (i + 0.5) / n) split into the
// two neighbouring texel indices (already wrapped or clamped) and the weight of the second.
struct Taps {
  int i0, i1;
  float w1;
};

Taps taps(float t, int n, bool repeat) {
  if (!std::isfinite(t)) t = 0.0f;
  double x;
  if (repeat) {
    const double f = double(t) - std::floor(double(t));  // [0, 1]
    x = f * n - 0.5;
  } else {
    const double f = t < 0.0f ? 0.0 : (t > 1.0f ? 1.0 : double(t));
    x = f * n - 0.5;
  }
  const double x0 = std::floor(x);
  const float w1 = float(x - x0);
  int i0 = int(x0), i1 = i0 + 1;
  if (repeat) {
    i0 = ((i0 % n) + n) % n;
    i1 = ((i1 % n) + n) % n;
  } else {
    i0 = i0 < 0 ? 0 : (i0 > n - 1 ? n - 1 : i0);
    i1 = i1 < 0 ? 0 : (i1 > n - 1 ? n - 1 : i1);
  }
  return {i0, i1, w1};
}

}  // namespace

Texture Texture::checker(CheckerTexture c) {
  Texture t;
  t.kind_ = Kind::Checker;
  t.checker_ = c;
  return t;
}

Texture Texture::image(ImageTexture i) {
  Texture t;
  t.kind_ = Kind::Image;
  t.image_ = std::move(i);
  return t;
}

Color Texture::eval(Vec2 uv) const {
  if (kind_ == Kind::Checker) {
    const int p = checkerParity(double(uv.x) * double(checker_.scale.x),
                                double(uv.y) * double(checker_.scale.y));
    return p == 0 ? checker_.colorA : checker_.colorB;
  }
  const FloatImage* img = image_.image.get();
  if (!img || img->width <= 0 || img->height <= 0 ||
      img->rgb.size() < size_t(img->width) * size_t(img->height) * 3)
    return Color(0.0f);
  const Taps tx = taps(uv.x, img->width, image_.repeat);
  // v = 0 is the bottom row: texel row j counted from the bottom is image row height - 1 - j.
  const Taps ty = taps(uv.y, img->height, image_.repeat);
  const int r0 = img->height - 1 - ty.i0, r1 = img->height - 1 - ty.i1;
  const Color c00 = img->at(tx.i0, r0), c10 = img->at(tx.i1, r0);
  const Color c01 = img->at(tx.i0, r1), c11 = img->at(tx.i1, r1);
  const Color bottom = c00 * (1.0f - tx.w1) + c10 * tx.w1;
  const Color top = c01 * (1.0f - tx.w1) + c11 * tx.w1;
  return bottom * (1.0f - ty.w1) + top * ty.w1;
}

}  // namespace specula
