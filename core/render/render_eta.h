#pragma once
// A render's progress as a user plans with it: how far along it is (a fraction that never goes
// down and is 1 only at the end) and the seconds left, from the measured rate of the recent work.
// The server's job status and the CLI's progress bar both use it.
//
// The way to the end is the samples the render is expected to take (RenderProgress::
// samplesExpected: the plan, or for an adaptive render the forecast of when its pixels converge),
// or the time limit when that comes first (the first pass, one sample per pixel, always
// completes). The rate is samples per second over the last half of the elapsed time, so a render
// whose speed changes (the machine gets busy, the remaining pixels are costlier) is followed.
#include <cstdint>
#include <deque>
#include <optional>

#include "core/render/renderer.h"

namespace specula {

struct RenderForecast {
  double fraction = 0;         // in [0, 1], never decreasing; 1 only once every planned sample is done
  std::optional<double> etaS;  // seconds left; unknown until enough work has been timed
};

class RenderEta {
 public:
  // firstPassSamples: the samples of the first pass (one per pixel); timeLimitS: when the render
  // will be stopped whatever its progress (0: no limit).
  RenderEta(int64_t firstPassSamples, double timeLimitS);
  RenderForecast update(const RenderProgress& p);
  const RenderForecast& last() const { return last_; }

  // ETA needs this much timed work: a share of the expected samples, or this much time.
  static constexpr double kMinShare = 0.02, kMinSeconds = 0.5;

 private:
  struct Point {
    double t;
    int64_t samples;
  };
  std::optional<double> samplesPerSecond(const RenderProgress& p);

  const int64_t firstPassSamples_;
  const double timeLimitS_;
  std::deque<Point> history_;  // (elapsed, samples done), oldest first, >= 20 ms apart
  RenderForecast last_;
};

}  // namespace specula
