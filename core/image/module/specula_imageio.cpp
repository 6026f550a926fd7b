// libspecula_imageio.so: OpenImageIO 2.4 behind the C ABI of core/image/imageio_abi.h, loaded by
// the core on first use (core/image/imageio_module.cpp). Only the OpenImageIO calls live here; the
// format detection, the header prechecks against decompression bombs and the error wording stay
// in the core (image_decode.cpp, image_encode.cpp). Every exception stops at this boundary.
//
// Memory buffers are fed to readers through Filesystem::IOMemReader, created by format name (so
// OIIO never goes looking for other plugins or touches the file system); EXR is encoded into a
// Filesystem::IOVecOutput.
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <cstdlib>
#include <cstring>
#include <exception>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "core/image/imageio_abi.h"

namespace {

// A failure carrying its message out of the helpers below (caught in `guarded`).
struct Failure {
  int status;
  std::string message;
};

[[noreturn]] void fail(const std::string& msg, int status = SPECULA_IMAGEIO_ERROR) { throw Failure{status, msg}; }

template <typename T>
std::string oiioError(const T* io) {
  std::string msg = io ? io->geterror() : std::string();
  const std::string global = OIIO::geterror();  // always drain the thread's global error
  if (msg.empty()) msg = global;
  for (char& ch : msg)  // keep messages to one line
    if (ch == '\n' || ch == '\r') ch = ' ';
  while (!msg.empty() && msg.back() == ' ') msg.pop_back();
  return msg.empty() ? std::string("unknown error") : msg;
}

char* copyMessage(const std::string& msg) {
  char* p = static_cast<char*>(std::malloc(msg.size() + 1));
  if (p) std::memcpy(p, msg.c_str(), msg.size() + 1);
  return p;
}

// Runs f, turning every exception into a status and a message.
template <typename F>
int guarded(char** error, const char* doing, F&& f) {
  std::string msg;
  int status = SPECULA_IMAGEIO_ERROR;
  try {
    f();
    return SPECULA_IMAGEIO_OK;
  } catch (const Failure& e) {
    status = e.status;
    msg = e.message;
  } catch (const std::bad_alloc&) {
    msg = std::string(doing) + ": out of memory";
  } catch (const std::exception& e) {  // e.g. std::length_error out of a reader
    msg = std::string(doing) + ": " + e.what();
  } catch (...) {
    msg = std::string(doing) + ": unknown exception";
  }
  if (error) *error = copyMessage(msg);
  return status;
}

std::string sizeText(long long w, long long h) { return std::to_string(w) + "x" + std::to_string(h); }

void checkSize(long long w, long long h, long long maxPixels) {
  if (w <= 0 || h <= 0) fail("image has zero size (" + sizeText(w, h) + ")");
  if (w * h > maxPixels)
    fail("image is " + sizeText(w, h) + " = " + std::to_string(w * h) + " pixels, more than the limit of " +
         std::to_string(maxPixels));
}

OIIO::ImageSpec readConfig() {
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);  // colour as stored, not premultiplied by alpha
  return config;
}

// Reads subimage 0 of an opened input into rgb floats.
void readOpened(OIIO::ImageInput& in, long long maxPixels, void* ctx, specula_imageio_rgb_fn rgbFn) {
  const OIIO::ImageSpec& spec = in.spec();
  checkSize(spec.width, spec.height, maxPixels);
  if (spec.depth != 1) fail("volume images are not supported");
  const int nch = spec.nchannels;
  if (nch < 1) fail("image has no channels");
  // 1 or 2 channels: grey (+ alpha); 3 or more: the first three are rgb, the rest (alpha) dropped.
  const size_t pixels = size_t(spec.width) * size_t(spec.height);
  float* rgb = rgbFn(ctx, spec.width, spec.height);
  if (!rgb) fail("cannot decode image: out of memory");
  if (nch >= 3) {
    if (!in.read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, rgb)) fail("cannot decode image: " + oiioError(&in));
  } else {
    std::vector<float> grey(pixels);
    if (!in.read_image(0, 0, 0, 1, OIIO::TypeDesc::FLOAT, grey.data()))
      fail("cannot decode image: " + oiioError(&in));
    for (size_t i = 0; i < pixels; ++i) rgb[3 * i] = rgb[3 * i + 1] = rgb[3 * i + 2] = grey[i];
  }
  in.close();
}

int decodeFile(const char* path, long long maxPixels, void* ctx, specula_imageio_rgb_fn rgb, char** error) {
  return guarded(error, "cannot decode image", [&] {
    const OIIO::ImageSpec config = readConfig();
    auto in = OIIO::ImageInput::open(path, &config);
    if (!in) fail("cannot open image: " + oiioError<OIIO::ImageInput>(nullptr));
    readOpened(*in, maxPixels, ctx, rgb);
  });
}

int decodeMemory(const unsigned char* data, size_t size, const char* format, const char* fileName,
                 long long maxPixels, void* ctx, specula_imageio_rgb_fn rgb, char** error) {
  return guarded(error, "cannot decode image", [&] {
    // Declared before the input so that it outlives it, whatever happens.
    OIIO::Filesystem::IOMemReader reader(const_cast<unsigned char*>(data), size);
    std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::create(format);
    if (!in) fail(oiioError<OIIO::ImageInput>(nullptr), SPECULA_IMAGEIO_NO_READER);
    if (!in->supports("ioproxy")) fail("the reader cannot read from memory", SPECULA_IMAGEIO_NEEDS_FILE);
    if (!in->set_ioproxy(&reader)) fail("cannot attach memory reader: " + oiioError(in.get()));
    const OIIO::ImageSpec config = readConfig();
    OIIO::ImageSpec spec;
    if (!in->open(fileName, spec, config))
      fail(std::string("cannot decode ") + format + " data: " + oiioError(in.get()));
    readOpened(*in, maxPixels, ctx, rgb);
  });
}

