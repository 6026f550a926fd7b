#pragma once
// RAII owner of the Embree device. Embree reports errors through a callback; ours throws
// EmbreeError so a failed build or bad call surfaces as an exception, never as a silent no-op.
#include <stdexcept>
#include <string>

#include <embree3/rtcore.h>

namespace specula {

class EmbreeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class EmbreeDevice {
 public:
  explicit EmbreeDevice(const std::string& config = "");
  ~EmbreeDevice();
  EmbreeDevice(const EmbreeDevice&) = delete;
  EmbreeDevice& operator=(const EmbreeDevice&) = delete;
  RTCDevice get() const { return device_; }

  // One device per process is enough: Embree shares its thread pool and memory monitor.
  static EmbreeDevice& shared();

 private:
  RTCDevice device_ = nullptr;
};

}  // namespace specula
