// The pieces of the PostgreSQL layer that need no server: how an error is classified by its
// SQLSTATE, the text each parameter type is sent as, and the checks on a list of migrations
// (the cluster's own list among them).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>

#include "server/cluster/db/migrations.h"
#include "server/cluster/db/pg.h"
#include "server/cluster/db/schema.h"

namespace specula::cluster {
namespace {

TEST(PgErrorStateTest, ConnectionLostAndSerializationFailureBySqlstate) {
  for (const char* lost : {"08000", "08003", "08006", "08001", "08P01", "57P01", "57P02", "57P03"}) {
    EXPECT_TRUE(PgError::connectionLostState(lost)) << lost;
    EXPECT_TRUE(PgError("x", lost, false).connectionLost()) << lost;
  }
  for (const char* other : {"", "42601", "42P01", "23505", "40001", "57014", "57P04", "0800"})
    EXPECT_FALSE(PgError::connectionLostState(other)) << other;
  EXPECT_TRUE(PgError("x", "", true).connectionLost());  // libpq's word that the connection is bad

  EXPECT_TRUE(PgError("x", "40001", false).serializationFailure());
  EXPECT_TRUE(PgError("x", "40P01", false).serializationFailure());
  for (const char* other : {"", "40002", "40003", "23505", "08006"})
    EXPECT_FALSE(PgError("x", other, false).serializationFailure()) << other;
  EXPECT_EQ(PgError("syntax", "42601", false).sqlstate(), "42601");
  EXPECT_STREQ(PgError("syntax", "42601", false).what(), "syntax");
}

TEST(PgParamTest, EachTypeIsSentAsPostgresReadsIt) {
  EXPECT_EQ(PgParam(int64_t{-9223372036854775807 - 1}).value(), "-9223372036854775808");
  EXPECT_EQ(PgParam(42).value(), "42");
  EXPECT_EQ(PgParam(uint16_t{65535}).value(), "65535");
  EXPECT_EQ(PgParam(true).value(), "true");
  EXPECT_EQ(PgParam(false).value(), "false");
  EXPECT_EQ(PgParam(0.1).value(), "0.1");  // the shortest text that reads back as the same double
  EXPECT_EQ(PgParam(-1e300).value(), "-1e+300");
  EXPECT_EQ(PgParam(std::numeric_limits<double>::quiet_NaN()).value(), "NaN");
  EXPECT_EQ(PgParam(std::numeric_limits<double>::infinity()).value(), "Infinity");
  EXPECT_EQ(PgParam(-std::numeric_limits<double>::infinity()).value(), "-Infinity");
  EXPECT_EQ(PgParam("text").value(), "text");
  EXPECT_FALSE(PgParam("text").isBinary());
  EXPECT_TRUE(PgParam(nullptr).isNull());
  EXPECT_TRUE(PgParam(std::optional<int>()).isNull());
  EXPECT_EQ(PgParam(std::optional<int>(7)).value(), "7");

  const PgParam bytes(std::vector<unsigned char>{0, 255, 'a'});
  EXPECT_TRUE(bytes.isBinary());
  EXPECT_EQ(bytes.value(), std::string("\0\xff" "a", 3));
  EXPECT_EQ(PgParam::bytea("\0\1", 2).value(), std::string("\0\1", 2));
}

TEST(PgParamTest, ATextValueWithANulIsRefused) {
  EXPECT_THROW(PgParam(std::string("a\0b", 3)), std::invalid_argument);
}

TEST(MigrationListTest, VersionsMustBePositiveAndIncreasing) {
  EXPECT_NO_THROW(checkMigrationList({}));
  EXPECT_NO_THROW(checkMigrationList({{1, "a", "SELECT 1"}, {2, "b", "SELECT 1"}, {5, "c", "SELECT 1"}}));
  EXPECT_THROW(checkMigrationList({{0, "zero", "SELECT 1"}}), std::invalid_argument);
  EXPECT_THROW(checkMigrationList({{2, "a", "SELECT 1"}, {1, "b", "SELECT 1"}}), std::invalid_argument);
  EXPECT_THROW(checkMigrationList({{1, "a", "SELECT 1"}, {1, "again", "SELECT 1"}}), std::invalid_argument);
  EXPECT_THROW(checkMigrationList({{1, nullptr, "SELECT 1"}}), std::invalid_argument);
}

TEST(MigrationListTest, TheClustersListIsWellFormed) {
  const auto& migrations = clusterMigrations();
  ASSERT_FALSE(migrations.empty());
  EXPECT_NO_THROW(checkMigrationList(migrations));
  EXPECT_EQ(migrations.front().version, 1);
}

TEST(MigrationListTest, TheTooNewMessageSaysWhatToDo) {
  EXPECT_STREQ(SchemaTooNew(7, 3).what(), "database schema version 7 is newer than this replica's 3: upgrade the replica");
}

}  // namespace
}  // namespace specula::cluster
