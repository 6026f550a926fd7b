#pragma once
// The bounded job queue and its worker pool. At most `workers + capacity` jobs are admitted
// (running or waiting), so a burst is refused up front with 429 instead of piling up.
// Workers take jobs in arrival order and hand each to `work`.
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "server/job.h"

namespace specula::server {

class JobQueue {
 public:
  using Work = std::function<void(const std::shared_ptr<Job>&)>;
  enum class Push { Accepted, Full, Closed };

  JobQueue(int workers, int capacity, Work work);
  ~JobQueue();  // close() + join()
  JobQueue(const JobQueue&) = delete;
  JobQueue& operator=(const JobQueue&) = delete;

  Push push(std::shared_ptr<Job> job);
  bool remove(const Job& job);            // true: it was waiting and is now out of the queue
  int position(const Job& job) const;     // 1 = next to start; 0 = not waiting
  std::vector<std::shared_ptr<Job>> ahead(const Job& job) const;  // the jobs waiting before it, in order
  int waiting() const;
  int running() const;
  // Stop admitting; the waiting jobs are taken out and returned (the caller finishes them).
  std::vector<std::shared_ptr<Job>> close();
  // Wait until no job is running, at most until `deadline`; true if none is.
  bool waitIdle(std::chrono::steady_clock::time_point deadline) const;
  void join();  // after close(): wait for the workers to exit

 private:
  void workerLoop();

  const int workers_, capacity_;
  const Work work_;
  mutable std::mutex mutex_;
  mutable std::condition_variable cv_;
  std::deque<std::shared_ptr<Job>> waiting_;
  int running_ = 0;
  bool closed_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace specula::server
