#pragma once
// The jobs of one server: admission (queue bound, Idempotency-Key replays, shutdown), lookup,
// cancel, removal, expiry of finished jobs after keepFinishedS, persistence through the store,
// and the graceful drain on SIGTERM. HTTP handlers call this; workers render.
#include <condition_variable>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "server/job.h"
#include "server/job_queue.h"
#include "server/job_runner.h"
#include "server/job_store.h"
#include "server/metrics.h"

namespace specula::server {

struct ServiceSettings {
  int workers = 1;
  int queue = 16;
  RunSettings run;
  double keepFinishedS = 86400;
  std::filesystem::path dataDir;
};

class JobService {
 public:
  enum class Admission { Accepted, Replayed, KeyReused, QueueFull, ShuttingDown, StorageFailed };
  struct Submission {
    Admission admission;
    std::shared_ptr<Job> job;  // the new job, or the earlier one for Replayed / KeyReused
    std::string storageError = {};  // StorageFailed: why the job could not be recorded
  };

  JobService(ServiceSettings settings, Metrics& metrics);  // reloads stored jobs; throws if the store fails
  ~JobService();

  Submission submit(SceneDesc scene, JobOrigin origin);
  std::shared_ptr<Job> find(const std::string& id) const;
  std::vector<api::JobStatus> list() const;  // oldest first
  // With the queue position and, for a queued job, when it is expected to start (queue_forecast.h:
  // the running jobs' ETAs, and for the jobs ahead their planned samples at the cost per sample of
  // the jobs finished lately, plus their fixed cost).
  api::JobStatus status(const Job& job) const;
  bool cancel(const std::shared_ptr<Job>& job, CancelReason why);  // false: it had already finished
  void remove(const std::shared_ptr<Job>& job);  // cancel if needed, forget, delete its files
  ImageBytes image(const Job& job) const;  // the finished image (memory or store); null if none
  bool accepting() const;
  int retryAfterSeconds() const;  // a guess at when the queue has room again
  Metrics::Gauges gauges() const;

  // Refuse new jobs, cancel the waiting ones, let the running ones finish until `graceS` has
  // passed (or `hurry()` says so), cancel what is left, stop the workers.
  void shutdown(double graceS, const std::function<bool()>& hurry = nullptr);

 private:
  void work(const std::shared_ptr<Job>& job);
  void complete(const std::shared_ptr<Job>& job, JobOutcome outcome);
  void forgetLocked(const Job& job);  // under mutex_
  std::optional<double> queueEta(const Job& job) const;
  void expireLoop();

  const ServiceSettings settings_;
  Metrics& metrics_;
  JobStore store_;
  std::mutex storeMutex_;  // orders a finishing job's save against its removal
  mutable std::mutex mutex_;
  std::map<std::string, std::shared_ptr<Job>> jobs_;
  std::map<std::string, std::string> keys_;  // Idempotency-Key -> job id
  bool accepting_ = true;
  double averageJobS_ = 0;
  // Of the jobs finished lately (0: none yet): render seconds per sample (from decaying sums of
  // samples and render seconds), and the seconds of a job that are not rendering (moving average).
  double secondsPerSample_ = 0, jobOverheadS_ = 0;
  double recentSamples_ = 0, recentRenderS_ = 0;
  std::condition_variable stopCv_;
  bool stopping_ = false;
  std::unique_ptr<JobQueue> queue_;  // last: its workers use everything above
  std::thread expiry_;
};

}  // namespace specula::server
