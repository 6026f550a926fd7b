#pragma once
// What the HTTP routes need of wherever the jobs live, by job id: admission, status, listing,
// cancel, removal, the finished image, the partial preview, waiting for the end, the numbers for
// Retry-After and /metrics, and readiness. Two implementations: JobService (one process, jobs in
// memory and in --data-dir) and the cluster's (every replica sharing one PostgreSQL). The routes
// never know which one serves them.
#include <chrono>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "api/job_status.h"
#include "server/job.h"
#include "server/metrics.h"

namespace specula::server {

// A scene as a request brought it: parsed and checked (the process that accepts it resolves its
// files), with the body it came from (the cluster stores the text; other replicas parse it again).
struct SceneSubmission {
  SceneDesc scene;
  std::string body;
  // The files the scene names, as read when it was parsed: relative path -> bytes.
  std::vector<std::pair<std::string, std::vector<unsigned char>>> assets;
};

// Thrown by a backend call when the backend cannot serve now (the cluster's database is out of
// reach); the routes answer 503 storage-unavailable with the message.
class BackendUnavailable : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class JobBackend {
 public:
  enum class Admission { Accepted, Replayed, KeyReused, QueueFull, ShuttingDown, StorageFailed };
  struct Submission {
    Admission admission;
    std::optional<api::JobStatus> job;  // the new job, or the earlier one for Replayed / KeyReused
    std::string storageError = {};      // StorageFailed: why the job could not be recorded
  };
  enum class Cancel { NotFound, Finished, Requested };
  struct Preview {
    std::vector<unsigned char> bytes;
    double progress = 0;  // fraction of the job's samples in it
  };

  virtual ~JobBackend() = default;

  virtual Submission submit(SceneSubmission scene, JobOrigin origin) = 0;
  // The status with the queue's fields filled in (position, when it is expected to start).
  virtual std::optional<api::JobStatus> status(const std::string& id) const = 0;
  virtual std::vector<api::JobStatus> list() const = 0;  // oldest first
  // Requested: a queued job is canceled at once, a running one stops within a tile's work.
  virtual Cancel cancel(const std::string& id, CancelReason why) = 0;
  virtual bool remove(const std::string& id) = 0;  // cancel if needed, forget, delete its data; false: no such job
  virtual ImageBytes image(const std::string& id) const = 0;  // the finished image; null if none
  // The running job's current estimate encoded as `format`; nullopt when there is none yet.
  virtual std::optional<Preview> preview(const std::string& id, ImageFormat format) const = 0;
  // Blocks until the job is finished, gone, or `timeout` has passed; true if finished or gone.
  virtual bool waitFinished(const std::string& id, std::chrono::milliseconds timeout) const = 0;

  virtual bool accepting() const = 0;
  // Whether the backend can serve requests now (the cluster: its database answers); `why` says
  // what is wrong when not.
  virtual bool ready(std::string& why) const = 0;
  virtual int retryAfterSeconds() const = 0;  // a guess at when the queue has room again
  virtual Metrics::Gauges gauges() const = 0;

  // Refuse new jobs, let the running ones finish until `graceS` has passed (or `hurry()` says
  // so), then stop; what happens to unfinished jobs is each implementation's to say.
  virtual void shutdown(double graceS, const std::function<bool()>& hurry = nullptr) = 0;
};

}  // namespace specula::server
