#include "server/guarded_server.h"

#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>

#include "server/connection_pool.h"
#include "server/connection_stream.h"

namespace specula::server {
namespace {

thread_local bool tCloseAfterResponse = false;
thread_local const ConnectionStream* tStream = nullptr;

}  // namespace

void closeConnectionAfterResponse() { tCloseAfterResponse = true; }
bool requestTimedOut() { return tStream && tStream->timedOut(); }

GuardedServer::GuardedServer(ConnectionLimits limits) : limits_(limits) {
  const size_t warm = limits_.warmThreads, max = limits_.maxConnections + 16;  // + room for the 503s
  new_task_queue = [warm, max] { return new ConnectionPool(warm, max); };
  set_keep_alive_max_count(limits_.keepAliveRequests);
  // Only for the Keep-Alive header httplib writes: the wait itself is serveConnection's.
  set_keep_alive_timeout(std::max<time_t>(1, time_t(limits_.idleTimeout.count() / 1000)));
}

bool GuardedServer::process_and_close_socket(socket_t sock) {
  struct Count {
    std::atomic<size_t>& n;
    size_t now;
    explicit Count(std::atomic<size_t>& c) : n(c), now(++c) {}
    ~Count() { --n; }
  } count(open_);
  std::string remoteAddr;
  int remotePort = 0;
  socketAddress(sock, true, remoteAddr, remotePort);
  {
    ConnectionStream stream(sock, limits_.readTimeout, limits_.writeTimeout, svr_sock_);
    if (count.now > limits_.maxConnections) reject(stream, Rejection::tooManyConnections, remoteAddr);
    else serveConnection(stream, remoteAddr, remotePort);
  }
  ::shutdown(sock, SHUT_RDWR);
  ::close(sock);
  return true;
}

void GuardedServer::serveConnection(ConnectionStream& stream, const std::string& remoteAddr, int remotePort) {
  std::string localAddr;
  int localPort = 0;
  stream.get_local_ip_and_port(localAddr, localPort);
  for (size_t served = 0; served < limits_.keepAliveRequests; ++served) {
    if (!stream.awaitRequest(served == 0 ? limits_.firstByteTimeout : limits_.idleTimeout)) return;
    const HeadScan head = stream.readHead(ConnectionStream::Clock::now() + limits_.headTimeout);
    switch (head.state) {
      case HeadScan::State::complete: break;
      case HeadScan::State::requestLineLong: return reject(stream, Rejection::requestLineTooLong, remoteAddr);
      case HeadScan::State::headTooLarge: return reject(stream, Rejection::headTooLarge, remoteAddr);
      case HeadScan::State::bareLineFeed: return reject(stream, Rejection::bareLineFeed, remoteAddr);
      case HeadScan::State::incomplete:
        if (stream.timedOut()) reject(stream, Rejection::headTimeout, remoteAddr);
        return;  // else the client closed or stalled past one read's timeout
    }
    stream.setDeadline(ConnectionStream::Clock::now() + limits_.bodyTimeout);
    tCloseAfterResponse = false;
    tStream = &stream;
    bool connectionClosed = false;
    const bool last = served + 1 == limits_.keepAliveRequests;
    const bool ok = process_request(stream, remoteAddr, remotePort, localAddr, localPort, last, connectionClosed, nullptr);
    tStream = nullptr;
    if (!ok || connectionClosed || tCloseAfterResponse || stream.timedOut()) return;
    stream.setDeadline(ConnectionStream::Clock::time_point::max());
  }
}

void GuardedServer::reject(ConnectionStream& stream, Rejection why, const std::string& remoteAddr) {
  const std::string response = rejectionResponse ? rejectionResponse(why, remoteAddr) : std::string();
  size_t sent = 0;
  while (sent < response.size()) {
    const ssize_t n = stream.write(response.data() + sent, response.size() - sent);
    if (n <= 0) return;
    sent += size_t(n);
  }
  stream.lingerAfterResponse();
}

}  // namespace specula::server
