#include "server/job.h"

#include <algorithm>
#include <cstdio>
#include <random>

namespace specula::server {

using api::JobState;

JobOutcome canceledOutcome(CancelReason why, double timeLimitS) {
  JobOutcome o;
  o.state = JobState::Canceled;
  switch (why) {
    case CancelReason::TimeLimit: {
      o.state = JobState::Failed;
      char msg[96];
      std::snprintf(msg, sizeof msg, "time limit exceeded (the server allows %g s per job)", timeLimitS);
      o.error = api::JobError{"time_limit", msg};
      break;
    }
    case CancelReason::Shutdown:
      o.error = api::JobError{"shutdown", "the server shut down before the job finished"};
      break;
    case CancelReason::ClientDisconnected:
      o.error = api::JobError{"client_disconnected", "the client of the synchronous render disconnected"};
      break;
    case CancelReason::Client:
    case CancelReason::None:
      o.error = api::JobError{"canceled", "canceled by a client request"};
      break;
  }
  return o;
}

std::string newJobId() {
  // std::random_device reads the kernel's CSPRNG on Linux: ids cannot be guessed from others.
  static std::random_device device;
  static std::mutex mutex;
  std::lock_guard<std::mutex> lock(mutex);
  std::string id;
  for (int i = 0; i < 4; ++i) {
    char part[9];
    std::snprintf(part, sizeof part, "%08x", unsigned(device()));
    id += part;
  }
  return id;
}

bool isJobId(const std::string& text) {
  return text.size() == 32 &&
         std::all_of(text.begin(), text.end(), [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); });
}

double unixNow() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

Job::Job(std::string id, JobOrigin origin, SceneDesc scene, double createdAt)
    : id_(std::move(id)), origin_(std::move(origin)), imageSettings_(scene.image) {
  status_.id = id_;
  status_.width = scene.image.width;
  status_.height = scene.image.height;
  status_.format = scene.image.format;
  status_.progress.samplesPlanned = int64_t(scene.image.width) * scene.image.height * scene.render.spp;
  status_.createdAt = createdAt;
  scene_ = std::move(scene);
}

Job::Job(JobOrigin origin, api::JobStatus finished)
    : id_(finished.id), origin_(std::move(origin)), status_(std::move(finished)) {}

api::JobStatus Job::status() const {
  std::lock_guard<std::mutex> lock(mutex_);
  api::JobStatus s = status_;
  if (s.state == JobState::Running && s.progress.etaS) {
    const double since = std::chrono::duration<double>(std::chrono::steady_clock::now() - lastProgress_).count();
    s.progress.etaS = std::max(0.0, *s.progress.etaS - since);
  }
  return s;
}

JobState Job::state() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return status_.state;
}

bool Job::waitFinished(std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(mutex_);
  return cv_.wait_for(lock, timeout, [&] { return api::isTerminal(status_.state); });
}

std::optional<SceneDesc> Job::start(double serverTimeLimitS) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (status_.state != JobState::Queued || cancel_) return std::nullopt;
  status_.state = JobState::Running;
  status_.startedAt = unixNow();
  status_.queueEtaS.reset();
  double limit = scene_->render.timeLimitS.value_or(0.0);
  if (serverTimeLimitS > 0) limit = limit > 0 ? std::min(limit, serverTimeLimitS) : serverTimeLimitS;
  eta_.emplace(int64_t(status_.width) * status_.height, limit);
  lastProgress_ = std::chrono::steady_clock::now();
  std::optional<SceneDesc> scene = std::move(scene_);
  scene_.reset();
  return scene;
}

void Job::attachFilm(std::shared_ptr<const Film> film) {
  std::lock_guard<std::mutex> lock(mutex_);
  film_ = std::move(film);
}

void Job::progress(const RenderProgress& p) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (status_.state != JobState::Running) return;
  api::JobProgress& q = status_.progress;
  q.samplesDone = std::max(q.samplesDone, p.samplesDone);
  q.samplesPlanned = std::max<int64_t>(p.samplesPlanned, 1);
  q.tilesDone = std::max(q.tilesDone, p.tilesDone);
  q.tilesTotal = p.tilesTotal;
  q.rays = std::max(q.rays, p.rays);
  q.elapsedS = std::max(q.elapsedS, p.elapsedS);
  const RenderForecast f = eta_->update(p);
  q.fraction = std::max(q.fraction, f.fraction);
  q.etaS = f.etaS;
  if (p.estimatedRelError >= 0) q.errorEstimate = p.estimatedRelError;
  lastProgress_ = std::chrono::steady_clock::now();
}

namespace {

void applyOutcome(api::JobStatus& s, const JobOutcome& o, double at) {
  s.state = o.state;
  s.result = o.result;
  s.error = o.error;
  s.finishedAt = at;
  s.queuePosition = 0;
  s.queueEtaS.reset();
  s.progress.etaS.reset();
  if (s.state == JobState::Succeeded) {
    s.progress.fraction = 1.0;
    s.progress.etaS = 0.0;
    if (s.result && s.result->errorEstimate) s.progress.errorEstimate = s.result->errorEstimate;
  }
}

}  // namespace

std::optional<api::JobStatus> Job::terminalStatus(const JobOutcome& outcome, double at) const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (api::isTerminal(status_.state)) return std::nullopt;
  api::JobStatus s = status_;
  applyOutcome(s, outcome, at);
  return s;
}

bool Job::finish(JobOutcome outcome, double at) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (api::isTerminal(status_.state)) return false;
  applyOutcome(status_, outcome, at);
  image_ = std::move(outcome.image);
  film_.reset();
  scene_.reset();
  cv_.notify_all();
  return true;
}

bool Job::requestCancel(CancelReason why) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (api::isTerminal(status_.state)) return false;
  if (cancelReason_ == CancelReason::None) cancelReason_ = why;
  cancel_ = true;
  return true;
}

CancelReason Job::cancelReason() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return cancelReason_;
}

std::shared_ptr<const Film> Job::film() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return film_;
}

ImageBytes Job::image() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return image_;
}

void Job::noteStorageError(std::string why) {
  std::lock_guard<std::mutex> lock(mutex_);
  status_.storageError = std::move(why);
}

void Job::dropImage() {
  std::lock_guard<std::mutex> lock(mutex_);
  image_.reset();
}

}  // namespace specula::server
