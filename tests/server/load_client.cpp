#include "server/load_client.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include <httplib.h>
#include <nlohmann/json.hpp>

#include "core/image/image_io.h"
#include "server/server_process.h"

namespace specula::test {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr int kScenes = 3;

// Scene k: a sphere over a plane under an area light, each k with its own colours and placement,
// so the three images differ and a mix-up between jobs shows.
std::string loadScene(int k, int size, int spp) {
  return json{{"image", {{"width", size}, {"height", size}}},
              {"render", {{"spp", spp}, {"light_samples", 4}}},
              {"camera", {{"position", {0, 1, 5}}, {"look_at", {0, 0.5, 0}}, {"fov_deg", 40}}},
              {"background", 0.05 + 0.1 * k},
              {"objects",
               {{{"type", "plane"}, {"point", {0, -1, 0}}, {"normal", {0, 1, 0}}, {"material", {{"color", 0.6}}}},
                {{"type", "sphere"},
                 {"center", {0.4 * (k - 1), 0, 0}},
                 {"radius", 0.8 + 0.1 * k},
                 {"material", {{"color", {0.8, 0.3 + 0.2 * k, 0.2}}}}}}},
              {"lights",
               {{{"type", "area"},
                 {"corner", {-1, 3, -1}},
                 {"edge_u", {2, 0, 0}},
                 {"edge_v", {0, 0, 2}},
                 {"radiance", 4},
                 {"visible", false}}}}}
      .dump();
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, size_t(q * double(v.size())))];
}

// kB from a "Name:   1234 kB" line of /proc/PID/status; -1 if the process is gone.
double procStatusMb(pid_t pid, const std::string& name) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(name + ":", 0) == 0) return std::stod(line.substr(name.size() + 1)) / 1024.0;
  return -1;
}

double ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

struct Tracked {
  std::string id;
  int scene;
  Clock::time_point sent;
  bool cancelAccepted = false;  // POST .../cancel answered 202
  std::string finalState;
};

// Shared by the client threads. `outstanding` is an upper bound of the jobs the server holds:
// accepted jobs not yet seen finished, plus POSTs whose answer has not arrived. Each POST in
// flight remembers the largest value it saw, so a 429 can be checked against the queue bound.
class LoadState {
 public:
  explicit LoadState(const LoadSettings& s) : settings(s) {}
  const LoadSettings& settings;
  std::vector<std::string> expectedBytes;  // per scene

  int beginPost() {
    std::lock_guard<std::mutex> lock(mutex_);
    ++outstanding_;
    for (auto& [slot, seen] : flights_) seen = std::max(seen, outstanding_);
    flights_[nextSlot_] = outstanding_;
    return nextSlot_++;
  }
  int endPost(int slot, bool accepted) {  // the largest `outstanding` seen while it flew
    std::lock_guard<std::mutex> lock(mutex_);
    const int seen = flights_.at(slot);
    flights_.erase(slot);
    if (!accepted) --outstanding_;
    return seen;
  }
  void finished() {
    std::lock_guard<std::mutex> lock(mutex_);
    --outstanding_;
  }
  void violation(const std::string& what) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (violations_.size() < 50) violations_.push_back(what);
  }
  bool newId(const std::string& id) {
    std::lock_guard<std::mutex> lock(mutex_);
    return ids_.insert(id).second;
  }
  void record(const Tracked& t, double submitMs, double endToEndMs) {
    std::lock_guard<std::mutex> lock(mutex_);
    done_.push_back(t);
    submitMs_.push_back(submitMs);
    if (endToEndMs >= 0) endToEndMs_.push_back(endToEndMs);
  }
  void count429() { rejected_++; }
  void countCancel() { cancels_++; }

  std::vector<std::string> violations_;
  std::vector<Tracked> done_;
  std::vector<double> submitMs_, endToEndMs_;
  std::atomic<int> rejected_{0}, cancels_{0};

 private:
  std::mutex mutex_;
  int outstanding_ = 0;
  int nextSlot_ = 0;
  std::map<int, int> flights_;
  std::set<std::string> ids_;
};

