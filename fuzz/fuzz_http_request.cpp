// libFuzzer target: the HTTP layer of `specula serve` without sockets. A fresh server per input
// (JobService with one worker, Metrics, the real route table wired by configureServer into an
// httplib::Server) reads raw HTTP/1.1 requests from an in-memory httplib::Stream through
// httplib's own Server::process_request (request line, headers, Content-Length and chunked
// bodies, the pre-routing auth/CORS handler, routing, error and exception handlers). The server's
// sources are compiled into this target unchanged (fuzz/CMakeLists.txt).
//
// Input: one flag byte, then a byte stream of pipelined requests on one keep-alive connection.
//   flag bit 0: the server requires "Authorization: Bearer fuzz-token"
//   flag bit 1: CORS on (--cors-origin https://example.test)
//   flag bit 2: the server is shutting down before the first request
// Before each request, "{id}" in the unread input becomes the id of the last job the server
// named (Location or X-Specula-Job-Id), so that sequences reach /v1/jobs/{id}/... of real jobs.
//
// Every response must be well formed HTTP; no 5xx other than 503 while shutting down (a 500 here
// is an escaped exception or a failed render of an accepted scene); an error status must carry
// an application/problem+json body whose "status" is the response's; JSON bodies must parse.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <sys/socket.h>

#include <httplib.h>
#include <nlohmann/json.hpp>

#include "api/problem.h"
#include "core/embree/embree_device.h"
#include "fuzz/fuzz_support.h"
#include "server/http_server.h"
#include "server/request_head.h"
#include "server/job_service.h"

using namespace specula;

namespace {

constexpr const char* kToken = "fuzz-token";

// The server's access log prints a line per request on stderr: unless $SPECULA_FUZZ_VERBOSE is
// set, the C `stderr` of the code under test points at /dev/null. libFuzzer's own output and
// sanitizer reports (written to fd 2) are unaffected; failures are printed to the real stderr.
FILE* realStderr = stderr;
void quietStderr() {
  if (std::getenv("SPECULA_FUZZ_VERBOSE")) return;
  if (FILE* null = std::fopen("/dev/null", "w")) {
    realStderr = stderr;
    stderr = null;
  }
}

// One end of a socket pair made once per process; the other end is kept open and never written.
int openIdleSocket() {
  static const int fd = [] {
    int fds[2];
    if (::socketpair(AF_UNIX, SOCK_STREAM, 0, fds) != 0) fuzz::fuzzFail("socketpair failed");
    return fds[0];
  }();
  return fd;
}

class MemoryStream : public httplib::Stream {
 public:
  explicit MemoryStream(std::string input) : in_(std::move(input)) {}
  bool is_readable() const override { return true; }
  bool is_writable() const override { return true; }
  ssize_t read(char* ptr, size_t size) override {
    const size_t n = std::min(size, in_.size() - pos_);
    std::memcpy(ptr, in_.data() + pos_, n);
    pos_ += n;
    return ssize_t(n);
  }
  std::string_view unread() const { return std::string_view(in_).substr(pos_); }
  ssize_t write(const char* ptr, size_t size) override {
    out.append(ptr, size);
    return ssize_t(size);
  }
  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    ip = "127.0.0.1";
    port = 40000;
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    ip = "127.0.0.1";
    port = 8080;
  }
  // Routes ask httplib whether the client is still there (req.is_connection_closed, which
  // select()s on this descriptor): a connected socket whose peer stays open and silent answers
  // "yes, connected", as a waiting client's would. INVALID_SOCKET would reach FD_SET(-1).
  socket_t socket() const override { return openIdleSocket(); }

  bool atEnd() const { return pos_ >= in_.size(); }
  void substituteUnread(const std::string& from, const std::string& to) {
    for (size_t at = in_.find(from, pos_); at != std::string::npos; at = in_.find(from, at + to.size()))
      in_.replace(at, from.size(), to);
  }

  std::string out;

 private:
  std::string in_;
  size_t pos_ = 0;
};

// process_request is protected: this is the one seam needed, and it is public httplib API for
// subclasses. As in GuardedServer's connection loop, a head is bounded before httplib reads it
// (a head over a bound or never complete ends the connection there).
class InMemoryServer : public server::GuardedServer {
 public:
  bool serveOne(MemoryStream& stream, bool& connectionClosed, std::string& method) {
    if (server::scanRequestHead(stream.unread()).state != server::HeadScan::State::complete) return false;
    return process_request(stream, "127.0.0.1", 40000, "127.0.0.1", 8080, false, connectionClosed,
                           [&method](httplib::Request& req) { method = req.method; });
  }
};

struct Response {
  int status = 0;
  httplib::Headers headers;
  std::string body;
  bool bodyComplete = false;
  std::string header(const char* name) const {
    const auto it = headers.find(name);
    return it == headers.end() ? std::string() : it->second;
  }
};

