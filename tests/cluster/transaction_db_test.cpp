// transaction(): commit on success with fn's result, roll back on any exception (rethrown as it
// was), run fn again after a serialization failure or deadlock (a real one, made by a second
// connection, and forced ones), give up after the allowed attempts, and never hide a failed
// statement behind a COMMIT.
#include <stdexcept>
#include <string>

#include "cluster/postgres_suite.h"

namespace specula::test {
namespace {

using cluster::Isolation;
using cluster::PgConnection;
using cluster::PgError;
using cluster::transaction;

class TransactionDbTest : public PostgresSuite {
 protected:
  // A table of its own per test: name(n) rows of (id int primary key, v int).
  static std::string table(PgConnection& c, const std::string& name) {
    c.exec("CREATE TABLE " + name + " (id int PRIMARY KEY, v int NOT NULL)");
    return name;
  }
  static int64_t count(PgConnection& c, const std::string& t) { return c.exec("SELECT count(*) FROM " + t).int64(0, 0); }
};

TEST_F(TransactionDbTest, CommitsAndReturnsFnsResult) {
  PgConnection c = connect();
  const std::string t = table(c, "tx_commit");
  const int64_t v = transaction(c, [&](PgConnection& tx) {
    EXPECT_TRUE(tx.inTransaction());
    tx.exec("INSERT INTO " + t + " VALUES (1, 41)");
    return tx.exec("UPDATE " + t + " SET v = v + 1 RETURNING v").int64(0, 0);
  });
  EXPECT_EQ(v, 42);
  EXPECT_FALSE(c.inTransaction());
  PgConnection other = connect();
  EXPECT_EQ(count(other, t), 1);  // committed: another session sees it
}

TEST_F(TransactionDbTest, AnExceptionRollsBackAndIsRethrown) {
  PgConnection c = connect();
  const std::string t = table(c, "tx_rollback");
  int calls = 0;
  try {
    transaction(c, [&](PgConnection& tx) {
      ++calls;
      tx.exec("INSERT INTO " + t + " VALUES (1, 1)");
      throw std::runtime_error("boom");
    });
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "boom");
  }
  EXPECT_EQ(calls, 1);
  EXPECT_FALSE(c.inTransaction());
  EXPECT_EQ(count(c, t), 0);
  // A query error is rolled back and rethrown too, without a second run.
  calls = 0;
  c.exec("INSERT INTO " + t + " VALUES (1, 1)");
  try {
    transaction(c, [&](PgConnection& tx) {
      ++calls;
      tx.exec("INSERT INTO " + t + " VALUES (2, 2)");
      tx.exec("INSERT INTO " + t + " VALUES (1, 1)");
    });
    FAIL() << "no exception";
  } catch (const PgError& e) {
    EXPECT_EQ(e.sqlstate(), "23505");
  }
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(count(c, t), 1);
}

TEST_F(TransactionDbTest, ARealSerializationFailureIsRetried) {
  PgConnection c = connect();
  PgConnection other = connect();
  const std::string t = table(c, "tx_conflict");
  c.exec("INSERT INTO " + t + " VALUES (1, 0)");
  int calls = 0;
  transaction(
      c,
      [&](PgConnection& tx) {
        ++calls;
        tx.exec("SELECT v FROM " + t + " WHERE id = 1");  // the snapshot is taken here
        // On the first run only, another session changes the row in between: updating it then is
        // "could not serialize access due to concurrent update" under REPEATABLE READ.
        if (calls == 1) other.exec("UPDATE " + t + " SET v = v + 100 WHERE id = 1");
        tx.exec("UPDATE " + t + " SET v = v + 1 WHERE id = 1");
      },
      {Isolation::RepeatableRead, 5});
  EXPECT_EQ(calls, 2);
  EXPECT_EQ(c.exec("SELECT v FROM " + t + " WHERE id = 1").int64(0, 0), 101);  // both updates, once each
}

TEST_F(TransactionDbTest, DeadlocksAreRetriedAndTheLastFailureRethrown) {
  PgConnection c = connect();
  const std::string t = table(c, "tx_retry");
  const auto raise = [](PgConnection& tx, const char* state) {
    tx.exec(std::string("DO $$ BEGIN RAISE EXCEPTION 'forced' USING ERRCODE = '") + state + "'; END $$");
  };
  int calls = 0;
  transaction(c, [&](PgConnection& tx) {
    tx.exec("INSERT INTO " + t + " VALUES ($1::int, 0)", {++calls});
    if (calls == 1) raise(tx, "40P01");
  });
  EXPECT_EQ(calls, 2);
  EXPECT_EQ(c.exec("SELECT id FROM " + t).int64(0, 0), 2);  // the first run's insert was rolled back

  calls = 0;
  try {
    transaction(
        c,
        [&](PgConnection& tx) {
          ++calls;
          raise(tx, "40001");
        },
        {Isolation::Serializable, 3});
    FAIL() << "no exception";
  } catch (const PgError& e) {
    EXPECT_TRUE(e.serializationFailure());
    EXPECT_EQ(e.sqlstate(), "40001");
  }
  EXPECT_EQ(calls, 3);
  EXPECT_FALSE(c.inTransaction());
}

TEST_F(TransactionDbTest, AFailedStatementCaughtInsideStillFailsTheCommit) {
  PgConnection c = connect();
  const std::string t = table(c, "tx_swallowed");
  try {
    transaction(c, [&](PgConnection& tx) {
      tx.exec("INSERT INTO " + t + " VALUES (1, 1)");
      try {
        tx.exec("SELEC 1");
      } catch (const PgError&) {
        // kept to itself: the transaction is failed all the same
      }
    });
    FAIL() << "the COMMIT's ROLLBACK went unnoticed";
  } catch (const PgError& e) {
    EXPECT_EQ(e.sqlstate(), "25P02");
    EXPECT_NE(std::string(e.what()).find("rolled back at COMMIT"), std::string::npos) << e.what();
  }
  EXPECT_EQ(count(c, t), 0);
}

TEST_F(TransactionDbTest, TransactionsDoNotNest) {
  PgConnection c = connect();
  EXPECT_THROW(transaction(c, [](PgConnection& tx) { transaction(tx, [](PgConnection&) {}); }), std::logic_error);
  EXPECT_FALSE(c.inTransaction());
}

}  // namespace
}  // namespace specula::test
