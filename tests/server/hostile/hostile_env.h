#pragma once
// The one server every hostile case is sent to, and the legitimate traffic that runs beside the
// corpus: a loop of real renders (each compared with the CLI's image of the same scene) and a
// /healthz probe every 50 ms. Set up once for the whole program (a gtest global environment).
#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/image/float_image.h"
#include "server/hostile/hostile_case.h"
#include "server/server_process.h"

namespace specula::test::hostile {

struct RawReply {
  int status = 0;  // 0: the server closed (or timed out) without a status line
  std::string headers, body;
  bool closed = false;  // the server closed the connection
  std::chrono::milliseconds elapsed{0};
};
// Writes `bytes` on a fresh connection (optionally `pause` between bytes) and reads one response,
// up to `limit`.
RawReply rawRequest(int port, const std::string& bytes, std::chrono::milliseconds limit = std::chrono::seconds(15));
std::string headerValue(const std::string& headers, const std::string& name);  // "" when absent

struct TrafficReport {
  int renders = 0, rendersWrong = 0, rendersFailed = 0;
  int probes = 0, probesFailed = 0;
  std::chrono::milliseconds maxProbe{0}, maxRender{0};
  std::vector<std::string> failures;  // the first few, for the message
};

class HostileEnvironment {
 public:
  static HostileEnvironment& get();
  void start();   // the folders, the server, the reference image, the setup job, the traffic
  TrafficReport stopTraffic();
  void stop();

  ServerProcess& server() { return *server_; }
  const CaseContext& context() const { return context_; }
  const std::string& secret() const { return secret_; }
  std::unique_ptr<httplib::Client> client() const;  // with the token
  int legitimateJobsSubmitted() const { return renders_.load() + 1; }  // + the setup job

 private:
  void renderLoop();
  void probeLoop();
  void record(const std::string& failure);

  std::unique_ptr<TempDir> root_;
  std::unique_ptr<ServerProcess> server_;
  CaseContext context_;
  std::string secret_, legitScene_;
  FloatImage reference_;
  std::atomic<bool> stopping_{false};
  std::atomic<int> renders_{0};
  std::thread renderThread_, probeThread_;
  std::mutex mutex_;
  TrafficReport report_;
};

}  // namespace specula::test::hostile
