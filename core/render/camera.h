#pragma once
// Pinhole camera: fov along the chosen axis, the other axis follows the image aspect.
#include "core/geometry/ray.h"
#include "core/scene/scene_desc.h"

namespace specula {

class Camera {
 public:
  Camera(const CameraDesc& desc, int width, int height);
  // Ray through film position (px, py) in pixels, (0,0) the top-left corner. Unit direction.
  // Inline: it runs for every camera sample.
  Ray generate(float px, float py) const {
    const float sx = (2.0f * px * invW_ - 1.0f) * halfW_;
    const float sy = (1.0f - 2.0f * py * invH_) * halfH_;
    return {origin_, normalize(forward_ + right_ * sx + up_ * sy)};
  }
  Vec3 position() const { return origin_; }
  // Focal length in pixels along the vertical axis: the silhouette tests use it.
  float focalPixels() const { return focalPixels_; }

 private:
  Vec3 origin_, forward_, right_, up_;
  float halfW_, halfH_;  // tan of the half angles
  float invW_, invH_;
  float focalPixels_;
};

}  // namespace specula
