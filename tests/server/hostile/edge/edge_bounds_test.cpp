// The HTTP edge of `specula serve` on its own (no proxy in front): heads and bodies bounded before
// they are buffered, deadlines per phase rather than per read, slow clients that cannot starve
// others, and pipelined requests answered in order. Each case checks its answer, its latency and
// the server's peak memory (VmHWM of the server process, before and after).
//
// One fresh server per test, with short deadlines (--head-timeout-s 3, --body-timeout-s 3) and a
// 1 MiB body limit, so a case's memory is its own. Its own program, run alone (RUN_SERIAL): the
// latency bounds would not hold beside another test's load on two cores.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "server/api_helpers.h"
#include "server/server_process.h"
#include "support/sanitized_build.h"

namespace specula::test {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

constexpr int kHeadTimeoutS = 3, kBodyTimeoutS = 3;
constexpr size_t kBodyLimit = 1u << 20;
// Peak memory a refused request may add: a few read buffers and a thread's stack pages. ASan's
// allocator keeps freed blocks in quarantine and pads every allocation.
constexpr long kMemoryBoundKb = kSanitizedBuild ? 32 * 1024 : 4 * 1024;

long peakKb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stol(line.substr(6));
  return -1;
}

long msSince(Clock::time_point t) {
  return long(std::chrono::duration_cast<milliseconds>(Clock::now() - t).count());
}

class Edge : public ::testing::Test {
 protected:
  void SetUp() override {
    std::signal(SIGPIPE, SIG_IGN);
    server_ = std::make_unique<ServerProcess>(ServerOptions{{"--head-timeout-s", std::to_string(kHeadTimeoutS),
                                                             "--body-timeout-s", std::to_string(kBodyTimeoutS),
                                                             "--max-body-bytes", std::to_string(kBodyLimit)}});
    auto c = server_->client();
    ASSERT_TRUE(c->Get("/livez"));  // warm: the first request's thread and buffers are not the case's
    peakBefore_ = peakKb(server_->pid());
  }
  void TearDown() override {
    const long grew = peakKb(server_->pid()) - peakBefore_;
    std::printf("[ edge     ] server peak memory grew %ld KiB\n", grew);
    EXPECT_LE(grew, memoryBoundKb_) << "peak memory of the server grew by " << grew << " KiB";
    EXPECT_EQ(server_->stop(), 0);
  }

  // Streams `head`, then `chunk` again and again (up to `maxBytes` in all), on one connection
  // while reading the answer; stops sending once a whole response head has arrived.
  struct Streamed {
    std::string response;
    long answeredMs = -1;       // from the first byte sent to the response's first byte
    size_t sentBeforeAnswer = 0;
  };
  Streamed stream(const std::string& head, const std::string& chunk, size_t maxBytes, milliseconds limit) {
    Streamed out;
    const int fd = connectLoopback(server_->port());
    EXPECT_GE(fd, 0);
    std::atomic<bool> answered{false};
    std::atomic<size_t> sent{0};
    const Clock::time_point start = Clock::now();
    std::thread sender([&] {
      size_t n = 0;
      auto sendAll = [&](const std::string& s) {
        size_t at = 0;
        while (at < s.size() && !answered) {
          const ssize_t k = ::send(fd, s.data() + at, s.size() - at, MSG_NOSIGNAL);
          if (k <= 0) return false;
          at += size_t(k);
          sent += size_t(k);
        }
        return !answered;
      };
      if (!sendAll(head)) return;
      for (n = head.size(); n < maxBytes && sendAll(chunk); n += chunk.size()) {
      }
    });
    char buf[65536];
    while (msSince(start) < limit.count()) {
      pollfd p{fd, POLLIN, 0};
      if (::poll(&p, 1, 50) <= 0) continue;
      const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
      if (n <= 0) break;
      if (out.response.empty()) {
        out.answeredMs = msSince(start);
        out.sentBeforeAnswer = sent;
      }
      out.response.append(buf, size_t(n));
      if (out.response.find("\r\n\r\n") != std::string::npos) answered = true;
    }
    answered = true;
    ::shutdown(fd, SHUT_RDWR);
    sender.join();
    ::close(fd);
    return out;
  }

