#include "server/job_queue.h"

#include <algorithm>

namespace specula::server {

JobQueue::JobQueue(int workers, int capacity, Work work)
    : workers_(workers), capacity_(capacity), work_(std::move(work)) {
  for (int i = 0; i < workers_; ++i) threads_.emplace_back([this] { workerLoop(); });
}

JobQueue::~JobQueue() {
  close();
  join();
}

JobQueue::Push JobQueue::push(std::shared_ptr<Job> job) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (closed_) return Push::Closed;
  if (int(waiting_.size()) + running_ >= workers_ + capacity_) return Push::Full;
  waiting_.push_back(std::move(job));
  cv_.notify_all();
  return Push::Accepted;
}

bool JobQueue::remove(const Job& job) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = std::find_if(waiting_.begin(), waiting_.end(), [&](const auto& j) { return j.get() == &job; });
  if (it == waiting_.end()) return false;
  waiting_.erase(it);
  return true;
}

int JobQueue::position(const Job& job) const {
  std::lock_guard<std::mutex> lock(mutex_);
  for (size_t i = 0; i < waiting_.size(); ++i)
    if (waiting_[i].get() == &job) return int(i) + 1;
  return 0;
}

std::vector<std::shared_ptr<Job>> JobQueue::ahead(const Job& job) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = std::find_if(waiting_.begin(), waiting_.end(), [&](const auto& j) { return j.get() == &job; });
  if (it == waiting_.end()) return {};
  return {waiting_.begin(), it};
}

int JobQueue::waiting() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return int(waiting_.size());
}

int JobQueue::running() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return running_;
}

std::vector<std::shared_ptr<Job>> JobQueue::close() {
  std::lock_guard<std::mutex> lock(mutex_);
  closed_ = true;
  std::vector<std::shared_ptr<Job>> left(waiting_.begin(), waiting_.end());
  waiting_.clear();
  cv_.notify_all();
  return left;
}

bool JobQueue::waitIdle(std::chrono::steady_clock::time_point deadline) const {
  std::unique_lock<std::mutex> lock(mutex_);
  return cv_.wait_until(lock, deadline, [&] { return running_ == 0 && waiting_.empty(); });
}

void JobQueue::join() {
  for (auto& t : threads_)
    if (t.joinable()) t.join();
  threads_.clear();
}

void JobQueue::workerLoop() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    cv_.wait(lock, [&] { return closed_ || !waiting_.empty(); });
    if (waiting_.empty()) return;  // closed and drained
    std::shared_ptr<Job> job = std::move(waiting_.front());
    waiting_.pop_front();
    ++running_;
    lock.unlock();
    work_(job);  // never throws: the work function turns every failure into the job's outcome
    job.reset();
    lock.lock();
    --running_;
    cv_.notify_all();
  }
}

}  // namespace specula::server
