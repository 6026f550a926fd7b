#include "server/server_process.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <thread>

extern char** environ;

namespace specula::test {
namespace fs = std::filesystem;
namespace {

using Clock = std::chrono::steady_clock;

// The parent's environment without SPECULA_* (a developer's token must not leak into a test),
// plus `extra`.
std::vector<std::string> childEnvironment(const std::map<std::string, std::string>& extra) {
  std::vector<std::string> env;
  for (char** e = environ; *e; ++e)
    if (std::strncmp(*e, "SPECULA_", 8) != 0) env.emplace_back(*e);
  for (const auto& [k, v] : extra) env.push_back(k + "=" + v);
  return env;
}

pid_t spawn(const std::vector<std::string>& args, const std::map<std::string, std::string>& env,
            const fs::path& logFile) {
  std::vector<std::string> argvStore{SPECULA_BINARY};
  argvStore.insert(argvStore.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argvStore) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> envStore = childEnvironment(env);
  std::vector<char*> envp;
  for (auto& e : envStore) envp.push_back(e.data());
  envp.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, logFile.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  // A folder of its own: the server's defaults (./scenes as the assets dir) must not depend on
  // where the tests happen to run.
  posix_spawn_file_actions_addchdir_np(&actions, logFile.parent_path().c_str());
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, SPECULA_BINARY, &actions, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::runtime_error(std::string("posix_spawn: ") + std::strerror(rc));
  return pid;
}

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int decodeStatus(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

}  // namespace

TempDir::TempDir(const std::string& tag) {
  static std::atomic<int> counter{0};
  path_ = fs::temp_directory_path() /
          ("specula_test_" + tag + "_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
  fs::remove_all(path_);
  fs::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

ServerProcess::ServerProcess(ServerOptions options) {
  dataDir_ = options.dataDir.empty() ? scratch_.path() / "data" : options.dataDir;
  logFile_ = scratch_.path() / "server.log";
  // One render thread per job by default: the tests share two cores with each other.
  std::vector<std::string> args{"serve", "--host", "127.0.0.1", "--port", "0", "--threads", "1"};
  // A cluster replica keeps its jobs in the database and takes no --data-dir.
  const bool replica = std::find(options.args.begin(), options.args.end(), "--cluster") != options.args.end();
  if (replica) dataDir_.clear();
  else args.insert(args.end(), {"--data-dir", dataDir_.string()});
  args.insert(args.end(), options.args.begin(), options.args.end());
  pid_ = spawn(args, options.env, logFile_);

  // The server prints the port it got; then /readyz says when it takes jobs.
  const std::regex listening(R"(listening on http://127\.0\.0\.1:(\d+))");
  const auto deadline = Clock::now() + std::chrono::seconds(30);
  while (port_ == 0) {
    std::smatch m;
    const std::string text = log();
    if (std::regex_search(text, m, listening)) port_ = std::stoi(m[1]);
    else if (wait(std::chrono::seconds(0)) != -1) throw std::runtime_error("specula serve exited:\n" + text);
    else if (Clock::now() > deadline) throw std::runtime_error("specula serve did not start:\n" + text);
    else std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  auto c = client(std::chrono::seconds(2));
  while (true) {
    if (auto res = c->Get("/readyz"); res && res->status == 200) break;
    if (Clock::now() > deadline) throw std::runtime_error("specula serve never became ready:\n" + log());
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

ServerProcess::~ServerProcess() {
  if (pid_ > 0) kill9();
}

std::unique_ptr<httplib::Client> ServerProcess::client(std::chrono::seconds readTimeout) const {
  auto c = std::make_unique<httplib::Client>("127.0.0.1", port_);
  c->set_connection_timeout(std::chrono::seconds(5));
  c->set_read_timeout(readTimeout);
  c->set_write_timeout(std::chrono::seconds(10));
  return c;
}

void ServerProcess::signal(int sig) const {
  if (pid_ > 0) ::kill(pid_, sig);
}

int ServerProcess::wait(std::chrono::seconds timeout) {
  if (pid_ <= 0) return -1;
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    int status = 0;
    const pid_t r = ::waitpid(pid_, &status, WNOHANG);
    if (r == pid_) {
      pid_ = -1;
      return decodeStatus(status);
    }
    if (Clock::now() >= deadline) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

int ServerProcess::stop() {
  signal(SIGTERM);
  return wait(std::chrono::seconds(60));
}

void ServerProcess::kill9() {
  signal(SIGKILL);
  wait(std::chrono::seconds(30));
}

std::string ServerProcess::log() const { return readFile(logFile_); }

CommandResult runSpecula(const std::vector<std::string>& args, const std::map<std::string, std::string>& env) {
  const TempDir scratch("command");
  const fs::path logFile = scratch.path() / "out.log";
  const pid_t pid = spawn(args, env, logFile);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return {decodeStatus(status), readFile(logFile)};
}

}  // namespace specula::test
