// RenderEta against hand-made progress reports whose answers are known: a steady rate gives the
// exact time left; the fraction never goes down and is 1 only at the end; nothing is claimed
// before enough work is timed or before an adaptive render's first forecast; a time limit caps
// the ETA except for the first pass.
#include <gtest/gtest.h>

#include "core/render/render_eta.h"

namespace specula {
namespace {

RenderProgress at(double t, int64_t done, int64_t planned, int64_t expected = 0, bool known = true) {
  RenderProgress p;
  p.elapsedS = t;
  p.samplesDone = done;
  p.samplesPlanned = planned;
  p.samplesExpected = expected ? expected : planned;
  p.expectedKnown = known;
  return p;
}

TEST(RenderEtaTest, SteadyRateGivesTheExactTimeLeft) {
  RenderEta eta(100, 0);
  // 1000 samples per second, 10000 planned: at t the time left is 10 - t.
  for (int k = 1; k < 100; ++k) {
    const double t = k / 10.0;
    const RenderForecast f = eta.update(at(t, int64_t(k) * 100, 10000));
    EXPECT_NEAR(f.fraction, t / 10, 1e-3) << t;
    if (t >= RenderEta::kMinSeconds) {
      ASSERT_TRUE(f.etaS) << t;
      EXPECT_NEAR(*f.etaS, 10 - t, 1e-6 + 1e-3 * (10 - t)) << t;
    }
  }
  const RenderForecast end = eta.update(at(10, 10000, 10000));
  EXPECT_EQ(end.fraction, 1.0);
  EXPECT_EQ(*end.etaS, 0.0);
}

TEST(RenderEtaTest, UnknownUntilEnoughWorkIsTimed) {
  RenderEta eta(100, 0);
  EXPECT_FALSE(eta.update(at(0.01, 10, 100000)).etaS);  // 0.01% done after 10 ms
  EXPECT_FALSE(eta.update(at(0.1, 1000, 100000)).etaS);
  EXPECT_TRUE(eta.update(at(0.2, 3000, 100000)).etaS);  // 3% done
}

TEST(RenderEtaTest, FollowsAChangeOfSpeedWithinHalfTheElapsedTime) {
  RenderEta eta(100, 0);
  // 1000/s for 4 s, then 250/s (the machine got busy): the ETA uses the recent rate.
  int64_t done = 0;
  std::optional<double> last;
  for (int k = 1; k <= 160; ++k) {
    const double t = 0.05 * k;
    done += t <= 4.0 ? 50 : 12;
    last = eta.update(at(t, done, 100000)).etaS;
  }
  // At t = 8 the last half (4..8 s) ran at 240/s.
  ASSERT_TRUE(last);
  EXPECT_NEAR(*last, double(100000 - done) / 240.0, 0.02 * double(100000 - done) / 240.0);
}

TEST(RenderEtaTest, AdaptiveRenderWaitsForItsForecastAndNeverGoesBack) {
  RenderEta eta(100, 0);
  const int64_t planned = 1024 * 1000;
  // Before the first forecast: the way to the end is unknown.
  RenderForecast f = eta.update(at(1.0, 2000, planned, planned, false));
  EXPECT_FALSE(f.etaS);
  EXPECT_NEAR(f.fraction, 2000.0 / planned, 1e-9);
  // The forecast: 20000 samples in all. 4000 done at 2 s (2000/s over the last half): 8 s left.
  f = eta.update(at(2.0, 4000, planned, 20000, true));
  EXPECT_NEAR(f.fraction, 0.2, 1e-9);
  ASSERT_TRUE(f.etaS);
  EXPECT_NEAR(*f.etaS, 8.0, 1e-9);
  // A later forecast that needs more: the fraction holds, the ETA grows.
  f = eta.update(at(3.0, 6000, planned, 60000, true));
  EXPECT_NEAR(f.fraction, 0.2, 1e-9);
  EXPECT_NEAR(*f.etaS, 27.0, 1e-9);
  // A forecast overtaken by the work: below 1 until the render ends.
  f = eta.update(at(4.0, 70000, planned, 60000, true));
  EXPECT_LT(f.fraction, 1.0);
  EXPECT_EQ(*f.etaS, 0.0);
}

TEST(RenderEtaTest, TimeLimitCapsTheEtaAfterTheFirstPass) {
  RenderEta eta(1000, 5.0);  // 1000 pixels, a 5 s limit, 100 samples per second
  RenderForecast f = eta.update(at(2.0, 200, 100000));
  // The first pass (1000 samples) needs 8 s more: it completes whatever the limit.
  ASSERT_TRUE(f.etaS);
  EXPECT_NEAR(*f.etaS, 8.0, 1e-9);
  f = eta.update(at(11.0, 1100, 100000));
  EXPECT_EQ(*f.etaS, 0.0);  // past the limit, first pass done: it stops now
  RenderEta eta2(100, 5.0);
  f = eta2.update(at(2.0, 2000, 1000000));
  EXPECT_NEAR(*f.etaS, 3.0, 1e-9);          // the limit comes long before the samples
  EXPECT_NEAR(f.fraction, 2.0 / 5.0, 1e-9);  // and measures the way
}

}  // namespace
}  // namespace specula
