#pragma once
// The C ABI between the core and the image I/O module (core/image/module/specula_imageio.cpp,
// built as libspecula_imageio.so, the only thing that links OpenImageIO). The core loads the
// module on first use (imageio_module.h), so that the `specula` executable and everything else
// that links the core pay nothing for OpenImageIO's ~260 shared objects until an image is decoded
// or an EXR written. Plain C types only: no exception and no C++ object crosses it.
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define SPECULA_IMAGEIO_ABI_VERSION 1u
#define SPECULA_IMAGEIO_ENTRY "specula_imageio_api"

// Status codes of every function below; on a non-zero status *error (when error is not null) is a
// one-line message allocated by the module, released with free_message.
enum {
  SPECULA_IMAGEIO_OK = 0,
  SPECULA_IMAGEIO_ERROR = 1,           // the message says what went wrong
  SPECULA_IMAGEIO_NO_READER = 2,       // decode_memory: no reader for the format (message: OIIO's)
  SPECULA_IMAGEIO_NEEDS_FILE = 3,      // decode_memory: the reader cannot read from memory
};

// Pixel types of encode_raw and probe_memory.
enum { SPECULA_IMAGEIO_UINT8 = 0, SPECULA_IMAGEIO_UINT16 = 1, SPECULA_IMAGEIO_HALF = 2, SPECULA_IMAGEIO_FLOAT = 3 };

// Called once by a decoder, after the size check: returns room for width * height * 3 floats
// (rgb, top row first), or null when it cannot (the decoder then fails).
typedef float* (*specula_imageio_rgb_fn)(void* ctx, int width, int height);
// Called once by an encoder: returns room for size bytes, or null when it cannot.
typedef unsigned char* (*specula_imageio_bytes_fn)(void* ctx, size_t size);

typedef struct SpeculaImageInfo {
  int width, height, channels;
  int pixel_type;              // SPECULA_IMAGEIO_* pixel type, -1 for any other
  char channel_names[4][16];   // the first four channel names, NUL-terminated
} SpeculaImageInfo;

typedef struct SpeculaImageioApi {
  uint32_t abi_version;  // SPECULA_IMAGEIO_ABI_VERSION
  uint32_t size;         // sizeof(SpeculaImageioApi)
  const char* library_version;  // OpenImageIO's version, e.g. "2.4.7"

  // Subimage 0 as stored (8/16-bit scaled to [0,1], float as is), grey expanded to rgb, alpha
  // dropped, colour not premultiplied. max_pixels is checked from the header before any pixel
  // memory is asked for.
  int (*decode_file)(const char* path, long long max_pixels, void* ctx, specula_imageio_rgb_fn rgb,
                     char** error);
  // format: OpenImageIO's format name ("png", "openexr", ...) or a file extension; file_name is
  // the name the reader is opened under (its extension matters to some readers).
  int (*decode_memory)(const unsigned char* data, size_t size, const char* format, const char* file_name,
                       long long max_pixels, void* ctx, specula_imageio_rgb_fn rgb, char** error);
  // Linear RGB (width * height * 3 floats) as OpenEXR, zip compression, half or float pixels.
  int (*encode_exr)(const float* rgb, int width, int height, int full_float, void* ctx,
                    specula_imageio_bytes_fn bytes, char** error);
  // For tests: raw values (channels 1..4, pixel type UINT8, UINT16 or FLOAT) in any format
  // OpenImageIO writes; 2 or 4 channels carry unassociated alpha in the last one.
  int (*encode_raw)(const char* format, int width, int height, int channels, int pixel_type,
                    const void* data, void* ctx, specula_imageio_bytes_fn bytes, char** error);
  // The header of an image in memory, as OpenImageIO reads it.
  int (*probe_memory)(const unsigned char* data, size_t size, const char* format, SpeculaImageInfo* info,
                      char** error);
  void (*free_message)(char* message);
} SpeculaImageioApi;

typedef const SpeculaImageioApi* (*specula_imageio_entry_fn)(void);

#ifdef __cplusplus
}
#endif
