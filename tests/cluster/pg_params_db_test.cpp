// Values through a real server and back: each parameter type as the server reads it (checked on
// the server's side too, so that a wrong encoding cannot cancel out a wrong decoding), NULL, every
// byte value in a bytea and a 1 MiB blob in the cluster's blob table.
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "cluster/postgres_suite.h"
#include "server/cluster/db/migrations.h"
#include "server/cluster/db/schema.h"

namespace specula::test {
namespace {

using cluster::PgConnection;
using cluster::PgParam;

class ParamsDbTest : public PostgresSuite {};

TEST_F(ParamsDbTest, TextComesBackAsSent) {
  PgConnection c = connect();
  const std::vector<std::string> texts{"", "plain", "it's \"quoted\" \\ back", "ünïcødé ✓ 漢字", std::string(100000, 'x')};
  for (const std::string& s : texts) {
    const auto r = c.exec("SELECT $1::text, octet_length($1::text)", {s});
    ASSERT_EQ(r.rows(), 1);
    EXPECT_EQ(r.text(0, 0), s);
    EXPECT_EQ(r.int64(0, 1), static_cast<int64_t>(s.size()));
    EXPECT_FALSE(r.isNull(0, 0));
  }
}

TEST_F(ParamsDbTest, IntegersDoublesAndBooleans) {
  PgConnection c = connect();
  for (const int64_t v :
       {int64_t{0}, int64_t{-1}, std::numeric_limits<int64_t>::min(), std::numeric_limits<int64_t>::max()}) {
    const auto r = c.exec("SELECT $1::bigint, $1::bigint = $2::numeric", {v, std::to_string(v)});
    EXPECT_EQ(r.int64(0, 0), v);
    EXPECT_TRUE(r.boolean(0, 1));
  }
  for (const double v : {0.0, -0.0, 0.1, 1.0 / 3.0, -1e308, 5e-324, std::numeric_limits<double>::max(),
                         std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()}) {
    const auto r = c.exec("SELECT $1::float8", {v});
    const double back = r.float64(0, 0);
    EXPECT_EQ(back, v) << r.text(0, 0);
    EXPECT_EQ(std::signbit(back), std::signbit(v)) << r.text(0, 0);
  }
  EXPECT_TRUE(std::isnan(c.exec("SELECT $1::float8", {std::nan("")}).float64(0, 0)));
  // The server's own reading of the text we send: 0.1 is the double nearest 0.1.
  EXPECT_TRUE(c.exec("SELECT $1::float8 = 0.1::float8", {0.1}).boolean(0, 0));

  const auto b = c.exec("SELECT $1::boolean, $2::boolean, NOT $1::boolean", {true, false});
  EXPECT_TRUE(b.boolean(0, 0));
  EXPECT_FALSE(b.boolean(0, 1));
  EXPECT_FALSE(b.boolean(0, 2));
}

TEST_F(ParamsDbTest, NullGoesAndComesBack) {
  PgConnection c = connect();
  const auto r = c.exec("SELECT $1::text IS NULL, $1::text, $2::bigint, $3::bytea",
                        {nullptr, std::optional<int64_t>(), std::optional<std::vector<unsigned char>>()});
  EXPECT_TRUE(r.boolean(0, 0));
  for (int col = 1; col < 4; ++col) EXPECT_TRUE(r.isNull(0, col));
  EXPECT_EQ(r.text(0, 1), "");
  EXPECT_THROW(r.int64(0, 2), cluster::PgError);  // a NULL is not a number
  EXPECT_THROW(r.bytes(0, 3), cluster::PgError);
  EXPECT_THROW(r.isNull(1, 0), std::out_of_range);
  EXPECT_THROW(r.isNull(0, 4), std::out_of_range);
}

TEST_F(ParamsDbTest, EveryByteValueInABytea) {
  PgConnection c = connect();
  std::vector<unsigned char> all(256);
  for (int i = 0; i < 256; ++i) all[i] = static_cast<unsigned char>(i);
  std::string hex;
  for (unsigned char b : all) hex += "0123456789abcdef"[b >> 4], hex += "0123456789abcdef"[b & 15];
  const auto r = c.exec("SELECT $1, octet_length($1), encode($1, 'hex') = $2", {all, hex});
  EXPECT_EQ(r.bytes(0, 0), all);
  EXPECT_EQ(r.int64(0, 1), 256);
  EXPECT_TRUE(r.boolean(0, 2));  // the server holds the bytes we meant
  // An empty bytea is not NULL.
  const auto empty = c.exec("SELECT $1, $1 IS NULL", {std::vector<unsigned char>{}});
  EXPECT_TRUE(empty.bytes(0, 0).empty());
  EXPECT_FALSE(empty.boolean(0, 1));
  // The older escape output decodes to the same bytes.
  c.exec("SET bytea_output = escape");
  EXPECT_EQ(c.exec("SELECT $1", {all}).bytes(0, 0), all);
}

TEST_F(ParamsDbTest, AMebibyteBlobInTheBlobTable) {
  PgConnection c = connect();
  ASSERT_EQ(cluster::migrate(c, cluster::clusterMigrations()), cluster::clusterMigrations().back().version);
  std::vector<unsigned char> blob(1 << 20);
  std::mt19937 random(12345);
  for (auto& b : blob) b = static_cast<unsigned char>(random());
  const auto inserted = c.exec(
      "INSERT INTO specula_blobs (sha256, size, bytes) VALUES (sha256($1), octet_length($1), $1) RETURNING sha256",
      {blob});
  EXPECT_EQ(inserted.affectedRows(), 1);
  const std::vector<unsigned char> key = inserted.bytes(0, 0);
  ASSERT_EQ(key.size(), 32u);
  const auto r = c.exec("SELECT size, bytes, created_at IS NOT NULL FROM specula_blobs WHERE sha256 = $1", {key});
  ASSERT_EQ(r.rows(), 1);
  EXPECT_EQ(r.int64(0, r.column("size")), 1 << 20);
  EXPECT_TRUE(r.bytes(0, r.column("bytes")) == blob);
  EXPECT_TRUE(r.boolean(0, 2));
  // The same content is the same key: stored once.
  EXPECT_THROW(c.exec("INSERT INTO specula_blobs (sha256, size, bytes) VALUES (sha256($1), octet_length($1), $1)", {blob}),
               cluster::PgError);
}

}  // namespace
}  // namespace specula::test
