#pragma once
// Image encode/decode through OpenImageIO: to and from files and memory buffers.
// Throws std::runtime_error with a message naming the file (or "image data") on failure.
#include <string>
#include <vector>

#include "core/image/float_image.h"
#include "core/image/tonemap.h"

namespace specula {

// Decoded values as stored (8/16-bit scaled to [0,1], float as is), no colour conversion.
// Grey images are expanded to rgb; alpha is dropped. maxPixels guards against decompression bombs.
FloatImage decodeImageFile(const std::string& path, long long maxPixels = 1LL << 26);
// `name` (when given: a file's bytes, already read) is what errors call the image, and its
// extension picks the reader for formats without magic bytes (such as TGA 1.0); nothing is opened.
FloatImage decodeImageMemory(const std::vector<unsigned char>& bytes, long long maxPixels = 1LL << 26,
                             const std::string& name = {});

// PNG: 8-bit sRGB after exposure and tonemap. EXR: linear half-float RGB radiance.
std::vector<unsigned char> encodeImage(const FloatImage& linear, ImageFormat format, float exposure,
                                       Tonemap tonemap);
void writeImageFile(const std::string& path, const FloatImage& linear, ImageFormat format,
                    float exposure, Tonemap tonemap);

}  // namespace specula
