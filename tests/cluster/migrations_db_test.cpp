// migrate() on real databases: an empty one is brought to the latest version with each migration
// recorded once; a second run changes nothing; a missing migration in the middle is applied; a
// failing migration leaves nothing behind; eight replicas at once apply each migration exactly
// once; a database migrated by a newer release is refused. Each test has a database of its own.
#include <atomic>
#include <string>
#include <thread>
#include <vector>

#include "cluster/postgres_suite.h"
#include "server/cluster/db/migrations.h"

namespace specula::test {
namespace {

using cluster::Migration;
using cluster::migrate;
using cluster::PgConnection;

class MigrationsDbTest : public PostgresSuite {
 protected:
  // Each migration also leaves a row in applied_log, so that a migration run twice shows.
  static std::vector<Migration> threeMigrations() {
    return {
        {1, "log and widgets",
         "CREATE TABLE applied_log (version int NOT NULL, at timestamptz NOT NULL DEFAULT clock_timestamp());"
         "CREATE TABLE widgets (id bigint PRIMARY KEY);"
         "INSERT INTO applied_log (version) VALUES (1);"},
        {2, "widget names", "ALTER TABLE widgets ADD COLUMN name text; INSERT INTO applied_log (version) VALUES (2);"},
        {3, "widget index", "CREATE INDEX widgets_name ON widgets (name); INSERT INTO applied_log (version) VALUES (3);"},
    };
  }
  static int64_t scalar(PgConnection& c, const std::string& sql) { return c.exec(sql).int64(0, 0); }
  static bool tableExists(PgConnection& c, const std::string& name) {
    return c.exec("SELECT to_regclass($1) IS NOT NULL", {name}).boolean(0, 0);
  }
};

TEST_F(MigrationsDbTest, AnEmptyDatabaseGetsEveryMigrationOnce) {
  PgConnection c = PgConnection::open(freshDatabase(), 10);
  EXPECT_EQ(migrate(c, threeMigrations()), 3);
  const auto rows = c.exec("SELECT version, name, applied_at IS NOT NULL FROM specula_schema_migrations ORDER BY version");
  ASSERT_EQ(rows.rows(), 3);
  for (int r = 0; r < 3; ++r) {
    EXPECT_EQ(rows.int64(r, 0), r + 1);
    EXPECT_EQ(rows.text(r, 1), threeMigrations()[r].name);
    EXPECT_TRUE(rows.boolean(r, 2));
  }
  EXPECT_EQ(scalar(c, "SELECT count(*) FROM applied_log"), 3);
  // Again: nothing to do, the same version.
  EXPECT_EQ(migrate(c, threeMigrations()), 3);
  EXPECT_EQ(scalar(c, "SELECT count(*) FROM applied_log"), 3);
  EXPECT_EQ(scalar(c, "SELECT count(*) FROM specula_schema_migrations"), 3);
  EXPECT_FALSE(c.inTransaction());
}

TEST_F(MigrationsDbTest, AnEmptyListOnAnEmptyDatabaseIsVersionZero) {
  PgConnection c = PgConnection::open(freshDatabase(), 10);
  EXPECT_EQ(migrate(c, {}), 0);
  EXPECT_TRUE(tableExists(c, "specula_schema_migrations"));
}

TEST_F(MigrationsDbTest, ANewReleaseAppliesOnlyWhatIsNew) {
  PgConnection c = PgConnection::open(freshDatabase(), 10);
  auto migrations = threeMigrations();
  const Migration third = migrations.back();
  migrations.pop_back();
  EXPECT_EQ(migrate(c, migrations), 2);
  EXPECT_FALSE(c.exec("SELECT 1 FROM pg_indexes WHERE indexname = 'widgets_name'").rows());
  migrations.push_back(third);
  EXPECT_EQ(migrate(c, migrations), 3);
  EXPECT_EQ(c.exec("SELECT 1 FROM pg_indexes WHERE indexname = 'widgets_name'").rows(), 1);
  EXPECT_EQ(scalar(c, "SELECT count(*) FROM applied_log"), 3);
  EXPECT_EQ(scalar(c, "SELECT max(version) FROM applied_log"), 3);
}

TEST_F(MigrationsDbTest, AFailingMigrationLeavesNothingBehind) {
  PgConnection c = PgConnection::open(freshDatabase(), 10);
  auto migrations = threeMigrations();
  migrations.push_back({4, "broken", "ALTER TABLE no_such_table ADD COLUMN x int"});
  try {
    migrate(c, migrations);
    FAIL() << "a broken migration went through";
  } catch (const cluster::PgError& e) {
    EXPECT_EQ(e.sqlstate(), "42P01");
    EXPECT_NE(std::string(e.what()).find("migration 4 (broken) failed"), std::string::npos) << e.what();
  }
  // 1-3 went back with it: one transaction.
  EXPECT_FALSE(tableExists(c, "widgets"));
  EXPECT_FALSE(tableExists(c, "specula_schema_migrations"));
  EXPECT_FALSE(c.inTransaction());
}

TEST_F(MigrationsDbTest, EightReplicasAtOnceApplyEachMigrationOnce) {
  const std::string url = freshDatabase();
  auto migrations = threeMigrations();
  // A slow first migration, so that the others arrive while it holds the lock.
  migrations[0].sql =
      "CREATE TABLE applied_log (version int NOT NULL, at timestamptz NOT NULL DEFAULT clock_timestamp());"
      "CREATE TABLE widgets (id bigint PRIMARY KEY);"
      "SELECT pg_sleep(0.3);"
      "INSERT INTO applied_log (version) VALUES (1);";
  constexpr int kReplicas = 8;
  std::vector<PgConnection> connections;
  for (int i = 0; i < kReplicas; ++i) connections.push_back(PgConnection::open(url, 10));
  std::atomic<int> ready{0};
  std::vector<int> versions(kReplicas, -1);
  std::vector<std::string> errors(kReplicas);
  std::vector<std::thread> threads;
  for (int i = 0; i < kReplicas; ++i) {
    threads.emplace_back([&, i] {
      ++ready;
      while (ready.load() < kReplicas) std::this_thread::yield();  // all start together
      try {
        versions[i] = migrate(connections[i], migrations);
      } catch (const std::exception& e) {
        errors[i] = e.what();
      }
    });
  }
  for (auto& t : threads) t.join();
  for (int i = 0; i < kReplicas; ++i) {
    EXPECT_EQ(errors[i], "") << "replica " << i;
    EXPECT_EQ(versions[i], 3) << "replica " << i;
  }
  PgConnection c = PgConnection::open(url, 10);
  EXPECT_EQ(scalar(c, "SELECT count(*) FROM specula_schema_migrations"), 3);
  const auto log = c.exec("SELECT version, count(*) FROM applied_log GROUP BY version ORDER BY version");
  ASSERT_EQ(log.rows(), 3);
  for (int r = 0; r < 3; ++r) {
    EXPECT_EQ(log.int64(r, 0), r + 1);
    EXPECT_EQ(log.int64(r, 1), 1) << "migration " << r + 1 << " ran more than once";
  }
}

TEST_F(MigrationsDbTest, ADatabaseFromANewerReleaseIsRefused) {
  PgConnection c = PgConnection::open(freshDatabase(), 10);
  auto migrations = threeMigrations();
  migrations.resize(1);
  ASSERT_EQ(migrate(c, migrations), 1);
  // A newer release went further (version 99) ...
  c.exec("INSERT INTO specula_schema_migrations (version, name) VALUES (99, 'from the future')");
  // ... so this one, which knows up to 2, must not touch the database.
  migrations = threeMigrations();
  migrations.resize(2);
  try {
    migrate(c, migrations);
    FAIL() << "a newer schema was accepted";
  } catch (const cluster::SchemaTooNew& e) {
    EXPECT_STREQ(e.what(), "database schema version 99 is newer than this replica's 2: upgrade the replica");
    EXPECT_EQ(e.databaseVersion(), 99);
    EXPECT_EQ(e.knownVersion(), 2);
  }
  EXPECT_EQ(scalar(c, "SELECT count(*) FROM applied_log"), 1);  // migration 2 was not applied
  EXPECT_EQ(scalar(c, "SELECT count(*) FROM information_schema.columns"
                      " WHERE table_name = 'widgets' AND column_name = 'name'"),
            0);
  EXPECT_FALSE(c.inTransaction());
}

}  // namespace
}  // namespace specula::test
