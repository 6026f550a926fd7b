#include "server/connection_pool.h"

namespace specula::server {

ConnectionPool::ConnectionPool(size_t warm, size_t max, std::chrono::milliseconds idleExit)
    : warm_(warm), max_(std::max(warm, max)), idleExit_(idleExit) {
  std::lock_guard lock(mutex_);
  for (size_t i = 0; i < warm_; ++i) {
    auto self = workers_.emplace(workers_.end());
    ++live_;
    self->thread = std::thread([this, self] { run(self); });
  }
}

ConnectionPool::~ConnectionPool() { shutdown(); }

bool ConnectionPool::enqueue(std::function<void()> fn) {
  std::lock_guard lock(mutex_);
  if (stopping_) return false;
  reapLocked();
  tasks_.push_back(std::move(fn));
  if (idle_ >= tasks_.size() || live_ >= max_) {
    wake_.notify_one();
    return true;
  }
  auto self = workers_.emplace(workers_.end());
  ++live_;
  self->thread = std::thread([this, self] { run(self); });
  return true;
}

void ConnectionPool::run(std::list<Worker>::iterator self) {
  std::unique_lock lock(mutex_);
  while (true) {
    if (tasks_.empty()) {
      if (stopping_) break;
      ++idle_;
      const bool woken = wake_.wait_for(lock, idleExit_, [this] { return stopping_ || !tasks_.empty(); });
      --idle_;
      if (!woken && live_ > warm_) break;  // idle long enough, and more threads than the warm ones
      continue;
    }
    std::function<void()> task = std::move(tasks_.front());
    tasks_.pop_front();
    lock.unlock();
    task();
    task = nullptr;
    lock.lock();
  }
  --live_;
  self->done = true;
}

void ConnectionPool::reapLocked() {
  for (auto it = workers_.begin(); it != workers_.end();) {
    if (it->done) {
      it->thread.join();
      it = workers_.erase(it);
    } else {
      ++it;
    }
  }
}

void ConnectionPool::shutdown() {
  std::list<Worker> all;
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
    wake_.notify_all();
    all.splice(all.end(), workers_);
  }
  for (Worker& w : all)
    if (w.thread.joinable()) w.thread.join();
}

size_t ConnectionPool::threads() const {
  std::lock_guard lock(mutex_);
  return live_;
}

}  // namespace specula::server
