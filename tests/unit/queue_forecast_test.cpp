// When a queued job starts, against schedules worked out by hand.
#include <gtest/gtest.h>

#include "server/queue_forecast.h"

namespace specula::server {
namespace {

TEST(QueueForecastTest, OneWorkerWaitsForTheRunningJobAndEveryJobAhead) {
  EXPECT_DOUBLE_EQ(*queueStartEta(1, {4.0}, {}), 4.0);
  EXPECT_DOUBLE_EQ(*queueStartEta(1, {4.0}, {2.0, 3.0}), 9.0);
  EXPECT_DOUBLE_EQ(*queueStartEta(1, {}, {}), 0.0);
}

TEST(QueueForecastTest, JobsAheadGoToTheWorkerFreeFirst) {
  // Workers free at 1 and 5; ahead: 3 (starts at 1 -> frees at 4), 2 (starts at 4 -> 6).
  // Then the free times are 5 and 6: this job starts at 5.
  EXPECT_DOUBLE_EQ(*queueStartEta(2, {5.0, 1.0}, {3.0, 2.0}), 5.0);
  // An idle worker takes the first job ahead at once.
  EXPECT_DOUBLE_EQ(*queueStartEta(2, {5.0}, {3.0}), 3.0);
  EXPECT_DOUBLE_EQ(*queueStartEta(3, {5.0}, {3.0}), 0.0);
}

TEST(QueueForecastTest, UnknownWhenAnyTimeItNeedsIsUnknown) {
  EXPECT_FALSE(queueStartEta(1, {std::nullopt}, {}));
  EXPECT_FALSE(queueStartEta(1, {2.0}, {std::nullopt}));
  EXPECT_FALSE(queueStartEta(0, {}, {}));
}

}  // namespace
}  // namespace specula::server
