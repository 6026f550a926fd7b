#pragma once
// The jobs of one server process (the default, no database): admission (queue bound,
// Idempotency-Key replays, shutdown), lookup, cancel, removal, expiry of finished jobs after
// keepFinishedS, persistence through the store, and the graceful drain on SIGTERM. HTTP handlers
// call it through JobBackend; workers render.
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
#include "server/job_backend.h"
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

class JobService : public JobBackend {
 public:
  JobService(ServiceSettings settings, Metrics& metrics);  // reloads stored jobs; throws if the store fails
  ~JobService() override;

  // JobBackend
  Submission submit(SceneSubmission scene, JobOrigin origin) override;
  std::optional<api::JobStatus> status(const std::string& id) const override;
  std::vector<api::JobStatus> list() const override;
  Cancel cancel(const std::string& id, CancelReason why) override;
  bool remove(const std::string& id) override;
  ImageBytes image(const std::string& id) const override;
  std::optional<Preview> preview(const std::string& id, ImageFormat format) const override;
  bool waitFinished(const std::string& id, std::chrono::milliseconds timeout) const override;
  bool accepting() const override;
  bool ready(std::string&) const override { return true; }
  int retryAfterSeconds() const override;
  Metrics::Gauges gauges() const override;
  // Cancels the waiting jobs at once, lets the running ones finish within the grace, cancels the
  // rest; all of them end as canceled with reason "shutdown".
  void shutdown(double graceS, const std::function<bool()>& hurry = nullptr) override;

  private:
  std::shared_ptr<Job> find(const std::string& id) const;
  // With the queue position and, for a queued job, when it is expected to start (queue_forecast.h:
  // the running jobs' ETAs, and for the jobs ahead their planned samples at the cost per sample of
  // the jobs finished lately, plus their fixed cost).
  api::JobStatus statusOf(const Job& job) const;
  bool cancelJob(const std::shared_ptr<Job>& job, CancelReason why);  // false: it had already finished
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
