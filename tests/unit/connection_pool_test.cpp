// ConnectionPool: tasks that block do not hold others back (more threads start, up to the bound),
// threads above the warm ones end when idle, and shutdown runs what is queued.
#include "server/connection_pool.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include <gtest/gtest.h>

namespace specula::server {
namespace {

using namespace std::chrono_literals;

// Blocks the tasks that wait on it until released.
struct Gate {
  std::mutex m;
  std::condition_variable cv;
  bool open = false;
  void wait() {
    std::unique_lock lock(m);
    cv.wait(lock, [this] { return open; });
  }
  void release() {
    std::lock_guard lock(m);
    open = true;
    cv.notify_all();
  }
};

template <typename F>
bool eventually(F f, std::chrono::milliseconds limit = 5000ms) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (!f()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(1ms);
  }
  return true;
}

TEST(ConnectionPool, BlockedTasksGetThreadsOfTheirOwnUpToTheBound) {
  ConnectionPool pool(2, 10);
  Gate gate;
  std::atomic<int> started{0}, quick{0};
  for (int i = 0; i < 8; ++i) pool.enqueue([&] { ++started; gate.wait(); });
  ASSERT_TRUE(eventually([&] { return started == 8; })) << "only " << started << " of 8 blocked tasks run";
  pool.enqueue([&] { ++quick; });  // the 9th thread
  EXPECT_TRUE(eventually([&] { return quick == 1; }));
  EXPECT_LE(pool.threads(), 10u);
  for (int i = 0; i < 4; ++i) pool.enqueue([&] { ++started; gate.wait(); });  // over the bound: they wait
  EXPECT_TRUE(eventually([&] { return started == 10; }));
  std::this_thread::sleep_for(50ms);
  EXPECT_EQ(started, 10);
  EXPECT_EQ(pool.threads(), 10u);
  gate.release();
  EXPECT_TRUE(eventually([&] { return started == 12; }));
  pool.shutdown();
}

TEST(ConnectionPool, ThreadsAboveTheWarmOnesEndWhenIdle) {
  ConnectionPool pool(2, 16, 100ms);
  Gate gate;
  std::atomic<int> started{0};
  for (int i = 0; i < 6; ++i) pool.enqueue([&] { ++started; gate.wait(); });
  ASSERT_TRUE(eventually([&] { return started == 6; }));
  EXPECT_GE(pool.threads(), 6u);
  gate.release();
  EXPECT_TRUE(eventually([&] { return pool.threads() == 2; })) << pool.threads() << " threads left";
  pool.shutdown();
}

TEST(ConnectionPool, ShutdownRunsWhatIsQueuedThenRefuses) {
  std::atomic<int> ran{0};
  ConnectionPool pool(1, 1);
  Gate gate;
  pool.enqueue([&] { gate.wait(); ++ran; });
  for (int i = 0; i < 5; ++i) pool.enqueue([&] { ++ran; });
  std::thread opener([&] {
    std::this_thread::sleep_for(50ms);
    gate.release();
  });
  pool.shutdown();
  opener.join();
  EXPECT_EQ(ran, 6);
  EXPECT_FALSE(pool.enqueue([] {}));
}

}  // namespace
}  // namespace specula::server
