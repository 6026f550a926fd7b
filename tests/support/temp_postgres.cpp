#include "support/temp_postgres.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <grp.h>
#include <libpq-fe.h>
#include <netinet/in.h>
#include <pwd.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace specula::test {
namespace fs = std::filesystem;
namespace {

using Clock = std::chrono::steady_clock;

constexpr const char* kFallbackBinDir = "/usr/lib/postgresql/15/bin";

bool executable(const fs::path& p) { return ::access(p.c_str(), X_OK) == 0; }

std::string runForOutput(const std::string& command) {
  std::string out;
  if (FILE* p = ::popen(command.c_str(), "r")) {
    char buf[512];
    for (size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
    ::pclose(p);
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  return out;
}

// The server's binaries: where pg_config says, else Debian 12's PostgreSQL 15. Empty if neither has them.
fs::path serverBinDir() {
  std::vector<fs::path> candidates;
  const std::string configured = runForOutput("pg_config --bindir 2>/dev/null");
  if (!configured.empty()) candidates.emplace_back(configured);
  candidates.emplace_back(kFallbackBinDir);
  for (const fs::path& dir : candidates)
    if (executable(dir / "initdb") && executable(dir / "postgres")) return dir;
  return {};
}

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string lastLines(const std::string& text, size_t lines) {
  std::deque<std::string> kept;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    kept.push_back(line);
    if (kept.size() > lines) kept.pop_front();
  }
  std::string out;
  for (const auto& l : kept) out += "  | " + l + "\n";
  return out;
}

// A loopback port nobody listens on just now (the kernel's pick for port 0).
int freeLoopbackPort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw std::runtime_error(std::string("socket: ") + std::strerror(errno));
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  socklen_t len = sizeof addr;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
    const int e = errno;
    ::close(fd);
    throw std::runtime_error(std::string("binding a loopback port: ") + std::strerror(e));
  }
  ::close(fd);
  return ntohs(addr.sin_port);
}

// Starts `args` as the given user, output appended to `logFile`, in `cwd`; in a process group of
// its own when `ownGroup` (so that kill9 reaches the server's backends too). The child is killed
// if the thread that started it ends (PR_SET_PDEATHSIG): a test that crashes leaves no server
// behind. So start and restart a server from the thread that outlives it, the test's main thread.
pid_t spawnAs(uid_t uid, gid_t gid, const std::vector<std::string>& args, const fs::path& logFile,
              const fs::path& cwd, bool ownGroup) {
  std::vector<std::string> argStore = args;
  std::vector<char*> argv;
  for (auto& a : argStore) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> envStore{"PATH=/usr/bin:/bin", "LC_ALL=C", "LANG=C", "TZ=UTC", "HOME=" + cwd.string()};
  std::vector<char*> envp;
  for (auto& e : envStore) envp.push_back(e.data());
  envp.push_back(nullptr);

  const int logFd = ::open(logFile.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  const int nullFd = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  if (logFd < 0 || nullFd < 0) throw std::runtime_error("opening " + logFile.string() + ": " + std::strerror(errno));
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid == 0) {
    // The child: only async-signal-safe calls from here to execve.
    if (ownGroup) ::setpgid(0, 0);
    ::dup2(nullFd, 0);
    ::dup2(logFd, 1);
    ::dup2(logFd, 2);
    if (::setgroups(1, &gid) != 0 || ::setgid(gid) != 0 || ::setuid(uid) != 0) ::_exit(126);
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);  // after setuid, which clears it
    if (::getppid() != parent) ::_exit(125);
    if (::chdir(cwd.c_str()) != 0) ::_exit(124);
    ::execve(argv[0], argv.data(), envp.data());
    ::_exit(127);
  }
  const int forkErrno = errno;
  ::close(logFd);
  ::close(nullFd);
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(forkErrno));
  if (ownGroup) ::setpgid(pid, pid);  // also here, so the group exists before anyone signals it
  return pid;
}

// The exit code (128 + signal when killed), or -1 if it is still running after `timeout`.
int waitFor(pid_t pid, std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    int status = 0;
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    if (r < 0) return 255;  // not our child any more: nothing to wait for
    if (Clock::now() >= deadline) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

// Whether any process of group `pgid` is still alive (not a zombie): backends orphaned by a killed
// postmaster go to init, which reaps them in its own time; what matters is that none runs on.
bool groupAlive(pid_t pgid) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator("/proc", ec)) {
    const std::string name = entry.path().filename();
    if (name.empty() || name.find_first_not_of("0123456789") != std::string::npos) continue;
    const std::string stat = readFile(entry.path() / "stat");
    const size_t close = stat.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(stat.substr(close + 1));
    char state = 0;
    long ppid = 0, pgrp = 0;
    if (rest >> state >> ppid >> pgrp && pgrp == pgid && state != 'Z' && state != 'X') return true;
  }
  return false;
}