// The last complete response in `raw` (skipping 100 Continue); status 0 if none.
Response parseResponse(std::string_view raw) {
  Response r;
  for (;;) {
    const size_t headEnd = raw.find("\r\n\r\n");
    if (headEnd == std::string_view::npos || raw.substr(0, 9) != "HTTP/1.1 ") return r;
    r = Response();
    r.status = std::atoi(std::string(raw.substr(9, 3)).c_str());
    std::string_view head = raw.substr(0, headEnd);
    size_t line = head.find("\r\n");
    while (line != std::string_view::npos) {
      const size_t next = head.find("\r\n", line + 2);
      const std::string_view h = head.substr(line + 2, (next == std::string_view::npos ? head.size() : next) - line - 2);
      const size_t colon = h.find(':');
      if (colon != std::string_view::npos) {
        std::string value(h.substr(colon + 1));
        value.erase(0, value.find_first_not_of(' '));
        r.headers.emplace(std::string(h.substr(0, colon)), value);
      }
      line = next;
    }
    std::string_view rest = raw.substr(headEnd + 4);
    if (r.status == 100) {
      raw = rest;
      continue;
    }
    const std::string length = r.header("Content-Length");
    if (!length.empty()) {
      const size_t n = size_t(std::strtoull(length.c_str(), nullptr, 10));
      r.bodyComplete = rest.size() >= n;
      r.body = std::string(rest.substr(0, n));
    }
    return r;
  }
}

void checkResponse(const Response& r, const std::string& method, bool shuttingDown) {
  if (r.status < 100 || r.status > 599) fuzz::fuzzFail("response status " + std::to_string(r.status));
  if (r.status >= 500 && !(r.status == 503 && shuttingDown))
    fuzz::fuzzFail("server error " + std::to_string(r.status) + " for " + method + ": " + r.body);
  if (method == "HEAD" || !r.bodyComplete) return;
  const std::string type = r.header("Content-Type");
  if (r.status >= 400) {
    if (type != api::kProblemMediaType)
      fuzz::fuzzFail("error " + std::to_string(r.status) + " with Content-Type \"" + type + "\"");
    const auto doc = nlohmann::json::parse(r.body, nullptr, false);
    if (!doc.is_object() || !doc.contains("status") || doc["status"] != r.status || !doc.contains("type") ||
        !doc["type"].is_string() || doc["type"].get<std::string>().rfind(api::kProblemTypeBase, 0) != 0 ||
        !doc.contains("title") || !doc["title"].is_string())
      fuzz::fuzzFail("malformed problem document for " + std::to_string(r.status) + ": " + r.body);
  } else if (type == "application/json" && !nlohmann::json::accept(r.body)) {
    fuzz::fuzzFail("invalid JSON body for " + std::to_string(r.status) + ": " + r.body);
  }
}

std::string jobIdOf(const Response& r) {
  std::string id = r.header("X-Specula-Job-Id");
  if (!id.empty()) return id;
  const std::string location = r.header("Location");
  constexpr std::string_view kPrefix = "/v1/jobs/";
  if (location.rfind(kPrefix, 0) == 0) return location.substr(kPrefix.size());
  return {};
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  quietStderr();
  (void)fuzz::assetRoot();
  (void)EmbreeDevice::shared();
  return 0;
}

static void requestsInput(const uint8_t* data, size_t size) {
  if (size < 1) return;
  const uint8_t flags = data[0];
  cli::ServeConfig config;
  config.workers = 1;
  config.threads = 1;
  config.queue = 2;
  config.httpThreads = 1;
  config.maxBodyBytes = 16 * 1024;
  config.limits = fuzz::smallLimits();
  config.limits.maxPixels = 64 * 64;
  config.limits.maxSpp = 4;
  config.limits.maxDepth = 4;
  config.limits.maxTriangles = 10'000;
  config.limits.maxLightSamples = 4;
  config.jobTimeLimitS = 0;  // a slow render of a small scene shows up as a libFuzzer timeout
  config.assetsDir = fuzz::assetRoot();
  if (flags & 1) config.apiToken = kToken;
  if (flags & 2) config.corsOrigin = "https://example.test";
  const bool shuttingDown = flags & 4;

  server::Metrics metrics;
  server::ServiceSettings settings;
  settings.workers = config.workers;
  settings.queue = config.queue;
  settings.run = {config.threads, config.jobTimeLimitS};
  settings.keepFinishedS = config.keepFinishedS;
  auto jobs = std::make_unique<server::JobService>(settings, metrics);
  if (shuttingDown) jobs->shutdown(0);
  {
    InMemoryServer svr;
    server::RouteContext ctx{*jobs, metrics, config};
    server::configureServer(svr, ctx);

    MemoryStream stream(std::string(reinterpret_cast<const char*>(data) + 1, size - 1));
    std::string lastJob;
    bool closed = false;
    for (int requests = 0; !closed && !stream.atEnd() && requests < 16; ++requests) {
      if (!lastJob.empty()) stream.substituteUnread("{id}", lastJob);
      stream.out.clear();
      std::string method;
      const bool ok = svr.serveOne(stream, closed, method);
      const Response r = parseResponse(stream.out);
      if (r.status != 0) {
        checkResponse(r, method, shuttingDown);
        if (std::string id = jobIdOf(r); !id.empty()) lastJob = std::move(id);
      } else if (!stream.out.empty()) {
        fuzz::fuzzFail("unparsable response: " + stream.out.substr(0, 200));
      }
      if (!ok) break;
    }
  }
  jobs->shutdown(0);
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::abortOnFailure([&] { requestsInput(data, size); }, realStderr);
  return 0;
}
