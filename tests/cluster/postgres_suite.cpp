#include "cluster/postgres_suite.h"

namespace specula::test {

std::unique_ptr<TempPostgres> PostgresSuite::server_;
std::string PostgresSuite::skipReason_, PostgresSuite::startError_;

void PostgresSuite::SetUpTestSuite() {
  skipReason_ = TempPostgres::unavailableReason();
  startError_.clear();
  if (!skipReason_.empty()) return;
  try {
    TempPostgres::Options options;
    options.passwordUsers.emplace_back(kPasswordUser, kPassword);
    server_ = std::make_unique<TempPostgres>(options);
  } catch (const std::exception& e) {
    startError_ = e.what();
  }
}

void PostgresSuite::TearDownTestSuite() { server_.reset(); }

void PostgresSuite::SetUp() {
  if (!skipReason_.empty()) {
    if (TempPostgres::inCi()) FAIL() << "no PostgreSQL for the test, and CI is set: " << skipReason_;
    GTEST_SKIP() << skipReason_ << " (set CI=true to make this a failure)";
  }
  ASSERT_TRUE(startError_.empty()) << "the suite's PostgreSQL did not start: " << startError_;
}

cluster::PgConnection PostgresSuite::connect() { return cluster::PgConnection::open(server_->url(), 10); }

std::string PostgresSuite::freshDatabase() {
  static int counter = 0;
  const std::string name = "fresh_" + std::to_string(++counter);
  server_->createDatabase(name);
  return server_->url(name);
}

}  // namespace specula::test
