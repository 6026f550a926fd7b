#pragma once
// A real `specula serve` as a child process on a loopback port, for end-to-end tests. It listens
// on --port 0 (the server picks a free port and prints it, so parallel tests never collide), gets
// a fresh temporary --data-dir unless given one (none for a cluster replica: args with --cluster), runs in an empty folder of its own, and has
// SPECULA_* cleared from its environment apart from what the test sets. stop() sends SIGTERM and returns the exit code.
#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <httplib.h>

namespace specula::test {

// A fresh folder under the system temp folder, removed with everything in it at the end of scope.
class TempDir {
 public:
  explicit TempDir(const std::string& tag);
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

struct ServerOptions {
  ServerOptions() = default;
  ServerOptions(std::vector<std::string> a, std::map<std::string, std::string> e = {}, std::filesystem::path d = {})
      : args(std::move(a)), env(std::move(e)), dataDir(std::move(d)) {}

  std::vector<std::string> args;           // extra flags for `specula serve`
  std::map<std::string, std::string> env;  // extra environment variables
  std::filesystem::path dataDir;           // empty: a fresh temporary folder (removed at the end)
};

class ServerProcess {
 public:
  explicit ServerProcess(ServerOptions options = {});  // throws std::runtime_error if it does not come up
  ~ServerProcess();                                    // SIGKILL if still running
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;

  int port() const { return port_; }
  pid_t pid() const { return pid_; }  // -1 once it has exited
  const std::filesystem::path& dataDir() const { return dataDir_; }
  std::unique_ptr<httplib::Client> client(std::chrono::seconds readTimeout = std::chrono::seconds(30)) const;

  void signal(int sig) const;
  // Waits for the process to exit, at most `timeout`; the exit code, 128 + signal, or -1 on timeout.
  int wait(std::chrono::seconds timeout = std::chrono::seconds(30));
  int stop();        // SIGTERM + wait
  void kill9();      // SIGKILL + wait, as a crash would
  std::string log() const;  // everything it wrote to stdout and stderr

 private:
  TempDir scratch_{"server"};  // the working folder, the log and (unless given) the data
  pid_t pid_ = -1;
  int port_ = 0;
  std::filesystem::path dataDir_, logFile_;
};

// Runs `specula ARGS...` to completion; the exit code and combined output.
struct CommandResult {
  int code;
  std::string output;
};
CommandResult runSpecula(const std::vector<std::string>& args, const std::map<std::string, std::string>& env = {});

}  // namespace specula::test
