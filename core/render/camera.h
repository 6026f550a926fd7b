#pragma once
// Pinhole camera: fov along the chosen axis, the other axis follows the image aspect.
#include "core/geometry/ray.h"
#include "core/scene/scene_desc.h"

namespace specula {

class Camera {
 public:
  Camera(const CameraDesc& desc, int width, int height);
  // Ray through film position (px, py) in pixels, (0,0) the top-left corner. Unit direction.
  Ray generate(float px, float py) const;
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
