#include "server/job_service.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/image/image_io.h"
#include "server/queue_forecast.h"

namespace specula::server {

using api::JobState;

JobService::JobService(ServiceSettings settings, Metrics& metrics)
    : settings_(std::move(settings)), metrics_(metrics), store_(settings_.dataDir) {
  for (StoredJob& s : store_.load()) {
    auto job = std::make_shared<Job>(s.origin, std::move(s.status));
    if (job->origin().idempotencyKey) keys_[*job->origin().idempotencyKey] = job->id();
    jobs_[job->id()] = std::move(job);
  }
  queue_ = std::make_unique<JobQueue>(settings_.workers, settings_.queue,
                                      [this](const std::shared_ptr<Job>& job) { work(job); });
  expiry_ = std::thread([this] { expireLoop(); });
}

JobService::~JobService() { shutdown(0); }

JobService::Submission JobService::submit(SceneSubmission submission, JobOrigin origin) {
  auto job = std::make_shared<Job>(newJobId(), origin, std::move(submission.scene), unixNow());
  // An earlier job with this Idempotency-Key: replayed when the body is the same. Under mutex_.
  const auto earlierLocked = [&]() -> std::optional<std::pair<Admission, std::shared_ptr<Job>>> {
    if (!origin.idempotencyKey) return std::nullopt;
    const auto k = keys_.find(*origin.idempotencyKey);
    if (k == keys_.end()) return std::nullopt;
    const std::shared_ptr<Job>& earlier = jobs_.at(k->second);
    return std::make_pair(sameBody(earlier->origin().digest, origin.digest) ? Admission::Replayed : Admission::KeyReused,
                          earlier);
  };
  {
    std::unique_lock<std::mutex> lock(mutex_);
    if (!accepting_) return {Admission::ShuttingDown, std::nullopt};
    if (auto earlier = earlierLocked()) {
      lock.unlock();
      return {earlier->first, statusOf(*earlier->second)};
    }
  }
  // The marker goes down before a worker can see the job (a crash from here on is "interrupted").
  try {
    store_.markSubmitted(*job);
  } catch (const std::exception& e) {  // disk full, EFBIG, EIO: refuse the job rather than lose it later
    std::fprintf(stderr, "specula serve: cannot record a new job: %s\n", e.what());
    metrics_.countStorageError();
    return {Admission::StorageFailed, std::nullopt, e.what()};
  }
  std::unique_lock<std::mutex> lock(mutex_);
  if (auto earlier = earlierLocked()) {  // another request with this key won the race meanwhile
    store_.remove(job->id());
    lock.unlock();
    return {earlier->first, statusOf(*earlier->second)};
  }
  Admission admission = Admission::Accepted;
  if (!accepting_) admission = Admission::ShuttingDown;
  else if (auto pushed = queue_->push(job); pushed != JobQueue::Push::Accepted)
    admission = pushed == JobQueue::Push::Full ? Admission::QueueFull : Admission::ShuttingDown;
  if (admission != Admission::Accepted) {
    store_.remove(job->id());
    return {admission, std::nullopt};
  }
  jobs_[job->id()] = job;
  if (origin.idempotencyKey) keys_[*origin.idempotencyKey] = job->id();
  lock.unlock();
  return {Admission::Accepted, statusOf(*job)};
}

std::shared_ptr<Job> JobService::find(const std::string& id) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = jobs_.find(id);
  return it == jobs_.end() ? nullptr : it->second;
}

std::vector<api::JobStatus> JobService::list() const {
  std::vector<std::shared_ptr<Job>> jobs;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& [id, job] : jobs_) jobs.push_back(job);
  }
  std::vector<api::JobStatus> out;
  for (const auto& job : jobs) out.push_back(statusOf(*job));
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    return a.createdAt != b.createdAt ? a.createdAt < b.createdAt : a.id < b.id;
  });
  return out;
}

api::JobStatus JobService::statusOf(const Job& job) const {
  api::JobStatus s = job.status();
  if (s.state == JobState::Queued) {
    // The snapshot says queued, but a worker may have taken the job off the queue since (it marks
    // it running a moment later): then it is the next to start, and it starts now. Position 0 is
    // never reported for a queued job (the API's queue_position is >= 1; schemathesis caught it).
    const int position = queue_->position(job);
    s.queuePosition = position > 0 ? position : 1;
    s.queueEtaS = position > 0 ? queueEta(job) : std::optional<double>(0.0);
  }
  return s;
}

