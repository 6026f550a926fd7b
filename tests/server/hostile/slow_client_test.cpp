// Slow-loris and truncated requests on raw sockets: a stalled connection is dropped after the read
// timeout (5 s), a truncated body queues nothing, and other clients are served meanwhile.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "server/api_helpers.h"
#include "server/hostile/hostile_env.h"

namespace specula::test::hostile {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

constexpr milliseconds kReadTimeout{5000};  // httplib's, which the server keeps
constexpr milliseconds kSlack{4000};  // + httplib's 2 s keep-alive wait after a 400, + load

void sendAll(int fd, const std::string& bytes) {
  ASSERT_EQ(::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL), ssize_t(bytes.size()));
}

// Reads until the server closes the connection or `limit` passes; what it wrote.
struct Ending {
  std::string data;
  bool closed = false;
  milliseconds after{0};
};
Ending readToClose(int fd, Clock::time_point since, milliseconds limit) {
  Ending e;
  char buf[4096];
  while (Clock::now() - since < limit) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) {
      e.closed = true;
      break;
    }
    e.data.append(buf, size_t(n));
  }
  e.after = std::chrono::duration_cast<milliseconds>(Clock::now() - since);
  return e;
}

// A normal request on its own connection while a slow one stalls: answered, and quickly.
void expectServedMeanwhile() {
  HostileEnvironment& env = HostileEnvironment::get();
  auto c = env.client();
  const auto t0 = Clock::now();
  const auto health = c->Get("/healthz");
  const auto validate = c->Post("/v1/validate", validScene().dump(), "application/json");
  const auto took = Clock::now() - t0;
  ASSERT_TRUE(health && validate);
  EXPECT_EQ(health->status, 200);
  EXPECT_EQ(validate->status, 204) << validate->body;
  EXPECT_LT(took, milliseconds(2000));  // well inside the 5 s the stall lasts
  std::printf("[ slowloris] meanwhile /healthz + /v1/validate took %lld ms\n",
              (long long)std::chrono::duration_cast<milliseconds>(took).count());
}

std::string postHead(const std::string& path, size_t contentLength) {
  return "POST " + path + " HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " + std::string(kToken) +
         "\r\nContent-Type: application/json\r\nContent-Length: " + std::to_string(contentLength) + "\r\n\r\n";
}

TEST(SlowClients, StalledRequestLineIsDroppedAfterTheReadTimeout) {
  const int fd = connectLoopback(HostileEnvironment::get().server().port());
  ASSERT_GE(fd, 0);
  const auto start = Clock::now();
  sendAll(fd, "GET /hea");
  expectServedMeanwhile();
  const Ending e = readToClose(fd, start, kReadTimeout + kSlack);
  ::close(fd);
  EXPECT_TRUE(e.closed) << "still open after " << e.after.count() << " ms";
  EXPECT_GE(e.after, kReadTimeout - milliseconds(500));
  std::printf("[ slowloris] stalled request line closed after %lld ms\n", (long long)e.after.count());
}

TEST(SlowClients, StalledHeadersSentByteByByteAreDropped) {
  const int fd = connectLoopback(HostileEnvironment::get().server().port());
  ASSERT_GE(fd, 0);
  const std::string head = "GET /healthz HTTP/1.1\r\nHost: x\r\nX-Slow: ";
  for (char ch : head) {
    sendAll(fd, std::string(1, ch));
    std::this_thread::sleep_for(milliseconds(20));
  }
  const auto start = Clock::now();  // from here on nothing more is sent
  expectServedMeanwhile();
  const Ending e = readToClose(fd, start, kReadTimeout + kSlack);
  ::close(fd);
  EXPECT_TRUE(e.closed) << "still open after " << e.after.count() << " ms";
  std::printf("[ slowloris] stalled headers closed %lld ms after the last byte\n", (long long)e.after.count());
}

