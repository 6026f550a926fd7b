// GET /metrics passes `promtool check metrics` (Prometheus's own parser and linter) after some
// traffic and a render, and carries the histograms, the build info and the process metrics.
// Without promtool the test is skipped, unless CI is set: there a missing promtool fails it.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <embree3/rtcore_config.h>

#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <regex>
#include <sstream>

#include "server/api_helpers.h"
#include "server/server_process.h"

namespace specula::test {
namespace {

std::string findOnPath(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "/usr/local/bin:/usr/bin:/bin");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    const std::string candidate = (dir.empty() ? "." : dir) + "/" + name;
    if (access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return "";
}

bool inCi() {
  const char* ci = std::getenv("CI");
  return ci && *ci && std::string(ci) != "0" && std::string(ci) != "false";
}

// The value of the sample written exactly as `series` (name and labels), or -1 when absent.
double sample(const std::string& text, const std::string& series) {
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);)
    if (line.size() > series.size() && line.compare(0, series.size(), series) == 0 && line[series.size()] == ' ')
      return std::stod(line.substr(series.size() + 1));
  return -1;
}

struct CommandRun {
  int code;
  std::string output;
};

CommandRun runShell(const std::string& command) {
  CommandRun r{-1, ""};
  FILE* p = popen(command.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  for (size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) r.output.append(buf, n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

TEST(MetricsPromtool, ScrapeAfterTrafficAndARenderPassesPromtool) {
  const std::string promtool = findOnPath("promtool");
  if (promtool.empty()) {
    if (inCi()) FAIL() << "promtool not found on PATH, and CI is set (install the Debian package prometheus)";
    GTEST_SKIP() << "promtool not found (Debian package prometheus); set CI=true to make this a failure";
  }
  ServerProcess server;
  auto c = server.client();
  ASSERT_EQ(c->Get("/healthz")->status, 200);
  ASSERT_EQ(c->Get("/v1/jobs")->status, 200);
  ASSERT_EQ(c->Get("/v1/jobs/0123456789abcdef0123456789abcdef")->status, 404);
  ASSERT_EQ(c->Put("/healthz", "", "text/plain")->status, 405);
  const auto rendered = c->Post("/v1/render", backgroundScene(8, 8), "application/json");
  ASSERT_TRUE(rendered);
  ASSERT_EQ(rendered->status, 200);

  // Requests are counted once their response is written: poll until the 404 shows.
  const std::string counted404 = "specula_http_requests_total{route=\"/v1/jobs/{id}\",method=\"GET\",status=\"404\"}";
  std::string m;
  for (const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
       sample(m, counted404) != 1 && std::chrono::steady_clock::now() < deadline;)
    m = c->Get("/metrics")->body;
  ASSERT_EQ(sample(m, counted404), 1) << m;

  TempDir dir("promtool");
  const std::string file = (dir.path() / "metrics.txt").string();
  std::ofstream(file) << m;
  const CommandRun lint = runShell("'" + promtool + "' check metrics < '" + file + "' 2>&1");
  EXPECT_EQ(lint.code, 0) << lint.output << "\n" << m;
  EXPECT_EQ(lint.output, "") << m;  // lint problems are printed even when the exit code is 0

  // One render: its histogram has one observation in every bucket from some bound on.
  EXPECT_EQ(sample(m, "specula_render_duration_seconds_count"), 1) << m;
  EXPECT_EQ(sample(m, "specula_render_duration_seconds_bucket{le=\"+Inf\"}"), 1) << m;
  EXPECT_EQ(sample(m, "specula_render_duration_seconds_bucket{le=\"3600\"}"), 1) << m;
  EXPECT_GT(sample(m, "specula_render_duration_seconds_sum"), 0) << m;
  // The 404 took well under a minute: in the 60 s bucket, and one of one in +Inf.
  const std::string job = "{route=\"/v1/jobs/{id}\",method=\"GET\"";
  EXPECT_EQ(sample(m, "specula_http_request_duration_seconds_bucket" + job + ",le=\"60\"}"), 1) << m;
  EXPECT_EQ(sample(m, "specula_http_request_duration_seconds_bucket" + job + ",le=\"+Inf\"}"), 1) << m;
  EXPECT_EQ(sample(m, "specula_http_request_duration_seconds_count" + job + "}"), 1) << m;
  EXPECT_NE(m.find("specula_http_request_duration_seconds_bucket" + job + ",le=\"0.0005\"}"), std::string::npos);
  EXPECT_EQ(sample(m, "specula_http_requests_total{route=\"/healthz\",method=\"PUT\",status=\"405\"}"), 1) << m;

  std::smatch info;
  ASSERT_TRUE(std::regex_search(
      m, info, std::regex("specula_build_info\\{version=\"(\\d+\\.\\d+\\.\\d+)\",commit=\"([0-9a-f]{4,40}|unknown)\","
                          "embree_version=\"([^\"]+)\"\\} 1\n")))
      << m;
  EXPECT_EQ(info[3].str(), RTC_VERSION_STRING);

  const double now = double(std::time(nullptr));
  EXPECT_NEAR(sample(m, "process_start_time_seconds"), now, 120) << m;
  EXPECT_GT(sample(m, "process_cpu_seconds_total"), 0) << m;
  EXPECT_GT(sample(m, "process_resident_memory_bytes"), 1 << 20) << m;
  EXPECT_GE(sample(m, "process_virtual_memory_bytes"), sample(m, "process_resident_memory_bytes")) << m;
  EXPECT_GE(sample(m, "process_open_fds"), 3) << m;  // at least stdin, stdout, stderr and the socket
  EXPECT_GE(sample(m, "process_max_fds"), sample(m, "process_open_fds")) << m;
}

}  // namespace
}  // namespace specula::test
