// Cluster mode's costs on this machine (docs/cluster.md, "Measured"): replicas of `specula serve
// --cluster` on a throwaway PostgreSQL (tests/support/temp_postgres.h) against one `specula serve`
// on its own, side by side in one run, medians of --runs runs:
//   - the CPU seconds of all replicas for one large frame against one node (and PostgreSQL's);
//   - the wall time of 2 replicas x 1 thread against 1 replica x 2 threads;
//   - recovery after kill -9 of a replica holding a piece: from the kill until its piece is
//     claimed again (about one lease) and until the frame is done, against the same frame unkilled;
//     the work lost (the killed replica's samples in flight);
//   - the piece-commit rate with pieces of one tile of one sample (claim, render, commit: the
//     database's part of a piece at its cheapest).
//   cluster_bench [--runs N] [--spp N] [--lease S]
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <dirent.h>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "server/cluster/db/pg.h"
#include "server/server_process.h"
#include "support/temp_postgres.h"

using namespace specula;
using namespace specula::test;
using Clock = std::chrono::steady_clock;
using nlohmann::json;

namespace {

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

double cpuSecondsOf(pid_t pid) {  // utime + stime from /proc
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t close = stat.rfind(')');
  if (close == std::string::npos) return 0;
  std::istringstream f(stat.substr(close + 2));
  std::string w;
  double utime = 0, stime = 0;
  for (int field = 3; f >> w; ++field) {
    if (field == 14) utime = std::stod(w);
    if (field == 15) {
      stime = std::stod(w);
      break;
    }
  }
  return (utime + stime) / double(sysconf(_SC_CLK_TCK));
}

double postgresCpuSeconds() {  // every process of the postgres user
  double total = 0;
  DIR* d = opendir("/proc");
  while (dirent* e = d ? readdir(d) : nullptr) {
    if (e->d_name[0] < '0' || e->d_name[0] > '9') continue;
    std::ifstream status(std::string("/proc/") + e->d_name + "/status");
    std::string line;
    bool pg = false;
    while (std::getline(status, line))
      if (line.rfind("Name:", 0) == 0 && line.find("postgres") != std::string::npos) pg = true;
    if (pg) total += cpuSecondsOf(pid_t(std::atoi(e->d_name)));
  }
  if (d) closedir(d);
  return total;
}

std::string frame(int spp, int w = 640, int h = 480) {
  std::ifstream in(std::string(SPECULA_SOURCE_DIR) + "/scenes/soft_shadows.json");
  json doc = json::parse(in);
  doc["render"]["spp"] = spp;
  doc["image"]["width"] = w;
  doc["image"]["height"] = h;
  return doc.dump();
}

std::string submit(ServerProcess& s, const std::string& scene) {
  const auto res = s.client()->Post("/v1/jobs", scene, "application/json");
  if (!res || res->status != 202) throw std::runtime_error("submit failed: " + (res ? res->body : std::string("no answer")));
  return json::parse(res->body)["id"];
}

void waitDone(ServerProcess& s, const std::string& id) {
  while (true) {
    const auto res = s.client()->Get("/v1/jobs/" + id);
    if (res && res->status == 200) {
      const std::string state = json::parse(res->body)["state"];
      if (state == "succeeded") return;
      if (state != "queued" && state != "running") throw std::runtime_error("job " + id + " ended " + state);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

struct Cluster {
  std::string url;
  std::vector<std::unique_ptr<ServerProcess>> replicas;
  Cluster(TempPostgres& pg, const std::string& db, int n, const std::vector<std::string>& extra) {
    pg.createDatabase(db);
    url = pg.url(db);
    for (int i = 0; i < n; ++i) {
      std::vector<std::string> args{"--cluster", url};
      args.insert(args.end(), extra.begin(), extra.end());
      replicas.push_back(std::make_unique<ServerProcess>(ServerOptions(args)));
    }
  }
  double cpu() const {
    double t = 0;
    for (const auto& r : replicas)
      if (r->pid() > 0) t += cpuSecondsOf(r->pid());
    return t;
  }
};

}  // namespace

int main(int argc, char** argv) {
  int runs = 3, spp = 16;
  double lease = 3;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--runs")) runs = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--spp")) spp = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--lease")) lease = std::atof(argv[i + 1]);
  }
  if (const std::string why = TempPostgres::unavailableReason(); !why.empty()) {
    std::fprintf(stderr, "cluster_bench: %s\n", why.c_str());
    return 1;
  }
  TempPostgres pg;
  const std::string scene = frame(spp);
  const std::string leaseArg = std::to_string(lease);
  std::printf("frame: soft_shadows 640x480, %d spp; %u hardware threads; %d runs, medians\n", spp,
              std::thread::hardware_concurrency(), runs);