std::optional<double> JobService::queueEta(const Job& job) const {
  const std::vector<std::shared_ptr<Job>> ahead = queue_->ahead(job);
  std::vector<api::JobStatus> running;
  double perSample, overhead;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    perSample = secondsPerSample_;
    overhead = jobOverheadS_;
    for (const auto& [id, j] : jobs_)
      if (j->state() == JobState::Running) running.push_back(j->status());
  }
  auto estimate = [perSample](int64_t samples) -> std::optional<double> {
    if (perSample <= 0) return std::nullopt;
    return perSample * double(samples);
  };
  auto whole = [&](int64_t samples) -> std::optional<double> {
    const auto s = estimate(samples);
    return s ? std::optional<double>(*s + overhead) : std::nullopt;
  };
  std::vector<std::optional<double>> runningLeft, aheadS;
  for (const api::JobStatus& r : running)
    runningLeft.push_back(r.progress.etaS ? r.progress.etaS
                                          : estimate(r.progress.samplesPlanned - r.progress.samplesDone));
  for (const auto& j : ahead) aheadS.push_back(whole(j->status().progress.samplesPlanned));
  return queueStartEta(settings_.workers, runningLeft, aheadS);
}

std::optional<api::JobStatus> JobService::status(const std::string& id) const {
  const auto job = find(id);
  if (!job) return std::nullopt;
  return statusOf(*job);
}

JobBackend::Cancel JobService::cancel(const std::string& id, CancelReason why) {
  const auto job = find(id);
  if (!job) return Cancel::NotFound;
  return cancelJob(job, why) ? Cancel::Requested : Cancel::Finished;
}

bool JobService::waitFinished(const std::string& id, std::chrono::milliseconds timeout) const {
  const auto job = find(id);
  return !job || job->waitFinished(timeout);
}

std::optional<JobBackend::Preview> JobService::preview(const std::string& id, ImageFormat format) const {
  const auto job = find(id);
  if (!job) return std::nullopt;
  const auto film = job->film();
  if (!film) return std::nullopt;
  const ImageSettings& is = job->imageSettings();
  return Preview{encodeImage(film->image(), format, is.exposure, is.tonemap), job->status().progress.fraction};
}

bool JobService::cancelJob(const std::shared_ptr<Job>& job, CancelReason why) {
  if (!job->requestCancel(why)) return false;
  // Still waiting: no worker will see it, so it ends here. Running: the renderer stops within a tile.
  if (queue_->remove(*job)) complete(job, canceledOutcome(why));
  return true;
}

void JobService::forgetLocked(const Job& job) {
  jobs_.erase(job.id());
  if (job.origin().idempotencyKey) {
    const auto k = keys_.find(*job.origin().idempotencyKey);
    if (k != keys_.end() && k->second == job.id()) keys_.erase(k);
  }
}

bool JobService::remove(const std::string& id) {
  const auto job = find(id);
  if (!job) return false;
  {
    std::lock_guard<std::mutex> storeLock(storeMutex_);
    std::lock_guard<std::mutex> lock(mutex_);
    forgetLocked(*job);
    store_.remove(job->id());
  }
  cancelJob(job, CancelReason::Client);  // a running one finishes unsaved: complete() sees it is forgotten
  return true;
}

ImageBytes JobService::image(const std::string& id) const {
  const auto job = find(id);
  if (!job) return nullptr;
  if (ImageBytes bytes = job->image()) return bytes;
  const api::JobStatus s = job->status();
  if (s.state != JobState::Succeeded) return nullptr;
  auto bytes = store_.readImage(s.id, s.format);
  return bytes ? std::make_shared<const std::vector<unsigned char>>(std::move(*bytes)) : nullptr;
}

bool JobService::accepting() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return accepting_;
}

int JobService::retryAfterSeconds() const {
  double avg;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    avg = averageJobS_;
  }
  const double wait = avg * double(queue_->waiting() + 1) / double(settings_.workers);
  return int(std::clamp(std::ceil(wait), 1.0, 300.0));
}

Metrics::Gauges JobService::gauges() const {
  Metrics::Gauges g;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& [id, job] : jobs_) ++g.jobs[job->state()];
  }
  g.queueDepth = queue_->waiting();
  g.running = queue_->running();
  g.workers = settings_.workers;
  return g;
}

