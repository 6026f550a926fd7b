// libFuzzer target: the mesh file readers (core/geometry/ply_loader.cpp, the OBJ path of
// mesh_io.cpp) and the engine on every mesh they accept. Scenes name only files inside the asset
// root, but those are whatever the deployment put there: a malformed one must be an error, never
// a crash. Input: the file's bytes. What is checked: fuzz::meshFileInput in fuzz_support.h.
#include <cstddef>
#include <cstdint>

#include "core/embree/embree_device.h"
#include "fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  (void)specula::EmbreeDevice::shared();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  specula::fuzz::abortOnFailure([&] { specula::fuzz::meshFileInput(data, size); });
  return 0;
}
