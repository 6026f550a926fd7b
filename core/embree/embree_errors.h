#pragma once
// The exceptions the Embree layer throws, in a header that does not include Embree's, so that code
// outside core/embree (the server's job runner, the cluster's piece workers) can catch them.
#include <stdexcept>

namespace specula {

// A failed Embree call: EmbreeDevice's error callback throws it (core/embree/embree_device.h).
class EmbreeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A scene whose build would need more Embree memory than its cap allows.
class SceneMemoryLimitError : public EmbreeError {
 public:
  using EmbreeError::EmbreeError;
};

}  // namespace specula
