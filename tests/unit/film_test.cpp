// The film stores pixels tile by tile; what it gives back (image, moments, per-pixel counts, the
// error estimate) is row-major and must not depend on that layout, on the image size not being a
// multiple of the tile size, or on threads adding different tiles at the same time.
#include <gtest/gtest.h>

#include <cmath>
#include <thread>
#include <vector>

#include "core/render/error_estimate.h"
#include "core/render/film.h"

namespace specula {
namespace {

// A value unique to each pixel and pass, so any mix-up of pixels shows.
Color valueAt(int x, int y, int pass) { return Color(float(x) + 0.25f, float(y) + 0.5f, float(pass + 1)); }

std::vector<TileRect> grid(int w, int h, int ts) {
  std::vector<TileRect> tiles;
  for (int y = 0; y < h; y += ts)
    for (int x = 0; x < w; x += ts) tiles.push_back({x, y, std::min(x + ts, w), std::min(y + ts, h)});
  return tiles;
}

// One pass over a tile: pixel (x, y) gets `samples` samples whose sum is samples * valueAt and
// whose odd samples' luminance sum is 1.5 * pass + x (arbitrary, but known).
void addPass(Film& film, const TileRect& t, int pass, uint32_t samples) {
  std::vector<Color> sums;
  std::vector<float> odd;
  std::vector<uint32_t> counts;
  for (int y = t.y0; y < t.y1; ++y)
    for (int x = t.x0; x < t.x1; ++x) {
      const bool skipped = (x + y + pass) % 7 == 0;  // some pixels take no sample in some passes
      sums.push_back(skipped ? Color(0.0f) : valueAt(x, y, pass) * float(samples));
      odd.push_back(skipped ? 0.0f : 1.5f * float(pass) + float(x));
      counts.push_back(skipped ? 0u : samples);
    }
  film.addTile(t, sums.data(), odd.data(), counts.data());
}

struct Expected {
  Color sum{0.0f};
  float odd = 0;
  uint32_t count = 0;
};

std::vector<Expected> expectedAfter(int w, int h, int passes, uint32_t samples) {
  std::vector<Expected> e(size_t(w) * h);
  for (int pass = 0; pass < passes; ++pass)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        if ((x + y + pass) % 7 == 0) continue;
        Expected& p = e[size_t(y) * w + x];
        p.sum += valueAt(x, y, pass) * float(samples);
        p.odd += 1.5f * float(pass) + float(x);
        p.count += samples;
      }
  return e;
}

void expectMatches(const Film& film, const std::vector<Expected>& e) {
  const int w = film.width(), h = film.height();
  const FloatImage img = film.image();
  const FilmMoments m = film.moments();
  ASSERT_EQ(img.width, w);
  ASSERT_EQ(m.mean.size(), size_t(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const Expected& p = e[size_t(y) * w + x];
      const size_t i = size_t(y) * w + x;
      ASSERT_EQ(film.samples(x, y), p.count) << x << "," << y;
      ASSERT_EQ(m.count[i], p.count) << x << "," << y;
      const Color mean = p.count ? p.sum / float(p.count) : Color(0.0f);
      ASSERT_EQ(img.at(x, y), mean) << x << "," << y;
      ASSERT_EQ(m.mean[i], p.count ? luminance(p.sum) / float(p.count) : 0.0f);
      if (p.count >= 2) {
        const float even = luminance(p.sum) - p.odd;
        ASSERT_EQ(m.halfDiff[i], even / float((p.count + 1) / 2) - p.odd / float(p.count / 2));
      }
    }
}

TEST(FilmTest, TileStorageGivesRowMajorResultsForSizesNotMultipleOfTheTile) {
  for (const int ts : {16, 5, 1}) {
    const int w = 37, h = 21;
    Film film(w, h, ts);
    const std::vector<TileRect> tiles = grid(w, h, ts);
    ASSERT_EQ(film.tiles().size(), tiles.size());
    for (size_t i = 0; i < tiles.size(); ++i) {
      const TileRect& a = film.tiles()[i];
      ASSERT_TRUE(a.x0 == tiles[i].x0 && a.y0 == tiles[i].y0 && a.x1 == tiles[i].x1 && a.y1 == tiles[i].y1) << i;
    }
    for (int pass = 0; pass < 3; ++pass)
      for (const TileRect& t : grid(w, h, ts)) addPass(film, t, pass, 2);
    SCOPED_TRACE(ts);
    expectMatches(film, expectedAfter(w, h, 3, 2));
  }
}

TEST(FilmTest, ThreadsAddingDifferentTilesAtOnceLoseNothing) {
  const int w = 130, h = 70, ts = 16, passes = 20;
  Film film(w, h, ts);
  const std::vector<TileRect> tiles = grid(w, h, ts);
  for (int pass = 0; pass < passes; ++pass) {
    // Four threads, interleaved tiles, so neighbours are written at the same time.
    std::vector<std::thread> threads;
    for (int k = 0; k < 4; ++k)
      threads.emplace_back([&, k] {
        for (size_t t = size_t(k); t < tiles.size(); t += 4) addPass(film, tiles[t], pass, 3);
      });
    // A reader at the same time sees whole tiles only: every pixel of a tile has the same number
    // of passes (counts are 3 per pass taken, and skipped pixels are known).
    const FilmMoments m = film.moments();
    for (auto& th : threads) th.join();
    for (const TileRect& t : tiles) {
      int passesSeen = -1;
      for (int y = t.y0; y < t.y1; ++y)
        for (int x = t.x0; x < t.x1; ++x) {
          if ((x + y + pass) % 7 == 0) continue;  // this pass skips it: cannot tell
          const uint32_t c = m.count[size_t(y) * w + x];
          int taken = 0;  // passes before `pass` that sampled (x, y)
          for (int p = 0; p < pass; ++p) taken += (x + y + p) % 7 != 0;
          const int seen = c == uint32_t(3 * taken) ? 0 : c == uint32_t(3 * (taken + 1)) ? 1 : -2;
          ASSERT_NE(seen, -2) << "pixel " << x << "," << y << " has count " << c;
          if (passesSeen < 0) passesSeen = seen;
          ASSERT_EQ(seen, passesSeen) << "torn tile at " << t.x0 << "," << t.y0;
        }
    }
  }
  expectMatches(film, expectedAfter(w, h, passes, 3));
}

TEST(FilmTest, ATileOffTheGridIsRefused) {
  Film film(64, 64, 16);
  const Color sums[16] = {};
  const float odd[16] = {};
  const uint32_t counts[16] = {};
  EXPECT_THROW(film.addTile({8, 0, 12, 4}, sums, odd, counts), std::invalid_argument);
  EXPECT_THROW(film.addTile({0, 0, 32, 1}, sums, odd, counts), std::invalid_argument);
  EXPECT_NO_THROW(film.addTile({16, 48, 20, 52}, sums, odd, counts));
}

TEST(FilmTest, ErrorEstimateIsTheRmsHalfDifferenceOverTheMean) {
  // Two pixels, each with samples 0 (even) and 1 (odd): A = even mean, B = odd mean,
  // e^2 = (A - B)^2 / 4; relative RMSE = sqrt(mean e^2) / mean luminance.
  Film film(2, 1, 16);
  const float a[2] = {1.0f, 3.0f}, b[2] = {0.5f, 2.0f};
  Color sums[2];
  float odd[2];
  const uint32_t counts[2] = {2, 2};
  for (int i = 0; i < 2; ++i) {
    sums[i] = Color(a[i] + b[i]);  // grey: luminance equals the value
    odd[i] = b[i];
  }
  film.addTile({0, 0, 2, 1}, sums, odd, counts);
  const ImageErrorEstimate e = estimateImageError(film);
  const double mean = ((1.0 + 0.5) / 2 + (3.0 + 2.0) / 2) / 2;
  const double rmse = std::sqrt((0.25 * 0.5 * 0.5 + 0.25 * 1.0 * 1.0) / 2);
  EXPECT_NEAR(e.meanLuminance, mean, 1e-6);
  EXPECT_NEAR(e.relativeRmse, rmse / mean, 1e-6);
}

TEST(FilmTest, ErrorEstimateIsUnknownUntilEveryPixelHasTwoSamples) {
  Film film(2, 1, 16);
  const Color sums[2] = {Color(1.0f), Color(2.0f)};
  const float odd[2] = {0.0f, 1.0f};
  const uint32_t counts[2] = {1, 2};
  film.addTile({0, 0, 2, 1}, sums, odd, counts);
  EXPECT_EQ(estimateImageError(film).relativeRmse, -1);
}

}  // namespace
}  // namespace specula

namespace specula {
namespace {

TEST(FilmTest, UpdatedMomentsEqualFreshOnes) {
  // An adaptive render updates only the pixels a pass sampled (Film::updateMoments).
  const int w = 37, h = 21, ts = 16;
  Film film(w, h, ts);
  for (const TileRect& t : grid(w, h, ts)) addPass(film, t, 0, 2);
  FilmMoments m;
  film.updateMoments(m, {});  // empty: computed whole
  ASSERT_EQ(m.count.size(), size_t(w) * h);
  // A second pass over the tile at (16, 0) only: those pixels changed.
  const TileRect t{16, 0, 32, 16};
  addPass(film, t, 1, 3);
  std::vector<uint8_t> changed(size_t(w) * h, 0);
  for (int y = t.y0; y < t.y1; ++y)
    for (int x = t.x0; x < t.x1; ++x) changed[size_t(y) * w + x] = 1;
  film.updateMoments(m, changed);
  const FilmMoments fresh = film.moments();
  EXPECT_EQ(m.mean, fresh.mean);
  EXPECT_EQ(m.halfDiff, fresh.halfDiff);
  EXPECT_EQ(m.count, fresh.count);
}

}  // namespace
}  // namespace specula
