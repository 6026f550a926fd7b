#include "core/render/camera.h"

#include <cmath>

namespace specula {

Camera::Camera(const CameraDesc& desc, int width, int height) {
  origin_ = desc.position;
  forward_ = normalize(desc.lookAt - desc.position);
  right_ = normalize(cross(forward_, desc.up));
  up_ = cross(right_, forward_);
  const float aspect = float(width) / float(height);
  const float tanHalf = std::tan(0.5f * desc.fovDeg * kPi / 180.0f);
  if (desc.fovAxis == FovAxis::Vertical) {
    halfH_ = tanHalf;
    halfW_ = tanHalf * aspect;
  } else {
    halfW_ = tanHalf;
    halfH_ = tanHalf / aspect;
  }
  invW_ = 1.0f / float(width);
  invH_ = 1.0f / float(height);
  focalPixels_ = 0.5f * float(height) / halfH_;
}

}  // namespace specula
