#pragma once
// Database connections shared by the HTTP handlers of a replica: up to `size` open at once, each
// used by one thread at a time. A connection whose server went away is dropped, not returned, so
// the next caller connects afresh; one that sat idle for a second is checked before it is handed
// out (a database restarted meanwhile would fail the caller's first statement otherwise); when the database cannot be reached every call throws
// DatabaseUnavailable, which the routes answer with 503 (storage-unavailable).
#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "server/cluster/db/pg.h"
#include "server/job_backend.h"

namespace specula::cluster {

// The database could not be reached or went away during the call (PgError::connectionLost).
class DatabaseUnavailable : public server::BackendUnavailable {
 public:
  using server::BackendUnavailable::BackendUnavailable;
};

class DbPool {
 public:
  // leaseS: the cluster's lease, which sets each connection's session limits (session_limits.h).
  DbPool(std::string url, int size, double leaseS, int connectTimeoutS = 3);

  // fn(connection); a lost connection becomes DatabaseUnavailable, other PgErrors pass through.
  template <class Fn>
  auto with(Fn&& fn) -> std::invoke_result_t<Fn&, PgConnection&> {
    Lease lease(*this);
    try {
      return fn(lease.conn());
    } catch (const PgError& e) {
      if (!e.connectionLost()) throw;
      lease.discard();
      onLost_();
      throw DatabaseUnavailable(std::string("the cluster database is unavailable: ") + e.what());
    }
  }
  // Called (from the failing thread) whenever a connection is found lost.
  void onLost(std::function<void()> f) { onLost_ = std::move(f); }

 private:
  class Lease {
   public:
    explicit Lease(DbPool& pool);
    ~Lease();
    PgConnection& conn() { return *conn_; }
    void discard() { discard_ = true; }

   private:
    DbPool& pool_;
    std::unique_ptr<PgConnection> conn_;
    bool discard_ = false;
  };

  const std::string url_;
  const int size_, connectTimeoutS_;
  const double leaseS_;
  std::mutex mutex_;
  std::condition_variable cv_;
  struct Idle {
    std::unique_ptr<PgConnection> conn;
    std::chrono::steady_clock::time_point since;
  };
  std::vector<Idle> idle_;
  int open_ = 0;  // idle and leased
  std::function<void()> onLost_ = [] {};
};

}  // namespace specula::cluster
