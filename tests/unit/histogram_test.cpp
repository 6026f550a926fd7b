// The Prometheus histogram of /metrics (server/histogram.h) against counts worked out by hand.
#include <gtest/gtest.h>

#include <limits>
#include <sstream>
#include <stdexcept>

#include "server/histogram.h"

using specula::server::formatBound;
using specula::server::Histogram;

namespace {

TEST(Histogram, BucketsAreCumulativeInclusiveAndInfEqualsCount) {
  Histogram h({0.1, 0.5, 1});
  for (double v : {0.05, 0.1, 0.3, 0.7, 2.0, 5.0}) h.observe(v);
  // <= 0.1: 0.05 and 0.1 (le is inclusive); <= 0.5: and 0.3; <= 1: and 0.7; +Inf: all six.
  EXPECT_EQ(h.cumulativeCounts(), (std::vector<uint64_t>{2, 3, 4, 6}));
  EXPECT_EQ(h.count(), 6u);
  EXPECT_DOUBLE_EQ(h.sum(), 8.15);
}

TEST(Histogram, EmptyHasZeroEverywhere) {
  const Histogram h({1, 2});
  EXPECT_EQ(h.cumulativeCounts(), (std::vector<uint64_t>{0, 0, 0}));
  EXPECT_EQ(h.count(), 0u);
  EXPECT_EQ(h.sum(), 0);
}

TEST(Histogram, WritesTheTextFormat) {
  Histogram h({0.0005, 2.5, 60});
  h.observe(0.25);
  h.observe(0.5);
  h.observe(100);
  std::ostringstream labelled, bare;
  h.write(labelled, "x_seconds", "route=\"/a\",method=\"GET\"");
  EXPECT_EQ(labelled.str(),
            "x_seconds_bucket{route=\"/a\",method=\"GET\",le=\"0.0005\"} 0\n"
            "x_seconds_bucket{route=\"/a\",method=\"GET\",le=\"2.5\"} 2\n"
            "x_seconds_bucket{route=\"/a\",method=\"GET\",le=\"60\"} 2\n"
            "x_seconds_bucket{route=\"/a\",method=\"GET\",le=\"+Inf\"} 3\n"
            "x_seconds_sum{route=\"/a\",method=\"GET\"} 100.75\n"
            "x_seconds_count{route=\"/a\",method=\"GET\"} 3\n");
  h.write(bare, "x_seconds", "");
  EXPECT_EQ(bare.str(),
            "x_seconds_bucket{le=\"0.0005\"} 0\n"
            "x_seconds_bucket{le=\"2.5\"} 2\n"
            "x_seconds_bucket{le=\"60\"} 2\n"
            "x_seconds_bucket{le=\"+Inf\"} 3\n"
            "x_seconds_sum 100.75\n"
            "x_seconds_count 3\n");
}

TEST(Histogram, BoundsAreFormattedAsTheClientLibrariesDo) {
  EXPECT_EQ(formatBound(0.0005), "0.0005");
  EXPECT_EQ(formatBound(0.01), "0.01");
  EXPECT_EQ(formatBound(2.5), "2.5");
  EXPECT_EQ(formatBound(3600), "3600");
}

TEST(Histogram, RejectsBoundsThatAreNotAscending) {
  EXPECT_THROW(Histogram({1, 1}), std::invalid_argument);
  EXPECT_THROW(Histogram({2, 1}), std::invalid_argument);
  EXPECT_THROW(Histogram({1, std::numeric_limits<double>::infinity()}), std::invalid_argument);
}

}  // namespace