  // 1. CPU seconds: 3 replicas x 1 thread against one node x 1 thread, the same frame.
  {
    std::vector<double> one, three, pgShare, wallOne, wallThree;
    ServerProcess node(ServerOptions({"--threads", "1"}));
    Cluster c(pg, "cpu", 3, {"--threads", "1", "--lease-seconds", leaseArg});
    for (int r = 0; r < runs; ++r) {
      double cpu0 = cpuSecondsOf(node.pid());
      auto t = Clock::now();
      waitDone(node, submit(node, scene));
      wallOne.push_back(since(t));
      one.push_back(cpuSecondsOf(node.pid()) - cpu0);
      cpu0 = c.cpu();
      const double pg0 = postgresCpuSeconds();
      t = Clock::now();
      waitDone(*c.replicas[0], submit(*c.replicas[0], scene));
      wallThree.push_back(since(t));
      three.push_back(c.cpu() - cpu0);
      pgShare.push_back(postgresCpuSeconds() - pg0);
    }
    std::printf("cpu: one node %.2f s, 3 replicas %.2f s (%.3fx); PostgreSQL %.2f s more; wall %.2f s vs %.2f s\n",
                median(one), median(three), median(three) / median(one), median(pgShare), median(wallOne),
                median(wallThree));
  }
  // 2. Wall: 2 replicas x 1 thread against 1 replica x 2 threads.
  {
    Cluster two(pg, "two", 2, {"--threads", "1", "--lease-seconds", leaseArg});
    Cluster wide(pg, "wide", 1, {"--threads", "2", "--lease-seconds", leaseArg});
    std::vector<double> a, b;
    for (int r = 0; r < runs; ++r) {
      auto t = Clock::now();
      waitDone(*two.replicas[0], submit(*two.replicas[0], scene));
      a.push_back(since(t));
      t = Clock::now();
      waitDone(*wide.replicas[0], submit(*wide.replicas[0], scene));
      b.push_back(since(t));
    }
    std::printf("wall: 2 replicas x 1 thread %.2f s, 1 replica x 2 threads %.2f s (%.3fx)\n", median(a), median(b),
                median(a) / median(b));
  }
  // 3. Recovery after kill -9 of the replica holding a piece, against the same frame unkilled.
  {
    std::vector<double> reclaim, total, baseline, lost;
    for (int r = 0; r < runs; ++r) {
      Cluster c(pg, "kill" + std::to_string(r), 2, {"--threads", "1", "--lease-seconds", leaseArg});
      auto t = Clock::now();
      waitDone(*c.replicas[0], submit(*c.replicas[0], scene));
      baseline.push_back(since(t));
      cluster::PgConnection db = cluster::PgConnection::open(c.url, 5);
      t = Clock::now();
      const std::string id = submit(*c.replicas[0], scene);
      // Half way through, the replica that is not replicas[0] dies holding a piece.
      std::this_thread::sleep_for(std::chrono::duration<double>(baseline.back() / 2));
      const pid_t victim = c.replicas[1]->pid();
      const cluster::PgResult held = db.exec(
          "SELECT idx, epoch, samples_done FROM specula_pieces WHERE job_id = $1 AND state = 'running' AND owner LIKE $2",
          {id, "%-" + std::to_string(victim) + "-%"});
      const auto killedAt = Clock::now();
      c.replicas[1]->kill9();
      if (held.rows() == 0) {
        std::printf("recovery run %d: the victim held no piece at the kill; run skipped\n", r);
        waitDone(*c.replicas[0], id);
        continue;
      }
      lost.push_back(double(held.int64(0, 2)));
      while (db.exec("SELECT epoch FROM specula_pieces WHERE job_id = $1 AND idx = $2", {id, held.int64(0, 0)})
                 .int64(0, 0) == held.int64(0, 1))
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      reclaim.push_back(since(killedAt));
      waitDone(*c.replicas[0], id);
      total.push_back(since(t));
    }
    const double piece = 640.0 * 480 * spp / 5;  // samples of one piece at the default 65536 pixels
    std::printf("recovery: piece reclaimed %.2f s after the kill (lease %.1f s); frame %.2f s against %.2f s unkilled;"
                " lost %.0f samples in flight (%.0f%% of a piece)\n",
                median(reclaim), lease, median(total), median(baseline), median(lost), 100 * median(lost) / piece);
  }
  // 4. Piece-commit rate: a frame of 1-tile pieces of 1 sample, 3 replicas.
  {
    Cluster c(pg, "rate", 3, {"--threads", "1", "--piece-pixels", "256", "--lease-seconds", leaseArg});
    const std::string tiny = frame(1, 512, 512);  // 1024 pieces
    std::vector<double> rates, pgCpu;
    for (int r = 0; r < runs; ++r) {
      const double pg0 = postgresCpuSeconds();
      const auto t = Clock::now();
      waitDone(*c.replicas[0], submit(*c.replicas[0], tiny));
      rates.push_back(1024 / since(t));
      pgCpu.push_back((postgresCpuSeconds() - pg0) / since(t));
    }
    std::printf("commit rate: %.0f pieces/s with 3 replicas (1024 one-tile pieces of 1 spp); PostgreSQL busy %.0f%% of one core\n",
                median(rates), 100 * median(pgCpu));
  }
  return 0;
}
