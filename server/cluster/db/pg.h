#pragma once
// A small C++ face on libpq, PostgreSQL's client library: one connection (PgConnection), one
// result (PgResult), query parameters (PgParam), the error every failure throws (PgError) and a
// transaction helper that retries serialization failures and deadlocks. One connection is used by
// one thread at a time; threads that talk to the database at once each open their own.
//
// Queries go out with PQexecParams: parameters travel apart from the SQL text ($1, $2, ...), so no
// value is ever quoted into a statement. Values come back as text, as psql shows them; bytea comes
// back in PostgreSQL's text form and bytes() decodes it. A parameter is sent as text with no type,
// so the server takes the type the SQL gives it (`$1::bigint` where the context does not say),
// except bytea, which is sent as raw bytes typed bytea.
//
// No message this file produces carries the password of the address it was given
// (server/cluster/db/url_redaction.h).
#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

struct pg_conn;
struct pg_result;

namespace specula::cluster {

// A failed query or connection. sqlstate() is the server's five-character error code (empty when
// the server sent none: the connection failed or broke before it could answer).
class PgError : public std::runtime_error {
 public:
  PgError(const std::string& message, std::string sqlstate, bool connectionBad);
  const std::string& sqlstate() const { return sqlstate_; }
  // The connection is unusable, or the server is going away or not ready: retry later on a new
  // or reset connection. True when libpq reports the connection bad (a failed connect included:
  // libpq does not tell a wrong password from a server that is down), for SQLSTATE class 08
  // (connection exception) and for 57P01-57P03 (admin or crash shutdown, cannot connect now).
  bool connectionLost() const { return connectionLost_; }
  // 40001 (serialization failure) or 40P01 (deadlock): the same transaction may succeed if run again.
  bool serializationFailure() const;

  // The classification above for a SQLSTATE alone.
  static bool connectionLostState(const std::string& sqlstate);
  static bool serializationFailureState(const std::string& sqlstate);

 private:
  std::string sqlstate_;
  bool connectionLost_;
};

// One query parameter: NULL, a text value (strings, integers, doubles, booleans, in the forms
// PostgreSQL reads) or bytes for a bytea, sent in binary. Built implicitly, so that a call reads
// conn.exec("... WHERE id = $1 AND name = $2", {id, name}).
class PgParam {
 public:
  PgParam(std::nullptr_t) : null_(true) {}  // NOLINT: implicit by design
  PgParam(std::string text);                // throws std::invalid_argument on a NUL character
  PgParam(std::string_view text) : PgParam(std::string(text)) {}
  PgParam(const char* text) : PgParam(std::string(text)) {}
  template <class T, std::enable_if_t<std::is_integral_v<T> && !std::is_same_v<T, bool> &&
                                          !std::is_same_v<T, char>, int> = 0>
  PgParam(T value) : value_(std::to_string(value)) {}
  PgParam(bool value) : value_(value ? "true" : "false") {}
  PgParam(double value);  // shortest text that reads back as the same double; NaN, Infinity, -Infinity
  PgParam(std::vector<unsigned char> bytes);  // a bytea
  template <class T>
  PgParam(const std::optional<T>& value) : PgParam(value ? PgParam(*value) : PgParam(nullptr)) {}

  static PgParam bytea(const void* data, size_t size);

  bool isNull() const { return null_; }
  bool isBinary() const { return binary_; }
  const std::string& value() const { return value_; }  // the text, or the bytes of a bytea

 private:
  std::string value_;
  bool null_ = false, binary_ = false;
};

// The rows of one query. Cells are addressed (row, column) from 0; out of range is
// std::out_of_range. The typed readers throw PgError for a NULL or a value not of their type.
class PgResult {
 public:
  explicit PgResult(pg_result* result) : result_(result) {}
  PgResult(PgResult&& other) noexcept : result_(std::exchange(other.result_, nullptr)) {}
  PgResult& operator=(PgResult&& other) noexcept;
  PgResult(const PgResult&) = delete;
  PgResult& operator=(const PgResult&) = delete;
  ~PgResult();