std::string quoteIdentifier(const std::string& s) {
  std::string out = "\"";
  for (char c : s) out += (c == '"') ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string quoteLiteral(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += (c == '\'') ? std::string("''") : std::string(1, c);
  return out + "'";
}

std::string percentEncode(const std::string& s) {
  static const char* const kHex = "0123456789ABCDEF";
  std::string out;
  for (unsigned char c : s) {
    if (std::isalnum(c) || c == '-' || c == '.' || c == '_' || c == '~') out += static_cast<char>(c);
    else out += {'%', kHex[c >> 4], kHex[c & 15]};
  }
  return out;
}

// The folders of test processes that died without cleaning up (kill -9, a ctest timeout): their
// servers died with them (PR_SET_PDEATHSIG), their 40 MB of data need not stay.
void removeAbandonedFolders(const fs::path& tmp) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(tmp, ec)) {
    const std::string name = entry.path().filename();
    const std::string prefix = "specula_test_pg_";
    if (name.rfind(prefix, 0) != 0) continue;
    const pid_t owner = static_cast<pid_t>(std::atol(name.c_str() + prefix.size()));
    if (owner > 0 && owner != ::getpid() && ::kill(owner, 0) != 0 && errno == ESRCH) fs::remove_all(entry.path(), ec);
  }
}

}  // namespace

bool TempPostgres::inCi() {
  const char* ci = std::getenv("CI");
  return ci && *ci && std::string(ci) != "0" && std::string(ci) != "false";
}

std::string TempPostgres::unavailableReason() {
  if (::geteuid() != 0)
    return "not running as root: the test server runs as the postgres system user, which only root can switch to";
  if (!::getpwnam("postgres"))
    return "no postgres system user: install Debian's postgresql package (scripts/install-deps.sh)";
  if (serverBinDir().empty())
    return std::string("no PostgreSQL server (initdb, postgres) where pg_config --bindir says nor in ") +
           kFallbackBinDir + ": install Debian's postgresql package (scripts/install-deps.sh)";
  return "";
}

