// libFuzzer target: the scene loader, and the engine on every scene it accepts. Input: one scene
// document (JSON text). What is checked: fuzz::sceneLoaderInput in fuzz_support.h.
#include <cstddef>
#include <cstdint>

#include "core/embree/embree_device.h"
#include "fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  (void)specula::fuzz::assetRoot();
  (void)specula::EmbreeDevice::shared();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  specula::fuzz::abortOnFailure(
      [&] { specula::fuzz::sceneLoaderInput(std::string_view(reinterpret_cast<const char*>(data), size)); });
  return 0;
}