  std::unique_ptr<ServerProcess> server_;
  long peakBefore_ = 0;
  long memoryBoundKb_ = kMemoryBoundKb;
};

void expectProblem(const std::string& response, int status, const std::string& type) {
  EXPECT_EQ(response.rfind("HTTP/1.1 " + std::to_string(status), 0), 0u) << response.substr(0, 200);
  EXPECT_NE(response.find("application/problem+json"), std::string::npos) << response.substr(0, 300);
  EXPECT_NE(response.find("https://specula.dev/problems/" + type), std::string::npos) << response.substr(0, 400);
  EXPECT_NE(response.find("Connection: close"), std::string::npos) << response.substr(0, 300);
}

TEST_F(Edge, HeaderLineOf256MiBIsAnswered431AtOnce) {
  const Streamed r = stream("GET /livez HTTP/1.1\r\nHost: x\r\nX-Big: ", std::string(1 << 20, 'a'), 256u << 20,
                            milliseconds(10000));
  expectProblem(r.response, 431, "headers-too-large");
  EXPECT_GE(r.answeredMs, 0);
  EXPECT_LT(r.answeredMs, 1000);
  std::printf("[ edge     ] 256 MiB header line: 431 after %ld ms, %zu KiB sent by then\n", r.answeredMs,
              r.sentBeforeAnswer >> 10);
}

TEST_F(Edge, HundredThousandHeadersAreAnswered431AtOnce) {
  std::string many;
  for (int i = 0; i < 1000; ++i) many += "X-H" + std::to_string(i) + ": v\r\n";
  const Streamed r = stream("GET /livez HTTP/1.1\r\nHost: x\r\n", many, 100 * many.size(), milliseconds(10000));
  expectProblem(r.response, 431, "headers-too-large");
  EXPECT_GE(r.answeredMs, 0);
  EXPECT_LT(r.answeredMs, 1000);
  std::printf("[ edge     ] 100,000 headers: 431 after %ld ms\n", r.answeredMs);
}

TEST_F(Edge, RequestLineOf1GiBIsAnswered414AtOnce) {
  const Streamed r = stream("GET /", std::string(1 << 20, 'a'), 1u << 30, milliseconds(10000));
  expectProblem(r.response, 414, "uri-too-long");
  EXPECT_GE(r.answeredMs, 0);
  EXPECT_LT(r.answeredMs, 1000);
  std::printf("[ edge     ] 1 GiB request line: 414 after %ld ms\n", r.answeredMs);
}

// A chunked body with no end: 413 once the limit is passed, whatever the chunks; the server keeps
// at most the limit.
TEST_F(Edge, EndlessChunkedBodyIsAnswered413AtItsLimit) {
  const std::string head = "POST /v1/validate HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
                           "Transfer-Encoding: chunked\r\n\r\n";
  const std::string chunk = "4000\r\n" + std::string(0x4000, ' ') + "\r\n";
  const Streamed r = stream(head, chunk, 256u << 20, milliseconds(10000));
  expectProblem(r.response, 413, "payload-too-large");
  EXPECT_GE(r.answeredMs, 0);
  EXPECT_LT(r.answeredMs, 2000);
  std::printf("[ edge     ] endless chunked body: 413 after %ld ms, %zu KiB sent by then (limit %zu KiB)\n",
              r.answeredMs, r.sentBeforeAnswer >> 10, kBodyLimit >> 10);
}

// Bytes that a poll-driven client sends slowly to many connections at once.
struct Trickler {
  int fd = -1;
  std::string bytes;
  size_t next = 0;
  long endedMs = -1;  // when the server answered or closed
  std::string answer;
};

