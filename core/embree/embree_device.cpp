#include "core/embree/embree_device.h"

#include "core/embree/tsan_annotations.h"

namespace specula {
namespace {

const char* errorName(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE: return "none";
    case RTC_ERROR_UNKNOWN: return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
  }
  return "error";
}

void onEmbreeError(void*, RTCError code, const char* message) {
  if (code == RTC_ERROR_NONE) return;
  throw EmbreeError(std::string("Embree: ") + errorName(code) + (message ? std::string(": ") + message : ""));
}

}  // namespace

EmbreeDevice::EmbreeDevice(const std::string& config, size_t memoryCapBytes) : cap_(memoryCapBytes) {
  device_ = rtcNewDevice(config.empty() ? nullptr : config.c_str());
  if (!device_) throw EmbreeError(std::string("Embree: cannot create device: ") + errorName(rtcGetDeviceError(nullptr)));
  rtcSetDeviceErrorFunction(device_, onEmbreeError, nullptr);
  if (cap_ > 0) rtcSetDeviceMemoryMonitorFunction(device_, &EmbreeDevice::monitor, this);
  detail::tsanRelease(this);  // to the monitor, on TBB workers (tsan_annotations.h)
}

// Called from any of Embree's threads, before (post = false) or after (post = true) an allocation
// (bytes > 0) or a free (bytes < 0). A refused allocation that has not happened yet is not
// counted; one that has happened is, as Embree frees it later (rtcSetDeviceMemoryMonitorFunction(3)).
bool EmbreeDevice::monitor(void* self, ssize_t bytes, bool post) {
  auto* d = static_cast<EmbreeDevice*>(self);
  // The monitor runs on TBB workers, handed work inside TBB where TSan cannot see it: acquire what
  // the constructor released, release to the destructor (no-ops unless built with TSan).
  detail::tsanAcquire(d);
  const bool ok = d->admit(bytes, post);
  detail::tsanRelease(d);
  return ok;
}

bool EmbreeDevice::admit(ssize_t bytes, bool post) {
  if (bytes <= 0) {
    inUse_ += bytes;
    return true;
  }
  const int64_t after = inUse_.fetch_add(bytes) + bytes;
  const bool fits = after <= int64_t(cap_);
  if (!fits) {
    exceeded_ = true;
    if (!post) inUse_ -= bytes;
    return false;
  }
  return true;
}

EmbreeDevice::~EmbreeDevice() {
  detail::tsanAcquire(this);  // every monitor call has returned (tsan_annotations.h)
  if (device_) rtcReleaseDevice(device_);
}

EmbreeDevice& EmbreeDevice::shared() {
  static EmbreeDevice device;
  return device;
}

}  // namespace specula