void JobService::work(const std::shared_ptr<Job>& job) {
  std::optional<SceneDesc> scene = job->start(settings_.run.timeLimitS);
  if (!scene) {  // canceled between leaving the queue and starting
    complete(job, canceledOutcome(job->cancelReason()));
    return;
  }
  JobOutcome outcome = runJob(*job, std::move(*scene), settings_.run,
                              [this](const RenderStats& stats) { metrics_.addRender(stats); });
  complete(job, std::move(outcome));
}

void JobService::complete(const std::shared_ptr<Job>& job, JobOutcome outcome) {
  const ImageBytes image = outcome.image;
  std::optional<std::string> storageError;
  {
    // Saved before it is published: once a client sees a job finished, a crash cannot take it back.
    std::lock_guard<std::mutex> storeLock(storeMutex_);
    const double at = unixNow();
    const std::optional<api::JobStatus> s = job->terminalStatus(outcome, at);
    if (!s) return;  // finished already
    bool forgotten;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      forgotten = !jobs_.count(job->id());
      if (s->startedAt) {
        const double took = at - *s->startedAt;
        averageJobS_ = averageJobS_ == 0 ? took : 0.8 * averageJobS_ + 0.2 * took;
        // A job's cost: a fixed part (building the scene, encoding, saving) and its samples. The
        // cost per sample is weighted by samples (decaying sums): a big job's rate says more than
        // a small one's, whose short first passes cost more per sample.
        if (s->state == JobState::Succeeded && s->result && s->result->samples > 0) {
          const double fixed = std::max(0.0, took - s->result->renderSeconds);
          jobOverheadS_ = recentSamples_ == 0 ? fixed : 0.7 * jobOverheadS_ + 0.3 * fixed;
          recentSamples_ = 0.7 * recentSamples_ + double(s->result->samples);
          recentRenderS_ = 0.7 * recentRenderS_ + s->result->renderSeconds;
          secondsPerSample_ = recentRenderS_ / recentSamples_;
        }
      }
    }
    try {
      if (forgotten) store_.remove(job->id());
      else store_.saveFinished(*s, job->origin(), image);
    } catch (const std::exception& e) {
      // The job stays available from memory and says so; a restart reports it as interrupted.
      std::fprintf(stderr, "specula serve: cannot persist job %s: %s\n", job->id().c_str(), e.what());
      metrics_.countStorageError();
      storageError = e.what();
      job->noteStorageError(e.what());
    }
    job->finish(std::move(outcome), at);
    metrics_.countFinished(s->state);
  }
  if (store_.enabled() && !storageError) job->dropImage();  // served from disk from now on
}

void JobService::expireLoop() {
  const auto interval = std::chrono::duration<double>(std::clamp(settings_.keepFinishedS / 4, 0.2, 60.0));
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stopCv_.wait_for(lock, interval, [&] { return stopping_; })) {
    const double cutoff = unixNow() - settings_.keepFinishedS;
    std::vector<std::shared_ptr<Job>> expired;
    for (const auto& [id, job] : jobs_) {
      const api::JobStatus s = job->status();
      if (s.finishedAt && *s.finishedAt < cutoff) expired.push_back(job);
    }
    lock.unlock();
    for (const auto& job : expired) {
      std::lock_guard<std::mutex> storeLock(storeMutex_);
      std::lock_guard<std::mutex> relock(mutex_);
      forgetLocked(*job);
      store_.remove(job->id());
    }
    lock.lock();
  }
}

void JobService::shutdown(double graceS, const std::function<bool()>& hurry) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!accepting_ && stopping_) return;
    accepting_ = false;
  }
  for (const auto& job : queue_->close()) {
    job->requestCancel(CancelReason::Shutdown);
    complete(job, canceledOutcome(CancelReason::Shutdown));
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::nanoseconds>(
                                                                std::chrono::duration<double>(graceS));
  while (!queue_->waitIdle(std::min(deadline, std::chrono::steady_clock::now() + std::chrono::milliseconds(100)))) {
    if (std::chrono::steady_clock::now() >= deadline || (hurry && hurry())) break;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& [id, job] : jobs_) job->requestCancel(CancelReason::Shutdown);  // no-op when finished
  }
  queue_->join();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  stopCv_.notify_all();
  if (expiry_.joinable()) expiry_.join();
}

}  // namespace specula::server
