#include "server/cluster/db/pg.h"

#include <libpq-fe.h>

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <random>
#include <thread>

#include "server/cluster/db/url_redaction.h"

namespace specula::cluster {
namespace {

constexpr unsigned kByteaOid = 17;  // pg_type.oid of bytea

// libpq's messages end in a newline and continue on tab-indented lines: one line for logs.
std::string oneLine(const char* message) {
  std::string out;
  bool space = false;
  for (const char* p = message ? message : ""; *p; ++p) {
    if (*p == '\n' || *p == '\t' || *p == '\r' || *p == ' ') {
      space = true;
      continue;
    }
    if (space && !out.empty()) out += ' ';
    space = false;
    out += *p;
  }
  return out.empty() ? "no message from libpq" : out;
}

std::string describe(PGconn* conn) {
  const auto field = [](const char* s) { return std::string(s ? s : ""); };
  std::string host = field(PQhost(conn));
  if (host.empty()) host = "localhost";
  return field(PQuser(conn)) + "@" + host + ":" + field(PQport(conn)) + "/" + field(PQdb(conn));
}

// PostgreSQL's notices (e.g. "relation ... already exists, skipping") would go to stderr
// unasked; the server's log lines are its own.
void dropNotice(void*, const char*) {}

struct PgConnFree {
  void operator()(PGconn* c) const { PQfinish(c); }
};

[[noreturn]] void cellError(const char* what, int row, int col, const char* value) {
  throw PgError(std::string("column ") + std::to_string(col) + " of row " + std::to_string(row) + " is " +
                    (value ? std::string("not ") + what + ": \"" + value + "\"" : "NULL, not " + std::string(what)),
                "", false);
}

}  // namespace

// ---------------------------------------------------------------------------------------- PgError

PgError::PgError(const std::string& message, std::string sqlstate, bool connectionBad)
    : std::runtime_error(message),
      sqlstate_(std::move(sqlstate)),
      connectionLost_(connectionBad || connectionLostState(sqlstate_)) {}

bool PgError::serializationFailure() const { return serializationFailureState(sqlstate_); }

bool PgError::connectionLostState(const std::string& s) {
  return (s.size() == 5 && s.compare(0, 2, "08") == 0) || s == "57P01" || s == "57P02" || s == "57P03";
}

bool PgError::serializationFailureState(const std::string& s) { return s == "40001" || s == "40P01"; }

// ---------------------------------------------------------------------------------------- PgParam

PgParam::PgParam(std::string text) : value_(std::move(text)) {
  // Text parameters go to libpq as C strings: a NUL would cut the value short without a word.
  if (value_.find('\0') != std::string::npos)
    throw std::invalid_argument("a text query parameter cannot hold a NUL character (send bytes as bytea)");
}

PgParam::PgParam(double value) {
  if (std::isnan(value)) value_ = "NaN";
  else if (std::isinf(value)) value_ = value > 0 ? "Infinity" : "-Infinity";
  else {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, value);  // shortest round trip, locale-free
    value_.assign(buf, r.ptr);
  }
}

PgParam::PgParam(std::vector<unsigned char> bytes)
    : value_(bytes.begin(), bytes.end()), binary_(true) {}

PgParam PgParam::bytea(const void* data, size_t size) {
  const auto* p = static_cast<const unsigned char*>(data);
  return PgParam(std::vector<unsigned char>(p, p + size));
}

// --------------------------------------------------------------------------------------- PgResult

PgResult& PgResult::operator=(PgResult&& other) noexcept {
  if (this != &other) {
    PQclear(result_);
    result_ = std::exchange(other.result_, nullptr);
  }
  return *this;
}

PgResult::~PgResult() { PQclear(result_); }

int PgResult::rows() const { return result_ ? PQntuples(result_) : 0; }
int PgResult::cols() const { return result_ ? PQnfields(result_) : 0; }

int PgResult::column(const std::string& name) const {
  // PQfnumber folds unquoted names to lower case, as SQL does; quote the name here so it does not.
  const int c = result_ ? PQfnumber(result_, ("\"" + name + "\"").c_str()) : -1;
  if (c < 0) throw std::out_of_range("no column \"" + name + "\" in the result");
  return c;
}

