#pragma once
// A throwaway PostgreSQL server for tests: a fresh cluster in a temporary folder (initdb), started
// on a free loopback port with its unix socket in that folder, durability off (fsync,
// synchronous_commit and full_page_writes: a test's data need not survive a power cut), and a
// database named "specula". Gone, folder and all, when the object is.
//
// PostgreSQL refuses to run as root, so initdb and the server run as the `postgres` system user
// that Debian's package creates, which owns the folder; the test process itself must be root to
// switch to it. unavailableReason() says why that cannot happen here (not root, no PostgreSQL
// installed): a test then skips, unless CI is set (inCi()), where it fails.
#include <sys/types.h>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace specula::test {

class TempPostgres {
 public:
  struct Options {
    // Roles that must log in with their password over TCP (scram-sha-256); everyone else is trusted.
    std::vector<std::pair<std::string, std::string>> passwordUsers;
  };

  // "" when a server can be made here; otherwise what is missing.
  static std::string unavailableReason();
  // Whether CI is set (and not "0" or "false"): a missing PostgreSQL is then a failure.
  static bool inCi();

  // Makes and starts the server; throws std::runtime_error with the server log's tail if it does not come up.
  explicit TempPostgres(Options options = {});
  ~TempPostgres();
  TempPostgres(const TempPostgres&) = delete;
  TempPostgres& operator=(const TempPostgres&) = delete;

  // postgresql://postgres@127.0.0.1:PORT/DATABASE (no password: the postgres role is trusted).
  std::string url(const std::string& database = "specula") const;
  std::string url(const std::string& user, const std::string& password, const std::string& database) const;
  int port() const { return port_; }
  const std::filesystem::path& dir() const { return dir_; }

  void createDatabase(const std::string& name);
  void stop();     // fast shutdown (SIGINT): sessions are ended, the data is kept
  void kill9();    // SIGKILL to the server and every backend, as a crash of the machine would
  void restart();  // starts it again, on the same port and data (after stop() or kill9())
  bool running() const { return pid_ > 0; }
  std::string logTail(size_t lines = 40) const;

 private:
  void start();                                     // throws with the log's tail
  void superuserExec(const std::string& sql) const;  // as postgres, in database postgres

  std::filesystem::path dir_, data_, log_;
  std::filesystem::path bin_;
  uid_t uid_ = 0;
  gid_t gid_ = 0;
  int port_ = 0;
  pid_t pid_ = -1;  // the postmaster, leader of its own process group
};

}  // namespace specula::test
