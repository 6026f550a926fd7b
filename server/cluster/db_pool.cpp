#include "server/cluster/db_pool.h"

#include "server/cluster/session_limits.h"

namespace specula::cluster {

DbPool::DbPool(std::string url, int size, double leaseS, int connectTimeoutS)
    : url_(std::move(url)), size_(std::max(1, size)), connectTimeoutS_(connectTimeoutS), leaseS_(leaseS) {}

DbPool::Lease::Lease(DbPool& pool) : pool_(pool) {
  {
    std::unique_lock<std::mutex> lock(pool.mutex_);
    pool.cv_.wait(lock, [&] { return !pool.idle_.empty() || pool.open_ < pool.size_; });
    if (!pool.idle_.empty()) {
      Idle idle = std::move(pool.idle_.back());
      pool.idle_.pop_back();
      lock.unlock();
      if (std::chrono::steady_clock::now() - idle.since < std::chrono::seconds(1)) {
        conn_ = std::move(idle.conn);
        return;
      }
      try {
        idle.conn->exec("SELECT 1");
        conn_ = std::move(idle.conn);
        return;
      } catch (const PgError&) {  // gone while idle: its slot opens a new one below
      }
    } else {
      ++pool.open_;  // a slot for a new connection, opened outside the lock
    }
  }
  try {
    conn_ = std::make_unique<PgConnection>(PgConnection::open(pool.url_, pool.connectTimeoutS_));
    setSessionLimits(*conn_, pool.leaseS_);
  } catch (const PgError& e) {
    {
      std::lock_guard<std::mutex> lock(pool.mutex_);
      --pool.open_;
    }
    pool.cv_.notify_one();
    pool.onLost_();
    throw DatabaseUnavailable(std::string("the cluster database is unavailable: ") + e.what());
  }
}

DbPool::Lease::~Lease() {
  {
    std::lock_guard<std::mutex> lock(pool_.mutex_);
    // A connection left inside a transaction (an exception between BEGIN and COMMIT that the
    // transaction helper did not see) or found broken is closed rather than reused.
    if (discard_ || !conn_ || !conn_->ok() || conn_->inTransaction()) {
      --pool_.open_;
      conn_.reset();
    } else {
      pool_.idle_.push_back({std::move(conn_), std::chrono::steady_clock::now()});
    }
  }
  pool_.cv_.notify_one();
}

}  // namespace specula::cluster