int64_t PgResult::affectedRows() const {
  const char* n = result_ ? PQcmdTuples(result_) : "";
  return *n ? std::strtoll(n, nullptr, 10) : 0;
}

std::string PgResult::command() const {
  const char* tag = result_ ? PQcmdStatus(result_) : nullptr;
  return tag ? tag : "";
}

bool PgResult::isNull(int row, int col) const {
  if (row < 0 || row >= rows() || col < 0 || col >= cols())
    throw std::out_of_range("cell (" + std::to_string(row) + ", " + std::to_string(col) + ") outside a result of " +
                            std::to_string(rows()) + " x " + std::to_string(cols()));
  return PQgetisnull(result_, row, col) != 0;
}

const char* PgResult::cell(int row, int col) const {
  if (isNull(row, col)) return nullptr;
  return PQgetvalue(result_, row, col);
}

std::string PgResult::text(int row, int col) const {
  if (isNull(row, col)) return "";
  return std::string(PQgetvalue(result_, row, col), static_cast<size_t>(PQgetlength(result_, row, col)));
}

namespace {
// The whole text of a non-null cell read as a T by from_chars (for double it reads "NaN",
// "Infinity" and "-Infinity" too, case-insensitive, as strtod does); else a cellError.
template <class T>
T parseCell(const char* v, int length, const char* what, int row, int col) {
  if (!v) cellError(what, row, col, nullptr);
  const char* end = v + length;
  T out = 0;
  const auto r = std::from_chars(v, end, out);
  if (r.ec != std::errc() || r.ptr != end) cellError(what, row, col, v);
  return out;
}
}  // namespace

int64_t PgResult::int64(int row, int col) const {
  const char* v = cell(row, col);
  return parseCell<int64_t>(v, v ? PQgetlength(result_, row, col) : 0, "an integer", row, col);
}

double PgResult::float64(int row, int col) const {
  const char* v = cell(row, col);
  return parseCell<double>(v, v ? PQgetlength(result_, row, col) : 0, "a number", row, col);
}

bool PgResult::boolean(int row, int col) const {
  const char* v = cell(row, col);
  if (!v) cellError("a boolean", row, col, nullptr);
  const std::string s(v);
  if (s == "t") return true;
  if (s == "f") return false;
  cellError("a boolean", row, col, v);
}

std::vector<unsigned char> PgResult::bytes(int row, int col) const {
  const char* v = cell(row, col);
  if (!v) cellError("bytea", row, col, nullptr);
  // Either text form the server may use (hex, "\x0a1b...", the default; or the older escape form).
  size_t n = 0;
  std::unique_ptr<unsigned char, decltype(&PQfreemem)> decoded(
      PQunescapeBytea(reinterpret_cast<const unsigned char*>(v), &n), &PQfreemem);
  if (!decoded) throw std::bad_alloc();
  return std::vector<unsigned char>(decoded.get(), decoded.get() + n);
}

// ----------------------------------------------------------------------------------- PgConnection

PgConnection::PgConnection(PGconn* conn, std::vector<std::string> secrets)
    : conn_(conn), secrets_(std::move(secrets)), where_(describe(conn)) {}

PgConnection::PgConnection(PgConnection&& other) noexcept
    : conn_(std::exchange(other.conn_, nullptr)),
      secrets_(std::move(other.secrets_)),
      where_(std::move(other.where_)) {}

PgConnection& PgConnection::operator=(PgConnection&& other) noexcept {
  if (this != &other) {
    PQfinish(conn_);
    conn_ = std::exchange(other.conn_, nullptr);
    secrets_ = std::move(other.secrets_);
    where_ = std::move(other.where_);
  }
  return *this;
}

PgConnection::~PgConnection() { PQfinish(conn_); }

