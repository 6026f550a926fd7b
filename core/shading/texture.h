#pragma once
// Textures evaluated at uv: checker squares of side 1/scale, or a bilinearly filtered image
// (v = 0 is the bottom row, repeat or clamp wrap). Image texels are stored already in the space
// the texture is used in (linear radiance for colour, raw [0,1] for normal maps).
#include <memory>

#include "core/image/float_image.h"
#include "core/math/vec.h"

namespace specula {

struct CheckerTexture {
  Vec2 scale{1, 1};
  Color colorA{1.0f}, colorB{0.0f};
};

struct ImageTexture {
  std::shared_ptr<const FloatImage> image;
  bool repeat = true;  // false: clamp
};

class Texture {
 public:
  static Texture checker(CheckerTexture c);
  static Texture image(ImageTexture i);
  Color eval(Vec2 uv) const;
  bool isImage() const { return kind_ == Kind::Image; }

 private:
  enum class Kind { Checker, Image } kind_ = Kind::Checker;
  CheckerTexture checker_;
  ImageTexture image_;
};

}  // namespace specula