OIIO::TypeDesc typeOf(int pixelType) {
  switch (pixelType) {
    case SPECULA_IMAGEIO_UINT8: return OIIO::TypeDesc::UINT8;
    case SPECULA_IMAGEIO_UINT16: return OIIO::TypeDesc::UINT16;
    case SPECULA_IMAGEIO_HALF: return OIIO::TypeDesc::HALF;
    case SPECULA_IMAGEIO_FLOAT: return OIIO::TypeDesc::FLOAT;
    default: fail("unknown pixel type " + std::to_string(pixelType));
  }
}

// Opens `format`'s writer on memory, writes `data` (of `dataType`) with `spec`, hands the bytes over.
void encodeToMemory(const std::string& format, const OIIO::ImageSpec& spec, OIIO::TypeDesc dataType,
                    const void* data, void* ctx, specula_imageio_bytes_fn bytesFn) {
  OIIO::Filesystem::IOVecOutput vecout;  // declared first: it must outlive the output
  std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(format);
  if (!out) fail("no writer available: " + oiioError<OIIO::ImageOutput>(nullptr));
  if (!out->supports("ioproxy") || !out->set_ioproxy(&vecout))
    fail("writer cannot write to memory: " + oiioError(out.get()));
  if (!out->open("specula-image." + format, spec)) fail("cannot start encoding: " + oiioError(out.get()));
  if (!out->write_image(dataType, data)) fail("cannot encode: " + oiioError(out.get()));
  if (!out->close()) fail("cannot finish encoding: " + oiioError(out.get()));
  out.reset();
  const std::vector<unsigned char>& buf = vecout.buffer();
  unsigned char* dst = bytesFn(ctx, buf.size());
  if (!dst) fail("out of memory");
  if (!buf.empty()) std::memcpy(dst, buf.data(), buf.size());
}

int encodeExr(const float* rgb, int width, int height, int fullFloat, void* ctx, specula_imageio_bytes_fn bytes,
              char** error) {
  return guarded(error, "cannot encode", [&] {
    OIIO::ImageSpec spec(width, height, 3, fullFloat ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::HALF);
    spec.attribute("compression", "zip");
    spec.attribute("oiio:ColorSpace", "Linear");
    // OpenImageIO writes the time of writing as capDate unless told a DateTime: an empty one keeps
    // the bytes a function of the pixels (the same render gives the same file, on any machine).
    spec.attribute("DateTime", "");
    encodeToMemory("openexr", spec, OIIO::TypeDesc::FLOAT, rgb, ctx, bytes);
  });
}

int encodeRaw(const char* format, int width, int height, int channels, int pixelType, const void* data, void* ctx,
              specula_imageio_bytes_fn bytes, char** error) {
  return guarded(error, "cannot encode", [&] {
    if (channels < 1 || channels > 4) fail("channels must be 1..4");
    const OIIO::TypeDesc type = typeOf(pixelType);
    OIIO::ImageSpec spec(width, height, channels, type);
    if (channels == 2) spec.alpha_channel = 1;
    spec.attribute("oiio:UnassociatedAlpha", 1);  // data is stored as given, not un-premultiplied
    encodeToMemory(format, spec, type, data, ctx, bytes);
  });
}

int probeMemory(const unsigned char* data, size_t size, const char* format, SpeculaImageInfo* info, char** error) {
  return guarded(error, "cannot read the header", [&] {
    OIIO::Filesystem::IOMemReader reader(const_cast<unsigned char*>(data), size);
    auto in = OIIO::ImageInput::create(format);
    if (!in) fail(oiioError<OIIO::ImageInput>(nullptr), SPECULA_IMAGEIO_NO_READER);
    if (!in->set_ioproxy(&reader)) fail("cannot attach memory reader: " + oiioError(in.get()));
    OIIO::ImageSpec spec;
    if (!in->open(std::string("specula-probe.") + format, spec)) fail("cannot open: " + oiioError(in.get()));
    *info = SpeculaImageInfo{};
    info->width = spec.width;
    info->height = spec.height;
    info->channels = spec.nchannels;
    info->pixel_type = spec.format == OIIO::TypeDesc::UINT8    ? SPECULA_IMAGEIO_UINT8
                       : spec.format == OIIO::TypeDesc::UINT16 ? SPECULA_IMAGEIO_UINT16
                       : spec.format == OIIO::TypeDesc::HALF   ? SPECULA_IMAGEIO_HALF
                       : spec.format == OIIO::TypeDesc::FLOAT  ? SPECULA_IMAGEIO_FLOAT
                                                               : -1;
    for (int c = 0; c < 4 && c < spec.nchannels; ++c) {
      const std::string& name = spec.channelnames[size_t(c)];
      std::strncpy(info->channel_names[c], name.c_str(), sizeof info->channel_names[c] - 1);
    }
    in->close();
  });
}

void freeMessage(char* message) { std::free(message); }

}  // namespace

extern "C" __attribute__((visibility("default"))) const SpeculaImageioApi* specula_imageio_api(void) {
  static const SpeculaImageioApi api = {
      SPECULA_IMAGEIO_ABI_VERSION, sizeof(SpeculaImageioApi), OIIO_VERSION_STRING,
      decodeFile, decodeMemory, encodeExr, encodeRaw, probeMemory, freeMessage,
  };
  return &api;
}
