// The film region's byte form and the piece plan: exact round trips (every float bit pattern a
// film holds), refusal of anything else with a message naming what is wrong, and plans that cover
// a frame exactly once with tile-aligned pieces of about the asked size.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <set>

#include "core/render/film_region.h"
#include "core/render/piece_plan.h"

namespace specula {
namespace {

FilmRegion sampleRegion() {
  FilmRegion r;
  r.rect = {16, 32, 19, 34};  // 3 x 2
  const float odd[] = {0.0f, -0.0f, 1e-40f, 3.5f, std::numeric_limits<float>::max(), 1e30f};
  for (int i = 0; i < 6; ++i) {
    r.sums.push_back(Color(float(i) * 0.1f, odd[i], std::nextafter(1.0f, 2.0f)));
    r.lumOdd.push_back(odd[5 - i]);
    r.counts.push_back(uint32_t(i) * 1000003u);
  }
  return r;
}

bool sameBits(float a, float b) { return std::memcmp(&a, &b, 4) == 0; }

TEST(FilmRegionTest, ByteFormRoundTripsEveryBit) {
  const FilmRegion r = sampleRegion();
  const std::vector<unsigned char> bytes = encodeFilmRegion(r);
  EXPECT_EQ(bytes.size(), 24u + 6 * 20);
  const FilmRegion back = decodeFilmRegion(bytes.data(), bytes.size());
  EXPECT_EQ(back.rect.x0, 16);
  EXPECT_EQ(back.rect.y1, 34);
  for (size_t i = 0; i < 6; ++i) {
    for (int c = 0; c < 3; ++c) EXPECT_TRUE(sameBits(back.sums[i][c], r.sums[i][c])) << i << " " << c;
    EXPECT_TRUE(sameBits(back.lumOdd[i], r.lumOdd[i])) << i;
    EXPECT_EQ(back.counts[i], r.counts[i]);
  }
}

TEST(FilmRegionTest, AnythingElseIsRefusedSayingWhy) {
  std::vector<unsigned char> bytes = encodeFilmRegion(sampleRegion());
  auto message = [](std::vector<unsigned char> b) {
    try {
      decodeFilmRegion(b.data(), b.size());
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message({}).find("no SPFR header"), std::string::npos);
  auto other = bytes;
  other[4] = 3;
  EXPECT_NE(message(other).find("format 3"), std::string::npos);
  auto ratioFormat = bytes;  // format 2 is longer by the ratio sums
  ratioFormat[4] = 2;
  EXPECT_NE(message(ratioFormat).find("expected 336"), std::string::npos);
  auto shorter = bytes;
  shorter.pop_back();
  EXPECT_NE(message(shorter).find("expected 144"), std::string::npos);
  auto empty = bytes;
  empty[16] = 16;  // x1 = x0
  EXPECT_NE(message(empty).find("empty or too large"), std::string::npos);
  auto huge = bytes;
  huge[19] = 0x7f;  // x1 near 2^31
  EXPECT_NE(message(huge).find("empty or too large"), std::string::npos);
}

TEST(FilmRegionTest, ExtractAndStoreCopyTheFilmData) {
  Film a(40, 20, 16), b(40, 20, 16);
  const TileRect tile{16, 16, 32, 20};
  std::vector<Color> sums(tile.area(), Color(0.25f, 0.5f, 2.0f));
  std::vector<float> odd(tile.area(), 0.125f);
  std::vector<uint32_t> counts(tile.area(), 3);
  a.addTile(tile, sums.data(), odd.data(), counts.data());
  storeRegion(b, extractRegion(a, {0, 0, 40, 20}));
  EXPECT_EQ(a.image().rgb, b.image().rgb);
  EXPECT_EQ(b.samples(20, 17), 3u);
  EXPECT_EQ(b.samples(20, 15), 0u);
  EXPECT_THROW(extractRegion(a, {0, 0, 41, 20}), std::invalid_argument);
}

TEST(FilmRegionTest, RatioSumsRoundTripAndMakeThePixelsValue) {
  FilmRegion r = sampleRegion();
  for (int i = 0; i < 6; ++i) {
    RatioSums q;
    q.shadowed = Color(float(i), -0.0f, 1e-40f);
    q.unshadowed = float(i) + 0.5f;
    q.analytic = std::numeric_limits<float>::max();
    q.shadowedLumOdd = 1e30f;
    q.unshadowedOdd = std::nextafter(1.0f, 2.0f);
    q.analyticOdd = float(i) * 0.25f;
    r.ratio.push_back(q);
  }
  const std::vector<unsigned char> bytes = encodeFilmRegion(r);
  EXPECT_EQ(bytes[4], 2);
  EXPECT_EQ(bytes.size(), 24u + 6 * (20 + 32));
  const FilmRegion back = decodeFilmRegion(bytes.data(), bytes.size());
  ASSERT_EQ(back.ratio.size(), 6u);
  for (size_t i = 0; i < 6; ++i) {
    const RatioSums &a = r.ratio[i], &b = back.ratio[i];
    for (int c = 0; c < 3; ++c) EXPECT_TRUE(sameBits(a.shadowed[c], b.shadowed[c])) << i;
    for (auto f : {&RatioSums::unshadowed, &RatioSums::analytic, &RatioSums::shadowedLumOdd, &RatioSums::unshadowedOdd,
                   &RatioSums::analyticOdd})
      EXPECT_TRUE(sameBits(a.*f, b.*f)) << i;
  }
  // A pixel of 4 samples summing to 4 (grey), of which the shadowed light sums to 1 with its
  // unshadowed samples at 2 against a closed form of 3: 4 + 1 * (3 / 2 - 1) = 4.5, over 4 samples.
  Film ratioFilm(16, 16, 16, true);
  const Color sum(4.0f);
  const float lumOdd = 2.0f;
  const uint32_t count = 4;
  RatioSums q;
  q.shadowed = Color(1.0f);
  q.unshadowed = 2.0f;
  q.analytic = 3.0f;
  const TileRect one{0, 0, 1, 1};
  ratioFilm.addTile(one, &sum, &lumOdd, &count, &q);
  EXPECT_FLOAT_EQ(ratioFilm.image().at(0, 0).x, 1.125f);
  EXPECT_THROW(ratioFilm.addTile(one, &sum, &lumOdd, &count), std::invalid_argument);  // sums missing
  // A film made without ratio sums takes them from a region that has them (the cluster's merge).
  Film plain(16, 16, 16);
  EXPECT_FALSE(plain.hasRatio());
  storeRegion(plain, extractRegion(ratioFilm, {0, 0, 16, 16}));
  EXPECT_TRUE(plain.hasRatio());
  EXPECT_EQ(plain.image().rgb, ratioFilm.image().rgb);
  // With no unshadowed sample known, the plain sum stands.
  Film noSamples(16, 16, 16, true);
  q.unshadowed = 0.0f;
  noSamples.addTile(one, &sum, &lumOdd, &count, &q);
  EXPECT_FLOAT_EQ(noSamples.image().at(0, 0).x, 1.0f);
}

TEST(FilmRegionTest, TileAlignment) {
  const Film f(40, 20, 16);
  EXPECT_TRUE(f.isTileAligned({0, 0, 40, 20}));
  EXPECT_TRUE(f.isTileAligned({16, 0, 32, 16}));
  EXPECT_TRUE(f.isTileAligned({32, 16, 40, 20}));
  EXPECT_FALSE(f.isTileAligned({8, 0, 32, 16}));
  EXPECT_FALSE(f.isTileAligned({0, 0, 24, 16}));
  EXPECT_FALSE(f.isTileAligned({0, 0, 48, 20}));
  EXPECT_FALSE(f.isTileAligned({16, 0, 16, 16}));
}

void expectExactCover(const std::vector<TileRect>& pieces, int w, int h, int tile) {
  std::vector<int> covered(size_t(w) * h, 0);
  const Film film(w, h, tile);
  for (const TileRect& p : pieces) {
    ASSERT_TRUE(film.isTileAligned(p)) << p.x0 << " " << p.y0 << " " << p.x1 << " " << p.y1;
    for (int y = p.y0; y < p.y1; ++y)
      for (int x = p.x0; x < p.x1; ++x) ++covered[size_t(y) * w + x];
  }
  for (int c : covered) ASSERT_EQ(c, 1);
  for (size_t i = 1; i < pieces.size(); ++i)  // row-major
    ASSERT_TRUE(pieces[i].y0 > pieces[i - 1].y0 || (pieces[i].y0 == pieces[i - 1].y0 && pieces[i].x0 > pieces[i - 1].x0));
}

TEST(PiecePlanTest, PiecesCoverTheFrameOnceInRowMajorOrder) {
  for (int w : {1, 15, 16, 17, 150, 640, 5000})
    for (int h : {1, 16, 33, 120, 480})
      for (int64_t piece : {int64_t(0), int64_t(1), int64_t(256), int64_t(1000), int64_t(65536), int64_t(1) << 40}) {
        SCOPED_TRACE(std::to_string(w) + " x " + std::to_string(h) + ", " + std::to_string(piece) + " pixels");
        expectExactCover(planPieces(w, h, 16, piece), w, h, 16);
      }
}

TEST(PiecePlanTest, PieceSizesFollowTheSetting) {
  EXPECT_EQ(planPieces(640, 480, 16, 0).size(), 1u);
  EXPECT_EQ(planPieces(640, 480, 16, 640 * 480).size(), 1u);
  // 65536 pixels = 256 tiles = 6 rows of 40 tiles (61440 pixels): 5 bands, the last short.
  const auto bands = planPieces(640, 480, 16, 65536);
  ASSERT_EQ(bands.size(), 5u);
  EXPECT_EQ(bands[0].x1 - bands[0].x0, 640);
  EXPECT_EQ(bands[0].y1 - bands[0].y0, 96);
  // Smaller than a row of tiles: runs of tiles within a row.
  const auto runs = planPieces(640, 480, 16, 16 * 16 * 8);
  EXPECT_EQ(runs.size(), 5u * 30u);
  EXPECT_EQ(runs[0].x1 - runs[0].x0, 128);
  EXPECT_EQ(runs[0].y1 - runs[0].y0, 16);
  // Smaller than a tile: one tile each.
  EXPECT_EQ(planPieces(64, 32, 16, 10).size(), 8u);
}

}  // namespace
}  // namespace specula