// 64 connections each send a head one byte every 2 s (and 8 of them, a body after a whole head):
// every one is answered 408 or closed at its deadline, while /livez answers within 100 ms and a
// render takes as long as without them.
TEST_F(Edge, SixtyFourTricklingClientsAreDroppedAtTheirDeadlineAndStarveNoOne) {
  // Each open connection costs its thread's stack pages and a read buffer (about 160 KiB measured);
  // under ASan each thread also gets the sanitizer's own caches and fake stack (2.6 MiB measured).
  memoryBoundKb_ = 64 * (kSanitizedBuild ? 4096 : 256);
  auto c = server_->client();
  const std::string scene = backgroundScene(48, 48, 0.5, 16);
  auto renderMs = [&] {
    const Clock::time_point t = Clock::now();
    const auto res = c->Post("/v1/render", scene, "application/json");
    EXPECT_TRUE(res && res->status == 200);
    return msSince(t);
  };
  std::vector<long> alone;
  for (int i = 0; i < 5; ++i) alone.push_back(renderMs());

  std::vector<Trickler> ts(64);
  const std::string body = "{\"camera\": {}}";
  for (size_t i = 0; i < ts.size(); ++i) {
    ts[i].fd = connectLoopback(server_->port());
    ASSERT_GE(ts[i].fd, 0);
    if (i < 8) {  // a whole head at once, then the body a byte at a time
      const std::string h = "POST /v1/validate HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: " +
                            std::to_string(body.size() + 100) + "\r\n\r\n";
      ASSERT_EQ(::send(ts[i].fd, h.data(), h.size(), MSG_NOSIGNAL), ssize_t(h.size()));
      ts[i].bytes = body + std::string(100, ' ');
    } else {
      ts[i].bytes = "GET /livez HTTP/1.1\r\nHost: x\r\nX-Slow: " + std::string(100, 'a') + "\r\n\r\n";
    }
  }
  const Clock::time_point start = Clock::now();
  std::atomic<bool> done{false};
  std::atomic<size_t> stillOpen{ts.size()};  // the trickler thread owns ts until it is joined
  std::thread trickle([&] {
    Clock::time_point nextSend = start;
    while (!done) {
      if (Clock::now() >= nextSend) {
        for (Trickler& t : ts)
          if (t.endedMs < 0 && t.next < t.bytes.size()) ::send(t.fd, &t.bytes[t.next++], 1, MSG_NOSIGNAL);
        nextSend += std::chrono::seconds(2);
      }
      std::vector<pollfd> ps;
      for (const Trickler& t : ts) ps.push_back({t.fd, POLLIN, 0});
      if (::poll(ps.data(), ps.size(), 20) <= 0) continue;
      for (size_t i = 0; i < ts.size(); ++i) {
        if (!(ps[i].revents & (POLLIN | POLLHUP | POLLERR)) || ts[i].endedMs >= 0) continue;
        char buf[4096];
        const ssize_t n = ::recv(ts[i].fd, buf, sizeof buf, 0);
        if (n > 0) ts[i].answer.append(buf, size_t(n));
        ts[i].endedMs = msSince(start);
        --stillOpen;
      }
    }
  });

  std::vector<long> livez, during;
  auto q = server_->client();
  while (msSince(start) < (kHeadTimeoutS + kBodyTimeoutS) * 1000 - 500) {
    const Clock::time_point t = Clock::now();
    const auto res = q->Get("/livez");
    EXPECT_TRUE(res && res->status == 200);
    livez.push_back(msSince(t));
    if (livez.size() % 10 == 0 && during.size() < 5) during.push_back(renderMs());
    std::this_thread::sleep_for(milliseconds(50));
  }
  const long deadline = std::max(kHeadTimeoutS, kBodyTimeoutS) * 1000L;
  while (msSince(start) < deadline + 3000 && stillOpen > 0)
    std::this_thread::sleep_for(milliseconds(50));
  done = true;
  trickle.join();

  int answered408 = 0;
  long last = 0;
  for (size_t i = 0; i < ts.size(); ++i) {
    ::close(ts[i].fd);
    EXPECT_GE(ts[i].endedMs, 0) << "connection " << i << " still open";
    // The head deadline counts from the first byte (t = 0); the body's from the head's end (t = 0).
    EXPECT_GE(ts[i].endedMs, (i < 8 ? kBodyTimeoutS : kHeadTimeoutS) * 1000 - 300) << "connection " << i << ": " << ts[i].answer.substr(0, 300);
    EXPECT_LE(ts[i].endedMs, (i < 8 ? kBodyTimeoutS : kHeadTimeoutS) * 1000 + 1500) << "connection " << i;
    if (ts[i].answer.rfind("HTTP/1.1 408", 0) == 0) ++answered408;
    last = std::max(last, ts[i].endedMs);
  }
  EXPECT_EQ(answered408, 64);
  std::sort(livez.begin(), livez.end());
  std::sort(alone.begin(), alone.end());
  std::sort(during.begin(), during.end());
  ASSERT_FALSE(livez.empty());
  ASSERT_FALSE(during.empty());
  // 100 ms is the promise; under ASan every allocation, thread start and syscall wrapper is slower
  // (2-3x, unevenly: one probe of 83 took 122 ms on two busy cores while the median stayed at 5 ms).
  EXPECT_LE(livez.back(), kSanitizedBuild ? 300 : 100) << "slowest /livez beside 64 trickling clients";
  const long aloneMedian = alone[alone.size() / 2], duringMedian = during[during.size() / 2];
  EXPECT_LE(duringMedian, aloneMedian * 3 / 2 + 20) << "a render beside 64 trickling clients";
  std::printf("[ edge     ] 64 trickling clients: all answered 408 by %ld ms; /livez median %ld ms, max %ld ms "
              "(%zu probes); render median %ld ms beside them, %ld ms alone\n",
              last, livez[livez.size() / 2], livez.back(), livez.size(), duringMedian, aloneMedian);
}