// One connection: keeps up to inFlightPerConnection jobs outstanding until the deadline, polls
// them round robin, cancels some, fetches and checks every finished image.
void clientLoop(LoadState& st, int port, int index, Clock::time_point deadline) {
  const LoadSettings& s = st.settings;
  httplib::Client c("127.0.0.1", port);
  c.set_keep_alive(true);
  c.set_read_timeout(std::chrono::seconds(60));
  std::mt19937 rng(1234 + index);
  std::uniform_real_distribution<double> unit(0, 1);
  std::vector<std::string> scenes;
  for (int k = 0; k < kScenes; ++k) scenes.push_back(loadScene(k, s.size, s.spp));
  const int capacity = s.workers + s.queue;

  struct Mine {
    Tracked t;
    double submitMs;
  };
  std::vector<Mine> mine;
  size_t next = 0;
  while (true) {
    const bool submitting = Clock::now() < deadline;
    if (!submitting && mine.empty()) break;
    if (submitting && int(mine.size()) < s.inFlightPerConnection) {
      const int k = int(rng() % kScenes);
      const int slot = st.beginPost();
      const auto sent = Clock::now();
      const auto res = c.Post("/v1/jobs", scenes[k], "application/json");
      const auto answered = Clock::now();
      const bool accepted = res && res->status == 202;
      const int seen = st.endPost(slot, accepted);
      if (!res) {
        st.violation("POST /v1/jobs failed: " + httplib::to_string(res.error()));
        continue;
      }
      if (res->status == 429) {
        st.count429();
        const std::string retry = res->get_header_value("Retry-After");
        if (retry.empty() || retry.find_first_not_of("0123456789") != std::string::npos || std::stoi(retry) < 1)
          st.violation("429 without a valid Retry-After: \"" + retry + "\"");
        // The server's bound counts a worker as busy until it has saved its job, a little after
        // the job shows finished: up to `workers` fewer jobs than the bound may be visible.
        if (seen - 1 < capacity - s.workers)
          st.violation("429 while at most " + std::to_string(seen - 1) + " jobs were outstanding (bound " +
                       std::to_string(capacity) + ")");
        std::this_thread::sleep_for(std::chrono::milliseconds(10));  // a load client does not wait Retry-After out
        continue;
      }
      if (!accepted) {
        st.violation("POST /v1/jobs answered " + std::to_string(res->status) + ": " + res->body.substr(0, 200));
        continue;
      }
      const json body = json::parse(res->body, nullptr, false);
      const std::string id = body.is_object() ? body.value("id", "") : "";
      if (id.empty() || !st.newId(id)) {
        st.violation("202 with a missing or repeated job id \"" + id + "\"");
        st.finished();
        continue;
      }
      Mine m{{id, k, sent, false, ""}, ms(answered - sent)};
      if (unit(rng) < s.cancelFraction) {
        st.countCancel();
        const auto cr = c.Post("/v1/jobs/" + id + "/cancel");
        if (cr && cr->status == 202) m.t.cancelAccepted = true;
        else if (!cr || cr->status != 409)
          st.violation("cancel of " + id + " answered " + (cr ? std::to_string(cr->status) : httplib::to_string(cr.error())));
      }
      mine.push_back(std::move(m));
      continue;
    }
    // Poll the next outstanding job.
    next %= mine.size();
    Mine& m = mine[next];
    const auto res = c.Get("/v1/jobs/" + m.t.id);
    if (!res || res->status != 200) {
      st.violation("GET /v1/jobs/" + m.t.id + " answered " + (res ? std::to_string(res->status) : httplib::to_string(res.error())));
      st.finished();
      mine.erase(mine.begin() + long(next));
      continue;
    }
    const json status = json::parse(res->body, nullptr, false);
    const std::string state = status.is_object() ? status.value("state", "") : "";
    if (state == "queued" || state == "running") {
      ++next;
      if (next >= mine.size()) std::this_thread::sleep_for(std::chrono::milliseconds(2));
      continue;
    }
    m.t.finalState = state;
    double endToEnd = -1;
    if (state == "succeeded") {
      const auto image = c.Get("/v1/jobs/" + m.t.id + "/image");
      if (!image || image->status != 200) st.violation("image of " + m.t.id + " not served");
      else if (image->body != st.expectedBytes[size_t(m.t.scene)])
        st.violation("image of " + m.t.id + " (scene " + std::to_string(m.t.scene) + ") differs from the reference");
      endToEnd = ms(Clock::now() - m.t.sent);
    } else if (!(state == "canceled" && m.t.cancelAccepted)) {
      st.violation("job " + m.t.id + " ended " + state + (m.t.cancelAccepted ? " after a cancel" : " without a cancel") +
                   ": " + status.dump().substr(0, 300));
    }
    st.record(m.t, m.submitMs, endToEnd);
    st.finished();
    mine.erase(mine.begin() + long(next));
  }
}

}  // namespace

std::string LoadReport::summary() const {
  char buf[1024];
  std::snprintf(buf, sizeof buf,
                "%d jobs accepted (%d succeeded, %d canceled, %d failed), %d cancel requests, %d x 429 in %.1f s: "
                "%.1f jobs/s; submit p50 %.1f ms p99 %.1f ms; end to end p50 %.1f ms p99 %.1f ms; "
                "server RSS %.1f MiB at start, peak %.1f MiB, %.1f MiB at end; %zu violations",
                accepted, succeeded, canceled, failed, cancelRequests, rejected429, seconds, jobsPerS, submitP50Ms,
                submitP99Ms, endToEndP50Ms, endToEndP99Ms, startRssMb, peakRssMb, endRssMb, violations.size());
  return buf;
}

