// Benchmark (docs/performance.md, "Server overhead"): what the HTTP server adds to a render. Starts a real
// `specula serve` on loopback (tests/server/server_process.h) and measures
//  1. a 1024x768 POST /v1/render: client wall time against the render time the server reports
//     (X-Specula-Render-Seconds); the difference is parsing, scene build, PNG encoding, storing
//     the job and HTTP; PNG encoding of the same size is also timed in-process;
//  2. 64x64 renders from several concurrent clients against `--workers 2`: requests per second.
//   server_overhead_bench [--quick]   (--quick: fewer and shorter runs, for a smoke test)
// Every request loop is bounded in count and time and talks to 127.0.0.1 only.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "core/image/image_io.h"
#include "server/server_process.h"

namespace {

using Clock = std::chrono::steady_clock;
using specula::test::ServerOptions;
using specula::test::ServerProcess;

double seconds(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

// A plane, a grid of spheres and a point light: an ordinary scene at the given size.
std::string scene(int w, int h, int spp) {
  std::string objects = R"({"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": {"color": 0.6}})";
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      objects += R"(, {"type": "sphere", "center": [)" + std::to_string(-1.5 + i) + ", 0.35, " +
                 std::to_string(-1.5 + j) + R"(], "radius": 0.35, "material": {"color": [0.8, 0.5, 0.3]}})";
  return R"({"version": 1, "image": {"width": )" + std::to_string(w) + R"(, "height": )" + std::to_string(h) +
         R"(}, "render": {"spp": )" + std::to_string(spp) +
         R"(, "max_depth": 2}, "camera": {"position": [0, 2.5, 5], "look_at": [0, 0.3, 0]}, "background": 0.1, )" +
         R"("objects": [)" + objects + R"(], "lights": [{"type": "point", "position": [3, 6, 4], "intensity": 60}]})";
}

struct Exchange {
  bool ok = false;
  double wallS = 0, renderS = 0;
  size_t bytes = 0;
};

Exchange post(httplib::Client& c, const std::string& body) {
  Exchange e;
  const auto t0 = Clock::now();
  auto res = c.Post("/v1/render", body, "application/json");
  e.wallS = seconds(t0);
  if (!res || res->status != 200) return e;
  e.ok = true;
  e.bytes = res->body.size();
  e.renderS = std::stod(res->get_header_value("X-Specula-Render-Seconds"));
  return e;
}

// dataDir: where finished jobs are stored (each is written with fsync); empty: a temporary folder.
int largeRender(int reps, int spp, const std::filesystem::path& dataDir) {
  const int w = 1024, h = 768;
  ServerProcess server(ServerOptions({"--workers", "1", "--max-pixels", "4000000"}, {}, dataDir));
  auto client = server.client(std::chrono::seconds(120));
  const std::string body = scene(w, h, spp);
  post(*client, body);  // warm-up: first-use costs (Embree device, page faults)
  std::vector<double> wall, render, overhead, share, encode;
  size_t bytes = 0;
  for (int i = 0; i < reps; ++i) {
    const Exchange e = post(*client, body);
    if (!e.ok) {
      std::fprintf(stderr, "server_overhead_bench: POST /v1/render failed\n%s\n", server.log().c_str());
      return 1;
    }
    wall.push_back(e.wallS);
    render.push_back(e.renderS);
    overhead.push_back(e.wallS - e.renderS);
    share.push_back((e.wallS - e.renderS) / e.renderS);
    bytes = e.bytes;
  }
  // Parsing and validation alone, with the HTTP round trip: POST /v1/validate of the same body.
  std::vector<double> validate;
  for (int i = 0; i < reps; ++i) {
    const auto t0 = Clock::now();
    auto res = client->Post("/v1/validate", body, "application/json");
    validate.push_back(seconds(t0));
    if (!res || res->status != 204) {
      std::fprintf(stderr, "server_overhead_bench: POST /v1/validate answered %d\n", res ? res->status : -1);
      return 1;
    }
  }
  // PNG encoding of an image of the same size and similar content, in this process.
  specula::FloatImage img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      img.set(x, y, specula::Color(0.5f + 0.4f * std::sin(0.05f * x), 0.3f + 0.2f * std::cos(0.03f * y), 0.2f));
  specula::encodeImage(img, specula::ImageFormat::Png, 1.0f, specula::Tonemap::Clamp);  // warm-up
  for (int i = 0; i < reps; ++i) {
    const auto t0 = Clock::now();
    const auto png = specula::encodeImage(img, specula::ImageFormat::Png, 1.0f, specula::Tonemap::Clamp);
    encode.push_back(seconds(t0));
    if (png.empty()) return 1;
  }
  std::printf("| %d | %s | %.4f | %.4f | %.4f | %.1f%% | %.4f | %.4f | %zu |\n", spp,
              dataDir.empty() ? "disk" : "tmpfs", median(wall), median(render), median(overhead),
              100.0 * median(share), median(validate), median(encode), bytes);
  std::fflush(stdout);
  server.stop();
  return 0;
}

int smallRenders(bool quick, const std::filesystem::path& dataDir) {
  const int clients = 4;
  const double duration = quick ? 1.0 : 8.0;
  const int maxPerClient = quick ? 200 : 20000;
  ServerProcess server(ServerOptions({"--workers", "2", "--threads", "1", "--queue", "64"}, {}, dataDir));
  const std::string body = scene(64, 64, 1);
  {
    auto c = server.client();
    post(*c, body);  // warm-up
  }
  std::atomic<int> ok{0}, failed{0};
  std::vector<std::vector<double>> latency(clients);
  const auto t0 = Clock::now();
  std::vector<std::thread> pool;
  for (int k = 0; k < clients; ++k) {
    pool.emplace_back([&, k] {
      auto c = server.client();
      for (int i = 0; i < maxPerClient && seconds(t0) < duration; ++i) {
        const Exchange e = post(*c, body);
        if (e.ok) {
          ++ok;
          latency[k].push_back(e.wallS);
        } else {
          ++failed;
        }
      }
    });
  }
  for (auto& t : pool) t.join();
  const double elapsed = seconds(t0);
  std::vector<double> all;
  for (const auto& l : latency) all.insert(all.end(), l.begin(), l.end());
  std::printf("| %s | %d | %d | %.1f | %.2f |\n", dataDir.empty() ? "disk" : "tmpfs", ok.load(), failed.load(),
              ok.load() / elapsed, 1e3 * median(all));
  std::fflush(stdout);
  server.stop();
  return ok.load() > 0 && failed.load() == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && !std::strcmp(argv[1], "--quick");
  std::FILE* load = std::fopen("/proc/loadavg", "r");
  char buf[128] = {};
  if (load) {
    if (!std::fgets(buf, sizeof buf, load)) buf[0] = 0;
    std::fclose(load);
  }
  std::printf("# Specula server overhead (%s); load average: %s", quick ? "quick" : "full", buf);
  const int reps = quick ? 2 : 5;
  std::printf("\n## 1024x768 POST /v1/render (1 worker x 2 threads, median of %d)\n\n"
              "overhead = client wall time - the render time the server reports; validate = POST /v1/validate\n"
              "of the same body (HTTP + parse + checks); PNG encode timed in this process; data dir: where the\n"
              "finished job is stored (fsync'd), the test's temporary folder on disk or /dev/shm\n\n", reps);
  std::printf("| spp | data dir | wall s | render s | overhead s | overhead / render | validate s | PNG encode s | PNG bytes |\n");
  std::printf("|---:|---|---:|---:|---:|---:|---:|---:|---:|\n");
  for (int spp : quick ? std::vector<int>{1} : std::vector<int>{1, 16})
    if (int rc = largeRender(reps, spp, {})) return rc;
  if (!quick && std::filesystem::is_directory("/dev/shm")) {  // the same with job storage in memory
    const std::filesystem::path shm = "/dev/shm/specula-bench-" + std::to_string(::getpid());
    std::filesystem::create_directories(shm);
    const int rc = largeRender(reps, 1, shm);
    std::filesystem::remove_all(shm);
    if (rc) return rc;
  }
  std::printf("\n## 64x64 POST /v1/render, 1 spp (--workers 2 --threads 1, 4 concurrent clients)\n\n");
  std::printf("| data dir | requests | failed | req/s | median latency ms |\n|---|---:|---:|---:|---:|\n");
  if (int rc = smallRenders(quick, {})) return rc;
  if (!quick && std::filesystem::is_directory("/dev/shm")) {
    const std::filesystem::path shm = "/dev/shm/specula-bench-small-" + std::to_string(::getpid());
    std::filesystem::create_directories(shm);
    const int rc = smallRenders(quick, shm);
    std::filesystem::remove_all(shm);
    return rc;
  }
  return 0;
}
