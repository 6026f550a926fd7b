#pragma once
// PNG encoding with libpng directly (no OpenImageIO): 8-bit RGB rasters into memory. The product
// writes its PNGs with it (image_encode.cpp), so that rendering to PNG loads no image module.
#include <cstdint>
#include <vector>

namespace specula {

struct PngOptions {
  int compressionLevel = 3;  // zlib level 0..9: 3 is ~3x faster than 6 on noisy renders, ~6% larger
  bool srgb = true;          // sRGB, gAMA and cHRM chunks (rendering intent: absolute colorimetric)
};

// rgb: width * height * 3 bytes, top row first. Throws std::runtime_error("PNG encoding: ...")
// on failure (zero size, a raster of the wrong length, libpng errors).
std::vector<unsigned char> encodePngRgb8(const uint8_t* rgb, int width, int height,
                                         const PngOptions& options = {});

}  // namespace specula
