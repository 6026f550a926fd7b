#pragma once
// Counters for GET /metrics in the Prometheus text format (version 0.0.4). Gauges that describe
// the present (jobs by state, queue depth) are read from the job service at scrape time.
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <utility>

#include "api/job_status.h"
#include "core/render/renderer.h"

namespace specula::server {

class Metrics {
 public:
  struct Gauges {
    std::map<api::JobState, int> jobs;  // jobs held, by state
    int queueDepth = 0;                 // waiting for a worker
    int running = 0;
    int workers = 0;
  };

  void countRequest(const std::string& route, int status);  // route: the pattern, e.g. /v1/jobs/{id}
  void addRender(const RenderStats& stats);
  void countFinished(api::JobState state);
  void countStorageError();  // a write to --data-dir failed
  std::string exposition(const Gauges& gauges) const;

 private:
  mutable std::mutex mutex_;
  std::map<std::pair<std::string, int>, uint64_t> requests_;
  std::map<api::JobState, uint64_t> finished_;
  double renderSeconds_ = 0;
  uint64_t rays_ = 0;
  uint64_t storageErrors_ = 0;
};

}  // namespace specula::server