// Three requests written at once on one connection: three responses, in order (each echoes its
// X-Request-Id), the middle one with a body that the next request's bytes follow directly.
TEST_F(Edge, PipelinedRequestsAreAnsweredInOrder) {
  const std::string scene = backgroundScene(8, 8);
  const std::string all = "GET /livez HTTP/1.1\r\nHost: x\r\nX-Request-Id: first\r\n\r\n"
                          "POST /v1/validate HTTP/1.1\r\nHost: x\r\nX-Request-Id: second\r\nContent-Type: application/json\r\n"
                          "Content-Length: " + std::to_string(scene.size()) + "\r\n\r\n" + scene +
                          "GET /v1/nothing-here HTTP/1.1\r\nHost: x\r\nX-Request-Id: third\r\n\r\n"
                          "GET /healthz HTTP/1.1\r\nHost: x\r\nX-Request-Id: fourth\r\nConnection: close\r\n\r\n";
  const Clock::time_point t = Clock::now();
  const std::string out = rawExchange(server_->port(), all);
  const long ms = msSince(t);
  std::vector<std::pair<int, std::string>> seen;  // status, request id
  for (size_t at = out.find("HTTP/1.1 "); at != std::string::npos; at = out.find("HTTP/1.1 ", at + 1)) {
    const size_t id = out.find("X-Request-Id: ", at);
    const size_t next = out.find("HTTP/1.1 ", at + 1);
    ASSERT_NE(id, std::string::npos);
    if (next != std::string::npos && id > next) continue;
    seen.emplace_back(std::atoi(out.c_str() + at + 9), out.substr(id + 14, out.find("\r\n", id) - id - 14));
  }
  const std::vector<std::pair<int, std::string>> expected = {{200, "first"}, {204, "second"}, {404, "third"}, {200, "fourth"}};
  EXPECT_EQ(seen, expected) << out;
  EXPECT_LT(ms, 1000);  // no response waits for a timeout
}

}  // namespace
}  // namespace specula::test
