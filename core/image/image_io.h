#pragma once
// Image encode/decode: to and from files and memory buffers. PNG is written with libpng; decoding
// and EXR go through the image I/O module (OpenImageIO, loaded on first use: imageio_module.h),
// whose load failure is a std::runtime_error like any other.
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

// EXR with half (what encodeImage writes) or full float pixels (reference images of the benches).
enum class ExrPixels { Half, Float };
std::vector<unsigned char> encodeExr(const FloatImage& linear, ExrPixels pixels);

// For tests: raw values (1..4 channels, top row first; 2 and 4 carry unassociated alpha last)
// in any format OpenImageIO writes ("png", "jpeg", "openexr", "tiff", "gif", ...).
enum class RawPixelType { UInt8, UInt16, Float };
std::vector<unsigned char> encodeRawImage(const std::string& format, int width, int height, int channels,
                                          RawPixelType type, const void* data);

// For tests: the header of an image in memory as OpenImageIO reads it with `format`'s reader.
struct ImageInfo {
  int width = 0, height = 0, channels = 0;
  std::string pixelType;  // "uint8", "uint16", "half", "float" or "other"
  std::vector<std::string> channelNames;  // the first four
};
ImageInfo probeImageMemory(const std::vector<unsigned char>& bytes, const std::string& format);

}  // namespace specula
