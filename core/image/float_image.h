#pragma once
// A 3-channel float raster, row-major, top row first. Film output and decoded textures use it.
#include <vector>

#include "core/math/vec.h"

namespace specula {

struct FloatImage {
  int width = 0, height = 0;
  std::vector<float> rgb;  // width * height * 3

  FloatImage() = default;
  FloatImage(int w, int h) : width(w), height(h), rgb(size_t(w) * size_t(h) * 3, 0.0f) {}
  Color at(int x, int y) const {
    const float* p = &rgb[(size_t(y) * size_t(width) + size_t(x)) * 3];
    return {p[0], p[1], p[2]};
  }
  void set(int x, int y, Color c) {
    float* p = &rgb[(size_t(y) * size_t(width) + size_t(x)) * 3];
    p[0] = c.x; p[1] = c.y; p[2] = c.z;
  }
};

}  // namespace specula
