// The server going away under an open connection: after a crash (kill -9 of the server and its
// backends) the next query throws a PgError that says the connection is lost, reconnecting
// fails the same way while the server is down, and once it is back reset() makes the connection
// work again. A clean stop and restart keeps the data.
#include <string>

#include "cluster/postgres_suite.h"

namespace specula::test {
namespace {

using cluster::PgConnection;
using cluster::PgError;

class ConnectionLossDbTest : public PostgresSuite {};

TEST_F(ConnectionLossDbTest, ACrashedServerIsAConnectionLostThenResetRecovers) {
  PgConnection c = connect();
  ASSERT_EQ(c.exec("SELECT 1").int64(0, 0), 1);
  server().kill9();
  try {
    c.exec("SELECT 1");
    FAIL() << "a query went through to a killed server";
  } catch (const PgError& e) {
    EXPECT_TRUE(e.connectionLost()) << e.what();
    EXPECT_FALSE(e.serializationFailure());
    const std::string where = "PostgreSQL at postgres@127.0.0.1:" + std::to_string(server().port()) + "/specula: ";
    EXPECT_EQ(std::string(e.what()).rfind(where, 0), 0u) << e.what();
  }
  EXPECT_FALSE(c.ok());
  // Down: reconnecting fails, and says so the same way.
  try {
    c.reset();
    FAIL() << "reconnected to a server that is down";
  } catch (const PgError& e) {
    EXPECT_TRUE(e.connectionLost()) << e.what();
    EXPECT_NE(std::string(e.what()).find("cannot reconnect"), std::string::npos) << e.what();
  }
  // So does a new connection.
  try {
    PgConnection::open(server().url(), 5);
    FAIL() << "connected to a server that is down";
  } catch (const PgError& e) {
    EXPECT_TRUE(e.connectionLost()) << e.what();
  }
  server().restart();
  c.reset();
  EXPECT_TRUE(c.ok());
  EXPECT_EQ(c.exec("SELECT 2").int64(0, 0), 2);
}

TEST_F(ConnectionLossDbTest, AnAdministratorsTerminationIsAConnectionLost) {
  PgConnection c = connect();
  PgConnection admin = connect();
  const int64_t pid = c.exec("SELECT pg_backend_pid()").int64(0, 0);
  ASSERT_TRUE(admin.exec("SELECT pg_terminate_backend($1::int)", {pid}).boolean(0, 0));
  try {
    // The backend may still be going when the query arrives: ask until the loss shows.
    for (int i = 0; i < 100; ++i) c.exec("SELECT pg_sleep(0.01)");
    FAIL() << "the terminated session kept answering";
  } catch (const PgError& e) {
    EXPECT_TRUE(e.connectionLost()) << e.what();
  }
  c.reset();
  EXPECT_EQ(c.exec("SELECT 3").int64(0, 0), 3);
}

TEST_F(ConnectionLossDbTest, AStopAndRestartKeepsTheData) {
  PgConnection c = connect();
  c.exec("CREATE TABLE kept (v text)");
  c.exec("INSERT INTO kept VALUES ($1)", {"still here"});
  server().stop();
  EXPECT_THROW(c.exec("SELECT 1"), PgError);
  server().restart();
  c.reset();
  EXPECT_EQ(c.exec("SELECT v FROM kept").text(0, 0), "still here");
}

}  // namespace
}  // namespace specula::test
