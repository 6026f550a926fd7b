#pragma once
// httplib::Server with the connection handling of `specula serve`: it keeps httplib's request
// parsing, routing and response writing, and replaces its per-connection loop.
// - Every head is bounded (server/request_head.h) and read before httplib sees it: 414/431 are
//   answered at once, the rest of such a head is never read.
// - Deadlines per phase, not per read: a request's head must arrive within `headTimeout` of its
//   first byte, its body within `bodyTimeout` of the head's end (408 or a dropped connection
//   otherwise); a new connection gets `firstByteTimeout` for its first byte, a kept-alive one
//   `idleTimeout` for the next request's.
// - One buffered stream per connection, so pipelined requests are answered in order.
// - At most `maxConnections` connections are served at once; one more is answered 503 and closed.
//   The threads come from server/connection_pool.h, so slow clients hold their own threads.
#include <atomic>
#include <chrono>
#include <functional>
#include <string>

#include <httplib.h>

namespace specula::server {

class ConnectionStream;

struct ConnectionLimits {
  std::chrono::milliseconds firstByteTimeout{5000};
  std::chrono::milliseconds idleTimeout{2000};
  std::chrono::milliseconds headTimeout{10000};
  std::chrono::milliseconds bodyTimeout{60000};
  std::chrono::milliseconds readTimeout{5000};   // one read
  std::chrono::milliseconds writeTimeout{5000};  // one write
  size_t maxConnections = 512;
  size_t warmThreads = 32;
  size_t keepAliveRequests = 100;
};

// Why a connection is answered without httplib: its head passed a bound or its deadline, or the
// server is at its connection bound.
enum class Rejection { requestLineTooLong, headTooLarge, bareLineFeed, headTimeout, tooManyConnections };

class GuardedServer : public httplib::Server {
 public:
  explicit GuardedServer(ConnectionLimits limits = {});

  // The whole response to a rejected request (status line, headers, body; the connection closes
  // after it). Set by configureServer; unset, such a connection is closed without an answer.
  std::function<std::string(Rejection, const std::string& remoteAddr)> rejectionResponse;

 private:
  bool process_and_close_socket(socket_t sock) override;
  void serveConnection(ConnectionStream& stream, const std::string& remoteAddr, int remotePort);
  void reject(ConnectionStream& stream, Rejection why, const std::string& remoteAddr);

  ConnectionLimits limits_;
  std::atomic<size_t> open_{0};
};

// Called on a connection's thread while a request is handled: its connection ends after the
// response (its body could not be read to a known end, or the answer says Connection: close).
void closeConnectionAfterResponse();
// True while handling a request whose head or body read ran into its deadline.
bool requestTimedOut();

}  // namespace specula::server
