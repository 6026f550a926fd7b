// A database address's password never shows in what is printed: the address itself with the
// password masked, in each form libpq accepts, and libpq's own messages scrubbed of it; then the
// messages of real failed connections. None of these needs a PostgreSQL server.
#include <gtest/gtest.h>

#include <string>

#include "server/cluster/db/pg.h"
#include "server/cluster/db/url_redaction.h"

namespace specula::cluster {
namespace {

TEST(UrlRedactionTest, MasksThePasswordInEachForm) {
  EXPECT_EQ(redactUrl("postgresql://specula:s3cret@db.internal:5432/specula"),
            "postgresql://specula:***@db.internal:5432/specula");
  EXPECT_EQ(redactUrl("postgres://specula:s3cret@db/specula?sslmode=require"),
            "postgres://specula:***@db/specula?sslmode=require");
  // A password as a query parameter, beside others.
  EXPECT_EQ(redactUrl("postgresql://db/specula?user=specula&password=s3cret&sslmode=require"),
            "postgresql://db/specula?user=specula&password=***&sslmode=require");
  // Percent-encoded characters stay masked as a whole.
  EXPECT_EQ(redactUrl("postgresql://u:p%40ss%2Fw0rd@db/x"), "postgresql://u:***@db/x");
  // libpq's key=value form, bare and quoted (with an escaped quote inside).
  EXPECT_EQ(redactUrl("host=db user=specula password=s3cret dbname=x"), "host=db user=specula password=*** dbname=x");
  EXPECT_EQ(redactUrl("host=db password = 'it\\'s secret' dbname=x"), "host=db password = '***' dbname=x");
  // Nothing to mask: unchanged.
  EXPECT_EQ(redactUrl("postgresql://specula@db:5432/specula"), "postgresql://specula@db:5432/specula");
  EXPECT_EQ(redactUrl("postgresql://db/specula"), "postgresql://db/specula");
  EXPECT_EQ(redactUrl("host=db dbname=x"), "host=db dbname=x");
}

TEST(UrlRedactionTest, AMalformedAddressStillLosesItsPassword) {
  // A raw '/' in the password: libpq does not see credentials there, but the password is masked.
  EXPECT_EQ(redactUrl("postgresql://u:pa/ss@db/x"), "postgresql://u:***@db/x");
  EXPECT_EQ(redactUrl("postgresql://u:pa/ss@db/x?password=a/b"), "postgresql://u:***@db/x?password=***");
  // Such an address is refused before libpq reads it (it would take "pa" for a port and say so).
  EXPECT_NE(misreadPasswordProblem("postgresql://u:pa/ss@db/x"), "");
  EXPECT_EQ(misreadPasswordProblem("postgresql://u:pa%2Fss@db/x"), "");
  EXPECT_EQ(misreadPasswordProblem("postgresql://db/x?application_name=a@b"), "");
  EXPECT_EQ(misreadPasswordProblem("host=db password=a/b@c"), "");
}

TEST(UrlRedactionTest, SecretsInBothFormsAreScrubbedFromText) {
  const auto secrets = urlSecrets("postgresql://u:p%40ss@db/x");
  ASSERT_EQ(secrets.size(), 2u);  // as written and decoded
  EXPECT_EQ(scrubSecrets("saw p%40ss and p@ss twice: p@ss", secrets), "saw *** and *** twice: ***");
  EXPECT_TRUE(urlSecrets("postgresql://u@db/x").empty());
  EXPECT_EQ(urlSecrets("host=db password=abc"), std::vector<std::string>{"abc"});
  EXPECT_EQ(scrubSecrets("nothing here", {}), "nothing here");
}

// A real libpq failure: nothing listens on port 1 of the loopback.
TEST(UrlRedactionTest, AFailedConnectionsMessageHasNoPassword) {
  try {
    PgConnection::open("postgresql://specula:Hunter2-secret@127.0.0.1:1/specula", 5);
    FAIL() << "connected to port 1";
  } catch (const PgError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.find("Hunter2-secret"), std::string::npos) << message;
    EXPECT_NE(message.find("postgresql://specula:***@127.0.0.1:1/specula"), std::string::npos) << message;
    EXPECT_NE(message.find("Connection refused"), std::string::npos) << message;
    EXPECT_TRUE(e.connectionLost());
    EXPECT_EQ(e.sqlstate(), "");
  }
}

// libpq's parser quotes the piece of the address it cannot read; here that piece is the password.
TEST(UrlRedactionTest, LibpqsParseErrorsAreScrubbed) {
  for (const std::string& url : std::vector<std::string>{"postgresql://specula:Hunter2%zzsecret@127.0.0.1:1/specula",
                                                         "postgresql://127.0.0.1:1/specula?password=Hunter2%zzsecret",
                                                         "host=127.0.0.1 port=1 password='Hunter2secret",
                                                         "postgresql://specula:Hunter2/secret@127.0.0.1:1/specula"}) {
    try {
      PgConnection::open(url, 5);
      FAIL() << "connected with " << url;
    } catch (const PgError& e) {
      const std::string message = e.what();
      EXPECT_EQ(message.find("Hunter2"), std::string::npos) << message;
      EXPECT_EQ(message.find("secret"), std::string::npos) << message;
      EXPECT_NE(message.find("cannot connect to PostgreSQL"), std::string::npos) << message;
      EXPECT_FALSE(e.connectionLost()) << "a malformed address is not a server that is down: " << message;
    }
  }
}

}  // namespace
}  // namespace specula::cluster
