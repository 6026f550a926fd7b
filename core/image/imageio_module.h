#pragma once
// The image I/O module (libspecula_imageio.so, the only part of Specula that links OpenImageIO),
// loaded on first use: decoding an image (textures) or encoding an EXR. Commands that do neither
// (--help, validate of a scene without image textures, healthcheck, a PNG render) never load it.
//
// Where it is looked for, in order (the first that loads wins):
//   1. $SPECULA_IMAGEIO_MODULE, when set (then nothing else is tried);
//   2. next to the executable (build/server/ holds both `specula` and the module);
//   3. ../lib/specula/ relative to the executable's folder (an installed /usr/local/bin/specula
//      finds /usr/local/lib/specula/libspecula_imageio.so);
//   4. the build tree's path, compiled in (for the test and bench programs of that build tree).
#include <string>
#include <vector>

#include "core/image/imageio_abi.h"

namespace specula {

constexpr const char* kImageioModuleFile = "libspecula_imageio.so";

// Loads the module once (thread-safe) and returns its function table. Throws std::runtime_error
// naming every path tried, and why each failed, when it cannot be loaded (on every call: it is
// tried once per process).
const SpeculaImageioApi& imageioModule();

// Whether the module has been loaded by this process (never loads it).
bool imageioModuleLoaded();

// The path it was loaded from, empty when it has not been.
std::string imageioModulePath();

// The paths tried, in order (see above).
std::vector<std::string> imageioModuleCandidates();

// For a non-zero status of a module call: throws std::runtime_error("<what>: <message>") and frees
// the message. Does nothing for SPECULA_IMAGEIO_OK.
void throwOnImageioError(const SpeculaImageioApi& api, int status, char* message, const std::string& what);

}  // namespace specula
