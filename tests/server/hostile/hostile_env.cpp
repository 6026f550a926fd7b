#include "server/hostile/hostile_env.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <csignal>
#include <fstream>
#include <random>
#include <stdexcept>

#include "server/api_helpers.h"

namespace specula::test::hostile {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using nlohmann::json;
using std::chrono::milliseconds;

namespace {

void writeFile(const fs::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

std::string readFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Where the parsed response ends: headers plus Content-Length bytes (0 when absent).
size_t responseEnd(const std::string& data) {
  const size_t head = data.find("\r\n\r\n");
  if (head == std::string::npos) return std::string::npos;
  const std::string length = headerValue(data.substr(0, head), "Content-Length");
  return head + 4 + (length.empty() ? 0 : std::stoul(length));
}

}  // namespace

std::string headerValue(const std::string& headers, const std::string& name) {
  std::string lower = headers, key = name + ":";
  for (char& ch : lower) ch = char(std::tolower(static_cast<unsigned char>(ch)));
  for (char& ch : key) ch = char(std::tolower(static_cast<unsigned char>(ch)));
  const size_t at = lower.find("\r\n" + key);
  if (at == std::string::npos) return "";
  size_t start = at + 2 + key.size();
  const size_t end = headers.find("\r\n", start);
  while (start < end && headers[start] == ' ') ++start;
  return headers.substr(start, end - start);
}

RawReply rawRequest(int port, const std::string& bytes, milliseconds limit) {
  RawReply reply;
  const auto start = Clock::now();
  const int fd = connectLoopback(port);
  std::string data;
  if (fd >= 0) {
    // The server may answer (and close) before it read everything: a failed send is no error.
    size_t sent = 0;
    while (sent < bytes.size()) {
      const ssize_t n = ::send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
      if (n <= 0) break;
      sent += size_t(n);
    }
    char buf[65536];
    while (true) {
      const auto left = std::chrono::duration_cast<milliseconds>(limit - (Clock::now() - start));
      if (left.count() <= 0) break;
      pollfd p{fd, POLLIN, 0};
      if (::poll(&p, 1, int(left.count())) <= 0) break;
      const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
      if (n <= 0) {
        reply.closed = true;
        break;
      }
      data.append(buf, size_t(n));
      const size_t end = responseEnd(data);
      if (end != std::string::npos && data.size() >= end) break;
    }
  }
  if (fd >= 0) ::close(fd);
  reply.elapsed = std::chrono::duration_cast<milliseconds>(Clock::now() - start);
  const size_t head = data.find("\r\n\r\n");
  if (data.rfind("HTTP/1.", 0) == 0 && head != std::string::npos) {
    reply.status = std::atoi(data.c_str() + 9);
    reply.headers = data.substr(0, head + 2);
    reply.body = data.substr(head + 4);
  }
  return reply;
}

HostileEnvironment& HostileEnvironment::get() {
  static HostileEnvironment env;
  return env;
}

std::unique_ptr<httplib::Client> HostileEnvironment::client() const {
  auto c = server_->client(std::chrono::seconds(60));
  c->set_bearer_token_auth(kToken);
  return c;
}

void HostileEnvironment::start() {
  std::signal(SIGPIPE, SIG_IGN);  // a server that answers early and closes must not kill the test
  root_ = std::make_unique<TempDir>("hostile");
  const fs::path root = fs::canonical(root_->path());
  const fs::path assets = root / "assets", outside = root / "outside";
  fs::create_directories(assets / "sub");
  fs::create_directories(outside);
  std::random_device rd;
  secret_ = "SPECULA-SECRET-" + std::to_string(rd()) + "-" + std::to_string(rd());
  // The secret sits outside the asset folder under every name a case may reach it by.
  for (const char* name : {"secret.txt", "secret.obj"}) {
    writeFile(root / name, secret_ + "\n");
    writeFile(outside / name, secret_ + "\n");
  }
  const std::string grid = readFile(std::string(SPECULA_SOURCE_DIR) + "/scenes/assets/grid.png");
  writeFile(assets / "grid.png", grid);
  writeFile(assets / "truncated.png", grid.substr(0, grid.size() / 3));
  writeFile(assets / "notes.txt", "plain text, neither an image nor a mesh\n");
  fs::create_symlink(root / "secret.txt", assets / "link_to_secret.png");
  fs::create_directory_symlink(outside, assets / "link_to_outside");
  fs::create_symlink("/dev/zero", assets / "link_to_dev_zero.png");
  if (::mkfifo((assets / "fifo.png").c_str(), 0600) != 0) throw std::runtime_error("mkfifo failed");
  context_.assetsDir = assets.string();
  context_.secretPath = (root / "secret.txt").string();

  // The legitimate job: about a second of work; the CLI's image of it is the known answer.
  legitScene_ = heavyScene(64, 64, 128);
  writeFile(root / "legit.json", legitScene_);
  const CommandResult cli = runSpecula({"render", (root / "legit.json").string(), "-o", (root / "legit.png").string()});
  if (cli.code != 0) throw std::runtime_error("specula render: " + cli.output);
  reference_ = decodeBody(readFile(root / "legit.png"));

  server_ = std::make_unique<ServerProcess>(
      ServerOptions({"--api-token", kToken, "--assets-dir", assets.string(), "--workers", "1", "--queue", "64"}));
  auto c = client();
  const json setup = postJob(*c, backgroundScene(8, 8), 202, {{"Idempotency-Key", kReusedKey}});
  context_.jobId = setup.value("id", "");
  if (waitForState(*c, context_.jobId, "succeeded")["state"] != "succeeded")
    throw std::runtime_error("the setup job did not succeed");
  renderThread_ = std::thread([this] { renderLoop(); });
  probeThread_ = std::thread([this] { probeLoop(); });
}

void HostileEnvironment::record(const std::string& failure) {
  if (report_.failures.size() < 10) report_.failures.push_back(failure);
}

void HostileEnvironment::renderLoop() {
  auto c = client();
  while (!stopping_) {
    renders_++;
    const auto t0 = Clock::now();
    const auto res = c->Post("/v1/render", legitScene_, "application/json");
    const auto took = std::chrono::duration_cast<milliseconds>(Clock::now() - t0);
    std::lock_guard<std::mutex> lock(mutex_);
    report_.renders++;
    report_.maxRender = std::max(report_.maxRender, took);
    if (!res || res->status != 200) {
      report_.rendersFailed++;
      record("render: " + (res ? std::to_string(res->status) + " " + res->body : httplib::to_string(res.error())));
      continue;
    }
    const FloatImage image = decodeBody(res->body);
    if (image.width != reference_.width || image.height != reference_.height || image.rgb != reference_.rgb) {
      report_.rendersWrong++;
      record("render: the image differs from the CLI's");
    }
  }
}

void HostileEnvironment::probeLoop() {
  auto c = server_->client(std::chrono::seconds(10));
  while (!stopping_) {
    const auto t0 = Clock::now();
    const auto res = c->Get("/healthz");
    const auto took = std::chrono::duration_cast<milliseconds>(Clock::now() - t0);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      report_.probes++;
      report_.maxProbe = std::max(report_.maxProbe, took);
      if (!res || res->status != 200) {
        report_.probesFailed++;
        record("/healthz: " + (res ? std::to_string(res->status) : httplib::to_string(res.error())));
      }
    }
    std::this_thread::sleep_for(milliseconds(50));
  }
}

TrafficReport HostileEnvironment::stopTraffic() {
  stopping_ = true;
  if (renderThread_.joinable()) renderThread_.join();
  if (probeThread_.joinable()) probeThread_.join();
  std::lock_guard<std::mutex> lock(mutex_);
  return report_;
}

void HostileEnvironment::stop() {
  stopTraffic();
  server_.reset();
  root_.reset();
}

}  // namespace specula::test::hostile