LoadReport runLoad(const LoadSettings& s) {
  LoadReport report;
  ServerProcess server({{"--workers", std::to_string(s.workers), "--queue", std::to_string(s.queue), "--http-threads",
                         std::to_string(s.connections + 8)}});
  LoadState st(s);
  auto violation = [&](const std::string& v) { report.violations.push_back(v); };

  // The expected images: each scene once through the CLI (pixels) and once through the server
  // (bytes; the pixels must be the CLI's).
  const TempDir scratch("load");
  auto c = server.client(std::chrono::seconds(60));
  for (int k = 0; k < kScenes; ++k) {
    const std::string scene = loadScene(k, s.size, s.spp);
    const auto file = scratch.path() / ("scene" + std::to_string(k) + ".json");
    const auto png = scratch.path() / ("scene" + std::to_string(k) + ".png");
    std::ofstream(file) << scene;
    const CommandResult cli = runSpecula({"render", file.string(), "-o", png.string(), "--threads", "1", "--quiet"});
    const auto res = c->Post("/v1/render", scene, "application/json");
    if (cli.code != 0 || !res || res->status != 200) {
      violation("reference render of scene " + std::to_string(k) + " failed: " + cli.output);
      return report;
    }
    if (decodeImageFile(png.string()).rgb != decodeImageMemory({res->body.begin(), res->body.end()}).rgb)
      violation("scene " + std::to_string(k) + ": the server's image differs from the CLI's");
    for (const std::string& other : st.expectedBytes)
      if (other == res->body) violation("two reference scenes render the same image");
    st.expectedBytes.push_back(res->body);
  }
  const int referenceJobs = kScenes;

  // Memory: sampled every 50 ms; the peak is the kernel's high-water mark.
  const pid_t pid = server.pid();
  report.startRssMb = procStatusMb(pid, "VmRSS");
  std::atomic<bool> running{true};
  std::thread sampler([&] {
    while (running) {
      if (procStatusMb(pid, "VmRSS") < 0) {
        violation("the server process is gone:\n" + server.log());
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });

  const auto start = Clock::now();
  const auto deadline = start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s.seconds));
  std::vector<std::thread> clients;
  for (int i = 0; i < s.connections; ++i)
    clients.emplace_back([&st, &server, i, deadline] { clientLoop(st, server.port(), i, deadline); });
  for (auto& t : clients) t.join();
  report.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  report.peakRssMb = procStatusMb(pid, "VmHWM");
  report.endRssMb = procStatusMb(pid, "VmRSS");
  running = false;
  sampler.join();

  for (const Tracked& t : st.done_) {
    ++report.accepted;
    if (t.finalState == "succeeded") ++report.succeeded;
    else if (t.finalState == "canceled") ++report.canceled;
    else ++report.failed;
  }
  report.rejected429 = st.rejected_;
  report.cancelRequests = st.cancels_;
  report.jobsPerS = report.seconds > 0 ? report.accepted / report.seconds : 0;
  report.submitP50Ms = percentile(st.submitMs_, 0.5);
  report.submitP99Ms = percentile(st.submitMs_, 0.99);
  report.endToEndP50Ms = percentile(st.endToEndMs_, 0.5);
  report.endToEndP99Ms = percentile(st.endToEndMs_, 0.99);
  report.violations.insert(report.violations.end(), st.violations_.begin(), st.violations_.end());

  // Nothing lost, nothing made up: the server lists every accepted job once, in the state the
  // client saw, and nothing else besides the reference renders.
  const auto list = c->Get("/v1/jobs");
  const json jobs = list && list->status == 200 ? json::parse(list->body, nullptr, false)["jobs"] : json();
  if (!jobs.is_array()) {
    violation("GET /v1/jobs failed");
  } else {
    std::map<std::string, std::string> listed;
    for (const json& j : jobs)
      if (!listed.emplace(j.value("id", ""), j.value("state", "")).second)
        violation("job " + j.value("id", "") + " is listed twice");
    for (const Tracked& t : st.done_) {
      const auto it = listed.find(t.id);
      if (it == listed.end()) violation("accepted job " + t.id + " is not listed");
      else if (it->second != t.finalState) violation("job " + t.id + " listed " + it->second + ", seen " + t.finalState);
    }
    if (listed.size() != st.done_.size() + size_t(referenceJobs))
      violation("the server lists " + std::to_string(listed.size()) + " jobs, the clients had " +
                std::to_string(st.done_.size()) + " accepted (+" + std::to_string(referenceJobs) + " references)");
  }
  if (s.rssLimitMb > 0 && report.peakRssMb > s.rssLimitMb)
    violation("peak RSS " + std::to_string(report.peakRssMb) + " MiB over the bound " + std::to_string(s.rssLimitMb));
  if (const int code = server.stop(); code != 0) violation("the server exited with " + std::to_string(code) + ":\n" + server.log());
  return report;
}

}  // namespace specula::test