  int rows() const;
  int cols() const;
  int column(const std::string& name) const;  // the index of a column by name; std::out_of_range if absent
  int64_t affectedRows() const;                // rows touched or returned (INSERT, UPDATE, DELETE, SELECT ...)
  std::string command() const;                 // the server's command tag: "INSERT 0 1", "COMMIT", ...
  bool isNull(int row, int col) const;
  std::string text(int row, int col) const;  // "" for NULL
  int64_t int64(int row, int col) const;
  double float64(int row, int col) const;
  bool boolean(int row, int col) const;
  std::vector<unsigned char> bytes(int row, int col) const;  // a bytea, decoded from its text form

 private:
  const char* cell(int row, int col) const;  // the value, checked in range and not NULL
  pg_result* result_ = nullptr;
};

class PgConnection {
 public:
  // Connects to `url` (postgresql://user:password@host:port/db?..., or libpq's key=value form),
  // waiting at most connectTimeoutS seconds (0: as the address says, else without limit). TCP
  // keepalives are on (a peer that vanished is noticed in about a minute) and application_name is
  // "specula", unless the address says otherwise. Throws PgError when it cannot connect:
  // connectionLost() true, except for an address that cannot be read (retrying would not help).
  static PgConnection open(const std::string& url, int connectTimeoutS);

  PgConnection(PgConnection&& other) noexcept;
  PgConnection& operator=(PgConnection&& other) noexcept;
  PgConnection(const PgConnection&) = delete;
  PgConnection& operator=(const PgConnection&) = delete;
  ~PgConnection();

  // One statement, with parameters $1... Throws PgError with the server's message and SQLSTATE.
  PgResult exec(const std::string& sql, const std::vector<PgParam>& params = {});
  // Several statements separated by semicolons, without parameters (a migration's script).
  void execScript(const std::string& sql);

  bool ok() const;             // connected, as far as libpq knows (a dead server shows on the next query)
  bool inTransaction() const;  // inside BEGIN ... COMMIT (or a failed transaction not yet rolled back)
  // Closes and connects again with the same settings; throws PgError if the server is not back.
  void reset();
  // user@host:port/database, for messages (never the password).
  const std::string& where() const { return where_; }

 private:
  PgConnection(pg_conn* conn, std::vector<std::string> secrets);
  pg_conn* handle() const;  // the connection; std::logic_error on a moved-from one
  [[noreturn]] void throwConnectionError(const std::string& what) const;
  [[noreturn]] void throwResultError(pg_result* result) const;  // frees `result`
  pg_result* check(pg_result* result) const;                    // throws unless a success

  pg_conn* conn_ = nullptr;
  std::vector<std::string> secrets_;  // the password's forms, scrubbed from libpq's messages
  std::string where_;
};

enum class Isolation { ReadCommitted, RepeatableRead, Serializable };

struct TransactionOptions {
  Isolation isolation = Isolation::ReadCommitted;
  int attempts = 5;  // runs of fn at most, when each ends in a serialization failure or deadlock
};

namespace detail {
void runTransaction(PgConnection& conn, const std::function<void(PgConnection&)>& body,
                    const TransactionOptions& options);
}

// fn(conn) between BEGIN and COMMIT; its result is returned. Any exception from fn or from COMMIT
// rolls back and is rethrown, except a serialization failure or deadlock (PgError::
// serializationFailure), after which the whole of fn runs again in a new transaction, after a
// short random pause, up to options.attempts runs; the last failure is rethrown. So fn must have no
// effects outside the database that a second run would repeat. Not nestable: a connection already
// in a transaction is a std::logic_error.
template <class Fn>
auto transaction(PgConnection& conn, Fn&& fn, const TransactionOptions& options = {})
    -> std::invoke_result_t<Fn&, PgConnection&> {
  using Result = std::invoke_result_t<Fn&, PgConnection&>;
  if constexpr (std::is_void_v<Result>) {
    detail::runTransaction(conn, [&](PgConnection& c) { fn(c); }, options);
  } else {
    std::optional<Result> result;
    detail::runTransaction(conn, [&](PgConnection& c) { result.emplace(fn(c)); }, options);
    return std::move(*result);
  }
}

}  // namespace specula::cluster
