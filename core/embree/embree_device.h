#pragma once
// RAII owner of the Embree device. Embree reports errors through a callback; ours throws
// EmbreeError so a failed build or bad call surfaces as an exception, never as a silent no-op.
// A device may carry a memory cap: its memory monitor refuses any allocation that would take the
// device's Embree memory (BVH nodes, primitives, build scratch) over the cap, Embree then fails
// the call with RTC_ERROR_OUT_OF_MEMORY and capExceeded() says why.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <string>

#include <embree3/rtcore.h>

#include "core/embree/embree_errors.h"

namespace specula {

class EmbreeDevice {
 public:
  // memoryCapBytes = 0: no cap (no monitor is installed).
  explicit EmbreeDevice(const std::string& config = "", size_t memoryCapBytes = 0);
  ~EmbreeDevice();
  EmbreeDevice(const EmbreeDevice&) = delete;
  EmbreeDevice& operator=(const EmbreeDevice&) = delete;
  RTCDevice get() const { return device_; }

  bool capExceeded() const { return exceeded_.load(); }  // the monitor has refused an allocation

  // One device per process is enough: Embree shares its thread pool and memory monitor.
  static EmbreeDevice& shared();

 private:
  static bool monitor(void* self, ssize_t bytes, bool post);
  bool admit(ssize_t bytes, bool post);  // the monitor's accounting

  RTCDevice device_ = nullptr;
  const size_t cap_;
  std::atomic<int64_t> inUse_{0};
  std::atomic<bool> exceeded_{false};
};

}  // namespace specula
