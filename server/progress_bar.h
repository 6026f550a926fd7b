#pragma once
// A one-line progress bar on stderr: the fraction of the way done, tiles, elapsed, ETA and, where
// the sampler gives an honest one, the estimated error (core/render/render_eta.h). Redraws in
// place on a terminal; elsewhere (logs, CI) prints a line every few seconds.
#include <cstdio>

#include "core/render/render_eta.h"
#include "core/render/renderer.h"

namespace specula::cli {

class ProgressBar {
 public:
  // pixels: of the image (the first pass); timeLimitS: the scene's time limit (0: none).
  ProgressBar(std::FILE* out, int64_t pixels, double timeLimitS);
  void update(const RenderProgress& p);
  // Ends the bar; on a terminal it is redrawn with the final error estimate (the last tile's
  // report precedes the estimate of the last pass).
  void finish(const RenderStats& stats);

 private:
  std::FILE* out_;
  bool tty_;
  bool drawn_ = false;
  double lastDraw_ = -1e9;
  RenderProgress last_;
  RenderEta eta_;
  void draw(const RenderProgress& p, const RenderForecast& f);
};

}  // namespace specula::cli
