#pragma once
// The fixture of every test suite here that needs a PostgreSQL server: one TempPostgres
// (tests/support/temp_postgres.h) for the whole suite, made before its first test and gone after
// its last, so a suite pays for initdb once. Where no server can be made (not root, no PostgreSQL)
// each test skips with the reason, or fails when CI is set; a server that cannot start fails.
//
// These suites are named *DbTest: tests/CMakeLists.txt runs them all in one process (one ctest),
// as one test per process would start a server per test.
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "server/cluster/db/pg.h"
#include "support/temp_postgres.h"

namespace specula::test {

// A role the suite's server only lets in with this password over TCP.
inline constexpr const char* kPasswordUser = "specula_pw_user";
inline constexpr const char* kPassword = "c0rrect-Horse";

class PostgresSuite : public ::testing::Test {
 public:
  static void SetUpTestSuite();
  static void TearDownTestSuite();

 protected:
  void SetUp() override;

  static TempPostgres& server() { return *server_; }
  // A new connection to the suite's database "specula".
  static cluster::PgConnection connect();
  // A new, empty database of its own (each call another); its URL.
  static std::string freshDatabase();

 private:
  static std::unique_ptr<TempPostgres> server_;
  static std::string skipReason_, startError_;
};

}  // namespace specula::test