PgConnection PgConnection::open(const std::string& url, int connectTimeoutS) {
  std::vector<std::string> secrets = urlSecrets(url);
  // An address libpq cannot read is not a server that is down: connectionLost() is false.
  if (const std::string problem = misreadPasswordProblem(url); !problem.empty())
    throw PgError("cannot connect to PostgreSQL at " + redactUrl(url) + ": " + problem, "", false);
  char* parseError = nullptr;
  if (PQconninfoOption* options = PQconninfoParse(url.c_str(), &parseError)) {
    PQconninfoFree(options);
  } else {
    const std::string message = parseError ? oneLine(parseError) : "out of memory";
    PQfreemem(parseError);
    throw PgError("cannot connect to PostgreSQL at " + redactUrl(url) + ": the address is malformed: " +
                      scrubSecrets(message, secrets),
                  "", false);
  }
  const std::string timeout = std::to_string(connectTimeoutS);
  // Keywords are read in order and the last one given wins: the defaults come before the address
  // (which may override them), the connect timeout after it (the caller's says how long to wait).
  std::vector<const char*> keywords{"application_name", "keepalives", "keepalives_idle", "keepalives_interval",
                                    "keepalives_count", "dbname"};
  std::vector<const char*> values{"specula", "1", "30", "10", "3", url.c_str()};
  if (connectTimeoutS > 0) {
    keywords.push_back("connect_timeout");
    values.push_back(timeout.c_str());
  }
  keywords.push_back(nullptr);
  values.push_back(nullptr);
  std::unique_ptr<PGconn, PgConnFree> conn(PQconnectdbParams(keywords.data(), values.data(), /*expand_dbname=*/1));
  if (!conn) throw std::bad_alloc();
  if (PQstatus(conn.get()) != CONNECTION_OK) {
    throw PgError("cannot connect to PostgreSQL at " + redactUrl(url) + ": " +
                      scrubSecrets(oneLine(PQerrorMessage(conn.get())), secrets),
                  "", true);
  }
  PQsetNoticeProcessor(conn.get(), dropNotice, nullptr);
  return PgConnection(conn.release(), std::move(secrets));
}

PGconn* PgConnection::handle() const {
  if (!conn_) throw std::logic_error("PgConnection used after it was moved from");
  return conn_;
}

bool PgConnection::ok() const { return conn_ && PQstatus(conn_) == CONNECTION_OK; }

bool PgConnection::inTransaction() const {
  if (!conn_) return false;
  const PGTransactionStatusType s = PQtransactionStatus(conn_);
  return s == PQTRANS_INTRANS || s == PQTRANS_INERROR || s == PQTRANS_ACTIVE;
}

void PgConnection::reset() {
  PQreset(handle());
  if (PQstatus(conn_) != CONNECTION_OK) throwConnectionError("cannot reconnect");
  where_ = describe(conn_);
}

void PgConnection::throwConnectionError(const std::string& what) const {
  throw PgError("PostgreSQL at " + where_ + ": " + what + ": " + scrubSecrets(oneLine(PQerrorMessage(conn_)), secrets_),
                "", true);
}

void PgConnection::throwResultError(PGresult* result) const {
  std::unique_ptr<PGresult, decltype(&PQclear)> owned(result, &PQclear);
  const bool bad = PQstatus(conn_) != CONNECTION_OK;
  if (!result) throwConnectionError(bad ? "connection lost" : "query failed");
  const char* state = PQresultErrorField(result, PG_DIAG_SQLSTATE);
  const char* primary = PQresultErrorField(result, PG_DIAG_MESSAGE_PRIMARY);
  const char* detail = PQresultErrorField(result, PG_DIAG_MESSAGE_DETAIL);
  std::string message = "PostgreSQL at " + where_ + ": ";
  if (primary) {
    message += primary;
    if (detail) message += std::string(" (") + detail + ")";
  } else {
    // No error fields: libpq's own message (the connection broke during the query, for one).
    const char* own = PQresultErrorMessage(result);
    message += oneLine(own && *own ? own : PQerrorMessage(conn_));
  }
  if (state) message += std::string(" [SQLSTATE ") + state + "]";
  throw PgError(scrubSecrets(message, secrets_), state ? state : "", bad);
}

