// What a failure looks like to the caller: PgError with the server's message and SQLSTATE, the
// connection still usable after a bad query, and a password refused without being repeated.
#include <string>

#include "cluster/postgres_suite.h"

namespace specula::test {
namespace {

using cluster::PgConnection;
using cluster::PgError;

class ErrorsDbTest : public PostgresSuite {};

// The error `sql` gives, which must be a PgError.
PgError errorOf(PgConnection& c, const std::string& sql, const std::vector<cluster::PgParam>& params = {}) {
  try {
    c.exec(sql, params);
  } catch (const PgError& e) {
    return e;
  }
  ADD_FAILURE() << "no error from " << sql;
  return PgError("none", "", false);
}

TEST_F(ErrorsDbTest, ASyntaxErrorCarriesItsStateAndMessage) {
  PgConnection c = connect();
  const PgError e = errorOf(c, "SELEC 1");
  EXPECT_EQ(e.sqlstate(), "42601");
  EXPECT_NE(std::string(e.what()).find("syntax error at or near \"SELEC\""), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("[SQLSTATE 42601]"), std::string::npos) << e.what();
  EXPECT_FALSE(e.connectionLost());
  EXPECT_FALSE(e.serializationFailure());
  EXPECT_TRUE(c.ok());
  EXPECT_EQ(c.exec("SELECT 1").int64(0, 0), 1);  // the connection goes on
}

TEST_F(ErrorsDbTest, AMissingTable) {
  PgConnection c = connect();
  const PgError e = errorOf(c, "SELECT * FROM no_such_table WHERE id = $1", {1});
  EXPECT_EQ(e.sqlstate(), "42P01");
  EXPECT_NE(std::string(e.what()).find("relation \"no_such_table\" does not exist"), std::string::npos) << e.what();
  EXPECT_FALSE(e.connectionLost());
}

TEST_F(ErrorsDbTest, AUniqueViolationWithItsDetail) {
  PgConnection c = connect();
  c.exec("CREATE TABLE unique_case (k int PRIMARY KEY)");
  c.exec("INSERT INTO unique_case VALUES ($1)", {1});
  const PgError e = errorOf(c, "INSERT INTO unique_case VALUES ($1)", {1});
  EXPECT_EQ(e.sqlstate(), "23505");
  EXPECT_NE(std::string(e.what()).find("duplicate key value violates unique constraint \"unique_case_pkey\""),
            std::string::npos)
      << e.what();
  EXPECT_NE(std::string(e.what()).find("Key (k)=(1) already exists."), std::string::npos) << e.what();
}

TEST_F(ErrorsDbTest, OneStatementPerExecSeveralPerScript) {
  PgConnection c = connect();
  EXPECT_THROW(c.exec("SELECT 1; SELECT 2"), PgError);  // PQexecParams takes one statement
  c.execScript("CREATE TABLE script_case (v int); INSERT INTO script_case VALUES (1), (2);");
  EXPECT_EQ(c.exec("SELECT count(*) FROM script_case").int64(0, 0), 2);
  EXPECT_EQ(c.exec("SELECT 1 AS one WHERE false").rows(), 0);
  EXPECT_THROW(c.exec("SELECT 1 AS one").column("two"), std::out_of_range);
}

TEST_F(ErrorsDbTest, AWrongPasswordIsRefusedWithoutBeingRepeated) {
  // The role works with its password (so the refusal below is the password's doing) ...
  PgConnection good = PgConnection::open(server().url(kPasswordUser, kPassword, "specula"), 10);
  EXPECT_EQ(good.exec("SELECT current_user").text(0, 0), kPasswordUser);
  EXPECT_EQ(good.where(), std::string(kPasswordUser) + "@127.0.0.1:" + std::to_string(server().port()) + "/specula");
  EXPECT_EQ(good.exec("SELECT current_setting('application_name')").text(0, 0), "specula");
  // ... and not without it.
  const std::string wrong = "Wr0ng-pa55word";
  try {
    PgConnection::open(server().url(kPasswordUser, wrong, "specula"), 10);
    FAIL() << "connected with a wrong password";
  } catch (const PgError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.find(wrong), std::string::npos) << message;
    EXPECT_EQ(message.find(kPassword), std::string::npos) << message;
    EXPECT_NE(message.find("password authentication failed for user \"" + std::string(kPasswordUser) + "\""),
              std::string::npos)
        << message;
    EXPECT_NE(message.find(std::string(kPasswordUser) + ":***@"), std::string::npos) << message;
  }
}

TEST_F(ErrorsDbTest, TheAddressMayOverrideTheApplicationName) {
  PgConnection c = PgConnection::open(server().url() + "?application_name=replica-7", 10);
  EXPECT_EQ(c.exec("SELECT current_setting('application_name')").text(0, 0), "replica-7");
}

}  // namespace
}  // namespace specula::test
