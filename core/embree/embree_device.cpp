#include "core/embree/embree_device.h"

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

EmbreeDevice::EmbreeDevice(const std::string& config) {
  device_ = rtcNewDevice(config.empty() ? nullptr : config.c_str());
  if (!device_) throw EmbreeError(std::string("Embree: cannot create device: ") + errorName(rtcGetDeviceError(nullptr)));
  rtcSetDeviceErrorFunction(device_, onEmbreeError, nullptr);
}

EmbreeDevice::~EmbreeDevice() {
  if (device_) rtcReleaseDevice(device_);
}

EmbreeDevice& EmbreeDevice::shared() {
  static EmbreeDevice device;
  return device;
}

}  // namespace specula
