#pragma once
// The threads that serve connections: `warm` of them always, more started when every thread is
// busy (up to `max`), and those above `warm` end after a while idle. A connection that waits
// (a slow client, an SSE stream, a synchronous render) holds a thread, so a fixed pool would let
// a few dozen slow clients stall everyone; here they hold their own threads, and the server's
// connection bound (server/guarded_server.h) is what limits them.
#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <list>
#include <mutex>
#include <thread>

#include <httplib.h>

namespace specula::server {

class ConnectionPool final : public httplib::TaskQueue {
 public:
  ConnectionPool(size_t warm, size_t max, std::chrono::milliseconds idleExit = std::chrono::seconds(30));
  ~ConnectionPool() override;

  bool enqueue(std::function<void()> fn) override;
  // Runs what is queued, then joins every thread.
  void shutdown() override;

  size_t threads() const;

 private:
  struct Worker {
    std::thread thread;
    bool done = false;
  };
  void run(std::list<Worker>::iterator self);
  void reapLocked();  // joins the threads that ended

  const size_t warm_, max_;
  const std::chrono::milliseconds idleExit_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::function<void()>> tasks_;
  std::list<Worker> workers_;
  size_t idle_ = 0, live_ = 0;
  bool stopping_ = false;
};

}  // namespace specula::server