TEST(SlowClients, StalledBodyIsAnswered400OrDroppedAndQueuesNothing) {
  const int fd = connectLoopback(HostileEnvironment::get().server().port());
  ASSERT_GE(fd, 0);
  const std::string body = validScene().dump();
  const auto start = Clock::now();
  sendAll(fd, postHead("/v1/jobs", body.size() + 1000) + body);  // 1000 bytes never come
  expectServedMeanwhile();
  const Ending e = readToClose(fd, start, kReadTimeout + kSlack);
  ::close(fd);
  EXPECT_TRUE(e.closed) << "still open after " << e.after.count() << " ms";
  if (!e.data.empty()) {
    EXPECT_EQ(e.data.rfind("HTTP/1.1 400", 0), 0u) << e.data;
    EXPECT_NE(e.data.find("application/problem+json"), std::string::npos) << e.data;
  }
  std::printf("[ slowloris] stalled body ended after %lld ms (%s)\n", (long long)e.after.count(),
              e.data.empty() ? "closed" : "400");
}

TEST(SlowClients, TruncatedBodyThenCloseQueuesNothing) {
  const int fd = connectLoopback(HostileEnvironment::get().server().port());
  ASSERT_GE(fd, 0);
  const std::string body = validScene().dump();
  const auto start = Clock::now();
  sendAll(fd, postHead("/v1/jobs", body.size() * 2) + body);
  ::shutdown(fd, SHUT_WR);  // the rest of the body never comes
  const Ending e = readToClose(fd, start, kReadTimeout + kSlack);
  ::close(fd);
  EXPECT_TRUE(e.closed);
  if (!e.data.empty()) {
    EXPECT_EQ(e.data.rfind("HTTP/1.1 400", 0), 0u) << e.data;
  }
  EXPECT_LT(e.after, milliseconds(3000));  // the end of the stream is noticed, not the 5 s timeout
}

TEST(SlowClients, RequestHiddenInAGetBodyIsNeverServed) {
  const int fd = connectLoopback(HostileEnvironment::get().server().port());
  ASSERT_GE(fd, 0);
  const std::string inner = "DELETE /v1/jobs/" + HostileEnvironment::get().context().jobId +
                            " HTTP/1.1\r\nAuthorization: Bearer " + kToken + "\r\n\r\n";
  const auto start = Clock::now();
  sendAll(fd, "GET /healthz HTTP/1.1\r\nContent-Length: " + std::to_string(inner.size()) + "\r\n\r\n" + inner);
  const Ending e = readToClose(fd, start, milliseconds(4000));
  ::close(fd);
  EXPECT_TRUE(e.closed);
  EXPECT_LT(e.after, milliseconds(1500));  // closed at once, not after the 2 s keep-alive wait
  EXPECT_EQ(e.data.rfind("HTTP/1.1 400", 0), 0u) << e.data;
  EXPECT_EQ(e.data.find("HTTP/1.1", 1), std::string::npos) << "a second response: " << e.data;
  auto c = HostileEnvironment::get().client();
  const auto job = c->Get("/v1/jobs/" + HostileEnvironment::get().context().jobId);
  ASSERT_TRUE(job);
  EXPECT_EQ(job->status, 200) << "the hidden DELETE was served";
}

TEST(SlowClients, SixteenStalledConnectionsAtOnceDoNotStarveOthers) {
  const int port = HostileEnvironment::get().server().port();
  std::vector<int> fds;
  const auto start = Clock::now();
  for (int i = 0; i < 16; ++i) {
    const int fd = connectLoopback(port);
    ASSERT_GE(fd, 0);
    sendAll(fd, i % 2 ? std::string("POST /v1/jobs HTTP/1.1\r\nContent-Le") : postHead("/v1/jobs", 5000) + "{");
    fds.push_back(fd);
  }
  expectServedMeanwhile();
  int closed = 0;
  milliseconds last{0};
  for (int fd : fds) {
    // Sixteen timeouts at once on two busy cores: a wider margin than for one.
    const Ending e = readToClose(fd, start, kReadTimeout + 2 * kSlack);
    closed += e.closed;
    last = std::max(last, e.after);
    ::close(fd);
  }
  EXPECT_EQ(closed, 16);
  std::printf("[ slowloris] 16 stalled connections all closed within %lld ms\n", (long long)last.count());
  expectServedMeanwhile();
}

}  // namespace
}  // namespace specula::test::hostile
