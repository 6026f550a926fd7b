#pragma once
// A one-line progress bar on stderr: tiles done, elapsed, ETA. Redraws in place on a terminal;
// elsewhere (logs, CI) prints a line every few seconds.
#include <chrono>
#include <cstdio>

#include "core/render/renderer.h"

namespace specula::cli {

class ProgressBar {
 public:
  explicit ProgressBar(std::FILE* out);
  void update(const RenderProgress& p);
  void finish();

 private:
  std::FILE* out_;
  bool tty_;
  bool drawn_ = false;
  double lastDraw_ = -1e9;
};

}  // namespace specula::cli
