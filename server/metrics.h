#pragma once
// Counters and histograms for GET /metrics in the Prometheus text format (version 0.0.4). Gauges
// that describe the present (jobs by state, queue depth) are read from the job service at scrape
// time, the process_* ones from /proc (server/process_stats.h).
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "api/job_status.h"
#include "core/render/renderer.h"
#include "server/histogram.h"

namespace specula::server {

class Metrics {
 public:
  // A cluster replica's own counts (server/cluster/cluster_counters.h).
  struct ClusterFigures {
    uint64_t claimed = 0, retried = 0, leaseExpiries = 0, committed = 0, refusedStale = 0, merged = 0,
             databaseErrors = 0;
    bool databaseReady = false;
  };
  struct Gauges {
    std::map<api::JobState, int> jobs;  // jobs held, by state (a cluster: in the whole cluster)
    int queueDepth = 0;                 // waiting for a worker
    int running = 0;                    // a cluster replica: pieces in flight here
    int workers = 0;
    std::optional<ClusterFigures> cluster;  // cluster mode only
  };

  // route: the pattern, e.g. /v1/jobs/{id}; seconds: from routing to the response written.
  void countRequest(const std::string& route, const std::string& method, int status, double seconds);
  void addRender(const RenderStats& stats);  // one finished render
  void countFinished(api::JobState state);
  void countStorageError();  // a write to --data-dir failed
  std::string exposition(const Gauges& gauges) const;

  static const std::vector<double>& requestBuckets();  // seconds, 0.5 ms .. 60 s
  static const std::vector<double>& renderBuckets();   // seconds, 10 ms .. 1 h

 private:
  mutable std::mutex mutex_;
  std::map<std::tuple<std::string, std::string, int>, uint64_t> requests_;  // route, method, status
  std::map<std::pair<std::string, std::string>, Histogram> requestSeconds_;  // route, method
  Histogram renderDurations_{renderBuckets()};
  std::map<api::JobState, uint64_t> finished_;
  double renderSeconds_ = 0;
  uint64_t rays_ = 0;
  uint64_t storageErrors_ = 0;
};

}  // namespace specula::server
