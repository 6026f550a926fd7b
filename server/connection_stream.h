#pragma once
// One client connection as an httplib::Stream that lives as long as the connection, not one
// request: bytes read past a request's end stay buffered for the next, so pipelined requests are
// answered in order. Reads also stop at a deadline for the whole of the current phase (the head,
// then the body), not only per read, so a client that trickles a byte at a time cannot hold the
// connection longer than that.
#include <atomic>
#include <chrono>
#include <string>

#include <httplib.h>

#include "server/request_head.h"

namespace specula::server {

// The numeric address and port of a socket's peer (`peer`) or of its own end.
void socketAddress(int fd, bool peer, std::string& ip, int& port);

class ConnectionStream final : public httplib::Stream {
 public:
  using Clock = std::chrono::steady_clock;

  // `readTimeout`/`writeTimeout`: the longest one read or write waits; `listening` turns
  // INVALID_SOCKET when the server stops (then waits for a next request end at once).
  ConnectionStream(int fd, std::chrono::milliseconds readTimeout, std::chrono::milliseconds writeTimeout,
                   const std::atomic<socket_t>& listening);

  // Waits up to `idle` for a next request's first byte (buffered bytes count). False when the
  // client closed, the wait passed or the server is stopping.
  bool awaitRequest(std::chrono::milliseconds idle);

  // Reads until the buffered bytes hold a whole head, a bound is passed, `deadline` passes (then
  // timedOut() is true and the scan is incomplete) or the client closes (scan incomplete).
  HeadScan readHead(Clock::time_point deadline);

  // The deadline of what httplib reads next (the body): past it reads fail and timedOut() is set.
  void setDeadline(Clock::time_point deadline) { deadline_ = deadline; }
  bool timedOut() const { return timedOut_; }
  // True when bytes of a next request are already buffered.
  bool hasBuffered() const { return pos_ < buffer_.size(); }

  // After a response the client may still be sending (the rest of a refused head): ends the
  // write side and reads and drops what arrives for a moment, so that closing does not reset
  // the connection before the client has read the response.
  void lingerAfterResponse();

  bool is_readable() const override;
  bool is_writable() const override;
  ssize_t read(char* ptr, size_t size) override;
  ssize_t write(const char* ptr, size_t size) override;
  void get_remote_ip_and_port(std::string& ip, int& port) const override;
  void get_local_ip_and_port(std::string& ip, int& port) const override;
  socket_t socket() const override { return fd_; }

 private:
  // Appends what one recv gives after waiting up to the deadline (and at most `wait`); the
  // bytes appended, 0 at end of stream, -1 on error, timeout or stop.
  ssize_t fill(std::chrono::milliseconds wait);
  // Waits until the socket is readable (1), `end` passes (0), or an error or the server's stop (-1).
  int waitReadable(Clock::time_point end) const;
  bool stopping() const { return listening_ == INVALID_SOCKET; }

  int fd_;
  std::chrono::milliseconds readTimeout_, writeTimeout_;
  const std::atomic<socket_t>& listening_;
  std::string buffer_;
  size_t pos_ = 0;  // bytes of buffer_ already consumed
  Clock::time_point deadline_ = Clock::time_point::max();
  bool timedOut_ = false;
};

}  // namespace specula::server