TempPostgres::TempPostgres(Options options) {
  if (const std::string reason = unavailableReason(); !reason.empty()) throw std::runtime_error(reason);
  bin_ = serverBinDir();
  const passwd* pw = ::getpwnam("postgres");
  uid_ = pw->pw_uid;
  gid_ = pw->pw_gid;

  static std::atomic<int> counter{0};
  removeAbandonedFolders(fs::temp_directory_path());
  dir_ = fs::temp_directory_path() / ("specula_test_pg_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
  fs::remove_all(dir_);
  fs::create_directories(dir_);
  if (::chown(dir_.c_str(), uid_, gid_) != 0 || ::chmod(dir_.c_str(), 0700) != 0)
    throw std::runtime_error("cannot hand " + dir_.string() + " to the postgres user: " + std::strerror(errno));
  data_ = dir_ / "data";
  log_ = dir_ / "server.log";

  const fs::path initdbLog = dir_ / "initdb.log";
  const pid_t initdb = spawnAs(uid_, gid_,
                               {(bin_ / "initdb").string(), "-D", data_.string(), "-A", "trust", "-U", "postgres",
                                "-E", "UTF8", "--locale=C", "--no-sync", "--no-instructions"},
                               initdbLog, dir_, false);
  const int code = waitFor(initdb, std::chrono::seconds(120));
  if (code != 0) {
    if (code < 0) {
      ::kill(initdb, SIGKILL);
      waitFor(initdb, std::chrono::seconds(10));
    }
    const std::string how = code < 0 ? "took over 120 s" : "failed (exit " + std::to_string(code) + ")";
    throw std::runtime_error("initdb " + how + "; its output:\n" + lastLines(readFile(initdbLog), 40));
  }

  // Password roles first in pg_hba.conf: the first matching line decides.
  if (!options.passwordUsers.empty()) {
    const fs::path hba = data_ / "pg_hba.conf";
    std::string lines;
    for (const auto& [user, password] : options.passwordUsers)
      lines += "host all " + user + " 127.0.0.1/32 scram-sha-256\n";
    const std::string rest = readFile(hba);
    std::ofstream(hba, std::ios::trunc) << lines << rest;  // the file keeps its owner and mode
  }

  // The port was free a moment ago; should someone take it before the server binds, try another.
  for (int attempt = 1;; ++attempt) {
    port_ = freeLoopbackPort();
    const size_t logBefore = fs::exists(log_) ? fs::file_size(log_) : 0;
    try {
      start();
      break;
    } catch (const std::runtime_error&) {
      const bool portTaken = readFile(log_).find("Address already in use", logBefore) != std::string::npos;
      if (!portTaken || attempt == 5) throw;
    }
  }
  createDatabase("specula");
  for (const auto& [user, password] : options.passwordUsers)
    superuserExec("CREATE ROLE " + quoteIdentifier(user) + " LOGIN PASSWORD " + quoteLiteral(password));
}

TempPostgres::~TempPostgres() {
  try {
    stop();
  } catch (...) {
  }
  std::error_code ec;
  fs::remove_all(dir_, ec);
}

void TempPostgres::start() {
  pid_ = spawnAs(uid_, gid_,
                 {(bin_ / "postgres").string(), "-D", data_.string(), "-p", std::to_string(port_), "-k", dir_.string(),
                  "-c", "listen_addresses=127.0.0.1", "-c", "fsync=off", "-c", "synchronous_commit=off", "-c",
                  "full_page_writes=off"},
                 log_, dir_, true);
  const std::string ping =
      "host=127.0.0.1 port=" + std::to_string(port_) + " user=postgres dbname=postgres connect_timeout=2";
  const auto deadline = Clock::now() + std::chrono::seconds(60);
  for (;;) {
    const int code = waitFor(pid_, std::chrono::milliseconds(0));
    if (code >= 0) {
      pid_ = -1;
      throw std::runtime_error("postgres exited during start-up (exit " + std::to_string(code) + "); the log ends:\n" +
                               logTail());
    }
    if (PQping(ping.c_str()) == PQPING_OK) return;
    if (Clock::now() > deadline) {
      kill9();
      throw std::runtime_error("postgres did not accept connections within 60 s on port " + std::to_string(port_) +
                               "; the log ends:\n" + logTail());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

void TempPostgres::stop() {
  if (pid_ <= 0) return;
  ::kill(pid_, SIGINT);  // fast shutdown: roll back open transactions, end sessions, checkpoint
  if (waitFor(pid_, std::chrono::seconds(60)) < 0) {
    kill9();
    return;
  }
  pid_ = -1;
}

void TempPostgres::kill9() {
  if (pid_ <= 0) return;
  const pid_t group = pid_;
  ::kill(-group, SIGKILL);
  waitFor(pid_, std::chrono::seconds(30));
  pid_ = -1;
  // A backend still running would keep the shared memory attached, and restart() would refuse it.
  const auto deadline = Clock::now() + std::chrono::seconds(10);
  while (groupAlive(group) && Clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(5));
}

void TempPostgres::restart() {
  if (running()) stop();
  start();
}

std::string TempPostgres::url(const std::string& database) const {
  return "postgresql://postgres@127.0.0.1:" + std::to_string(port_) + "/" + percentEncode(database);
}

std::string TempPostgres::url(const std::string& user, const std::string& password, const std::string& database) const {
  return "postgresql://" + percentEncode(user) + ":" + percentEncode(password) + "@127.0.0.1:" + std::to_string(port_) +
         "/" + percentEncode(database);
}

void TempPostgres::createDatabase(const std::string& name) { superuserExec("CREATE DATABASE " + quoteIdentifier(name)); }

void TempPostgres::superuserExec(const std::string& sql) const {
  const std::string conninfo =
      "host=127.0.0.1 port=" + std::to_string(port_) + " user=postgres dbname=postgres connect_timeout=10";
  PGconn* conn = PQconnectdb(conninfo.c_str());
  std::string error;
  if (PQstatus(conn) != CONNECTION_OK) {
    error = PQerrorMessage(conn);
  } else {
    PGresult* r = PQexec(conn, sql.c_str());
    if (PQresultStatus(r) != PGRES_COMMAND_OK && PQresultStatus(r) != PGRES_TUPLES_OK) error = PQresultErrorMessage(r);
    PQclear(r);
  }
  PQfinish(conn);
  if (!error.empty()) throw std::runtime_error("test server, " + sql + ": " + error);
}

std::string TempPostgres::logTail(size_t lines) const { return lastLines(readFile(log_), lines); }

}  // namespace specula::test
