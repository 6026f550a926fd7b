#pragma once
// One render job: its scene until a worker takes it, its state machine
// (queued -> running -> succeeded | failed | canceled, or queued -> canceled), monotone progress,
// the film of the running render (for previews) and, once finished, the encoded image.
// Thread-safe: HTTP threads read and cancel, one worker drives it.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "api/job_status.h"
#include "server/body_digest.h"
#include "core/render/film.h"
#include "core/render/render_eta.h"
#include "core/render/renderer.h"
#include "core/scene/scene_desc.h"

namespace specula::server {

using ImageBytes = std::shared_ptr<const std::vector<unsigned char>>;

enum class CancelReason { None, Client, ClientDisconnected, Shutdown, TimeLimit };

// How a job ended, as the worker (or a cancel of a queued job) reports it.
struct JobOutcome {
  api::JobState state = api::JobState::Failed;
  std::optional<api::JobResult> result;
  std::optional<api::JobError> error;
  ImageBytes image;  // when succeeded
};
JobOutcome canceledOutcome(CancelReason why, double timeLimitS = 0);

// Who submitted it, for Idempotency-Key replays (the digest is of the request body).
struct JobOrigin {
  std::optional<std::string> idempotencyKey;
  BodyDigest digest;
};

std::string newJobId();                      // 128 random bits as 32 lowercase hex digits
bool isJobId(const std::string& text);       // the shape newJobId makes
double unixNow();

class Job {
 public:
  Job(std::string id, JobOrigin origin, SceneDesc scene, double createdAt);  // queued
  Job(JobOrigin origin, api::JobStatus finished);                            // reloaded, terminal

  const std::string& id() const { return id_; }
  const JobOrigin& origin() const { return origin_; }
  const ImageSettings& imageSettings() const { return imageSettings_; }  // how previews are encoded
  // Snapshot; queuePosition and queueEtaS are the queue's to fill. A running job's ETA counts
  // down from its last progress report to now.
  api::JobStatus status() const;
  api::JobState state() const;
  // Blocks until the job is finished or `timeout` has passed; true if finished.
  bool waitFinished(std::chrono::milliseconds timeout) const;

  // Worker side. start() moves queued -> running and hands over the scene; nullopt when a cancel
  // came first (the worker then finishes the job as canceled). serverTimeLimitS: the server's
  // --job-time-limit (0: none), which ends the job as surely as the scene's own time_limit_s.
  std::optional<SceneDesc> start(double serverTimeLimitS = 0);
  void attachFilm(std::shared_ptr<const Film> film);
  void progress(const RenderProgress& p);
  // The status finish(outcome, at) would publish; nullopt when the job has already finished.
  // The service saves it to disk first, so a state a client has seen survives a crash.
  std::optional<api::JobStatus> terminalStatus(const JobOutcome& outcome, double at) const;
  // Any -> terminal, once (later calls are ignored and return false).
  bool finish(JobOutcome outcome, double at = unixNow());

  // Client side. Returns false when the job had already finished; the first reason wins.
  bool requestCancel(CancelReason why);
  CancelReason cancelReason() const;
  const std::atomic<bool>* cancelFlag() const { return &cancel_; }
  std::shared_ptr<const Film> film() const;  // while running
  ImageBytes image() const;                  // when succeeded and kept in memory
  void dropImage();                          // once persisted, the store serves it
  void noteStorageError(std::string why);    // finished, but could not be persisted

 private:
  const std::string id_;
  const JobOrigin origin_;
  const ImageSettings imageSettings_;  // default for a reloaded job (it has no preview)
  mutable std::mutex mutex_;
  mutable std::condition_variable cv_;  // signalled when the job finishes
  api::JobStatus status_;
  std::optional<SceneDesc> scene_;
  std::optional<RenderEta> eta_;                             // while running
  std::chrono::steady_clock::time_point lastProgress_;      // when progress() last ran
  std::shared_ptr<const Film> film_;
  ImageBytes image_;
  std::atomic<bool> cancel_{false};
  CancelReason cancelReason_ = CancelReason::None;
};

}  // namespace specula::server
