#include "core/render/render_eta.h"

#include <algorithm>

namespace specula {
namespace {

// Below 1 until the end: a forecast can be short, and only the last sample makes a render done.
constexpr double kBeforeEnd = 0.999;

}  // namespace

RenderEta::RenderEta(int64_t firstPassSamples, double timeLimitS)
    : firstPassSamples_(firstPassSamples), timeLimitS_(timeLimitS) {}

std::optional<double> RenderEta::samplesPerSecond(const RenderProgress& p) {
  if (history_.empty() || p.elapsedS - history_.back().t >= 0.02) history_.push_back({p.elapsedS, p.samplesDone});
  // The window: the last half of the elapsed time (the oldest point inside it).
  while (history_.size() > 2 && history_[1].t <= 0.5 * p.elapsedS) history_.pop_front();
  const Point from = history_.front().t <= 0.5 * p.elapsedS ? history_.front() : Point{0, 0};
  const double dt = p.elapsedS - from.t;
  const double ds = double(p.samplesDone - from.samples);
  if (dt <= 0 || ds <= 0) return std::nullopt;
  return ds / dt;
}

RenderForecast RenderEta::update(const RenderProgress& p) {
  const int64_t planned = std::max<int64_t>(p.samplesPlanned, 1);
  const int64_t expected = std::clamp<int64_t>(p.samplesExpected > 0 ? p.samplesExpected : planned, 1, planned);
  const std::optional<double> rate = samplesPerSecond(p);
  const bool done = p.samplesDone >= planned;

  double fraction = std::min(double(p.samplesDone) / double(expected), done ? 1.0 : kBeforeEnd);
  std::optional<double> eta;
  const bool timed = double(p.samplesDone) >= kMinShare * double(expected) || p.elapsedS >= kMinSeconds;
  if (done) {
    eta = 0.0;
  } else if (rate && timed && p.expectedKnown) {
    eta = double(std::max<int64_t>(expected - p.samplesDone, 0)) / *rate;
  }
  // A time limit cuts the way short, but the first pass completes whatever the limit.
  if (timeLimitS_ > 0 && !done) {
    const double untilLimit = std::max(0.0, timeLimitS_ - p.elapsedS);
    if (p.samplesDone >= firstPassSamples_) {
      fraction = std::max(fraction, std::min(p.elapsedS / timeLimitS_, kBeforeEnd));
      if (eta) eta = std::min(*eta, untilLimit);
    } else if (eta) {
      eta = std::max(double(firstPassSamples_ - p.samplesDone) / *rate, std::min(*eta, untilLimit));
    }
  }
  last_.fraction = std::max(last_.fraction, fraction);
  last_.etaS = eta;
  return last_;
}

}  // namespace specula