PGresult* PgConnection::check(PGresult* result) const {
  const ExecStatusType s = result ? PQresultStatus(result) : PGRES_FATAL_ERROR;
  if (s == PGRES_COMMAND_OK || s == PGRES_TUPLES_OK || s == PGRES_EMPTY_QUERY) return result;
  throwResultError(result);
}

PgResult PgConnection::exec(const std::string& sql, const std::vector<PgParam>& params) {
  PGconn* conn = handle();
  const size_t n = params.size();
  std::vector<unsigned> types(n, 0);  // 0: the server infers the type from the SQL
  std::vector<const char*> values(n);
  std::vector<int> lengths(n), formats(n);
  for (size_t i = 0; i < n; ++i) {
    const PgParam& p = params[i];
    values[i] = p.isNull() ? nullptr : p.value().c_str();
    lengths[i] = static_cast<int>(p.value().size());
    formats[i] = p.isBinary() ? 1 : 0;
    if (p.isBinary()) types[i] = kByteaOid;
  }
  PGresult* result = PQexecParams(conn, sql.c_str(), static_cast<int>(n), types.data(), values.data(),
                                  lengths.data(), formats.data(), /*resultFormat=text*/ 0);
  return PgResult(check(result));
}

void PgConnection::execScript(const std::string& sql) {
  // PQexec runs every statement of the string and returns the last result; it stops at the first error.
  PGresult* result = check(PQexec(handle(), sql.c_str()));
  PQclear(result);
}

// ------------------------------------------------------------------------------------ transaction

namespace detail {
namespace {

const char* beginStatement(Isolation isolation) {
  switch (isolation) {
    case Isolation::RepeatableRead: return "BEGIN ISOLATION LEVEL REPEATABLE READ";
    case Isolation::Serializable: return "BEGIN ISOLATION LEVEL SERIALIZABLE";
    case Isolation::ReadCommitted: break;
  }
  return "BEGIN ISOLATION LEVEL READ COMMITTED";
}

// A failed transaction must end before the connection can be used again; when even that fails,
// the connection is broken and the caller learns so from the error being rethrown.
void rollbackQuietly(PgConnection& conn) {
  if (!conn.ok() || !conn.inTransaction()) return;
  try {
    conn.exec("ROLLBACK");
  } catch (const PgError&) {
  }
}

// Transactions that collided would collide again if retried in step: wait 5-20 ms times the
// attempt number, at random.
void pauseBeforeRetry(int attempt) {
  thread_local std::minstd_rand random(static_cast<unsigned>(
      std::hash<std::thread::id>()(std::this_thread::get_id()) ^
      static_cast<size_t>(std::chrono::steady_clock::now().time_since_epoch().count())));
  std::uniform_int_distribution<int> ms(5 * attempt, 20 * attempt);
  std::this_thread::sleep_for(std::chrono::milliseconds(ms(random)));
}

}  // namespace

void runTransaction(PgConnection& conn, const std::function<void(PgConnection&)>& body,
                    const TransactionOptions& options) {
  if (conn.inTransaction()) throw std::logic_error("transaction() on a connection already in a transaction");
  const int attempts = options.attempts > 0 ? options.attempts : 1;
  for (int attempt = 1;; ++attempt) {
    conn.exec(beginStatement(options.isolation));
    try {
      body(conn);
      // COMMIT of a transaction in which a statement failed (an error fn caught and kept to
      // itself) is answered with ROLLBACK, not an error: that is a failure all the same.
      if (conn.exec("COMMIT").command() == "ROLLBACK")
        throw PgError("PostgreSQL at " + conn.where() +
                          ": the transaction was rolled back at COMMIT, as a statement in it had failed",
                      "25P02", false);
      return;
    } catch (const PgError& e) {
      rollbackQuietly(conn);
      if (!e.serializationFailure() || attempt >= attempts) throw;
    } catch (...) {
      rollbackQuietly(conn);
      throw;
    }
    pauseBeforeRetry(attempt);
  }
}

}  // namespace detail
}  // namespace specula::cluster
