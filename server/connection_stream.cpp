#include "server/connection_stream.h"

#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>

namespace specula::server {
namespace {

using std::chrono::milliseconds;

constexpr size_t kReadChunk = 16 * 1024;
constexpr milliseconds kStopCheck{100};  // how often a wait looks whether the server is stopping

int pollOnce(int fd, short events, milliseconds wait) {
  pollfd p{fd, events, 0};
  while (true) {
    const int r = ::poll(&p, 1, int(wait.count()));
    if (r < 0 && errno == EINTR) continue;
    return r;
  }
}

}  // namespace

ConnectionStream::ConnectionStream(int fd, milliseconds readTimeout, milliseconds writeTimeout,
                                   const std::atomic<socket_t>& listening)
    : fd_(fd), readTimeout_(readTimeout), writeTimeout_(writeTimeout), listening_(listening) {}

int ConnectionStream::waitReadable(Clock::time_point end) const {
  while (!stopping()) {
    const Clock::time_point now = Clock::now();
    if (now >= end) return 0;
    const auto left = std::chrono::duration_cast<milliseconds>(end - now) + milliseconds(1);
    const int r = pollOnce(fd_, POLLIN, std::min(left, kStopCheck));
    if (r != 0) return r > 0 ? 1 : -1;
  }
  return -1;
}

ssize_t ConnectionStream::fill(milliseconds wait) {
  const Clock::time_point start = Clock::now();
  const Clock::time_point end = deadline_ - start < wait ? deadline_ : start + wait;
  const int ready = waitReadable(end);
  if (ready <= 0) {
    if (ready == 0 && Clock::now() >= deadline_) timedOut_ = true;
    return -1;
  }
  if (pos_ == buffer_.size()) {
    buffer_.clear();
    pos_ = 0;
  } else if (pos_ > kReadChunk) {
    buffer_.erase(0, pos_);
    pos_ = 0;
  }
  const size_t old = buffer_.size();
  buffer_.resize(old + kReadChunk);
  ssize_t n;
  do n = ::recv(fd_, &buffer_[old], kReadChunk, 0);
  while (n < 0 && errno == EINTR);
  buffer_.resize(old + size_t(std::max<ssize_t>(n, 0)));
  return n;
}

bool ConnectionStream::awaitRequest(milliseconds idle) {
  if (hasBuffered()) return true;
  if (waitReadable(Clock::now() + idle) <= 0) return false;
  // Readable may mean end of stream: a peek tells it from a first byte.
  char c;
  ssize_t n;
  do n = ::recv(fd_, &c, 1, MSG_PEEK);
  while (n < 0 && errno == EINTR);
  return n > 0;
}

HeadScan ConnectionStream::readHead(Clock::time_point deadline) {
  deadline_ = deadline;
  timedOut_ = false;
  // The head is scanned again only when a line has ended or a bound may have been passed, so a
  // client that sends one byte per packet does not make the scan quadratic.
  size_t scannedUpTo = pos_;
  while (true) {
    const std::string_view unread(buffer_.data() + pos_, buffer_.size() - pos_);
    const std::string_view added = unread.substr(scannedUpTo - pos_);
    const size_t lastNewline = unread.rfind('\n');
    const size_t partialLine = unread.size() - (lastNewline == std::string_view::npos ? 0 : lastNewline + 1);
    if (added.find('\n') != std::string_view::npos || partialLine > kMaxHeaderLine ||
        unread.size() > kMaxHeaderBytes + kMaxRequestLine || scannedUpTo == pos_) {
      const HeadScan scan = scanRequestHead(unread);
      if (scan.state != HeadScan::State::incomplete) return scan;
    }
    scannedUpTo = buffer_.size();
    const size_t before = pos_;
    if (fill(readTimeout_) <= 0) return {};
    scannedUpTo -= before - pos_;  // fill may have moved the unread bytes to the front
  }
}

void ConnectionStream::lingerAfterResponse() {
  constexpr milliseconds kLinger{500};
  constexpr size_t kLingerBytes = 16u << 20;
  ::shutdown(fd_, SHUT_WR);
  const Clock::time_point end = Clock::now() + kLinger;
  char sink[16 * 1024];
  size_t dropped = 0;
  while (dropped < kLingerBytes) {
    const auto left = std::chrono::duration_cast<milliseconds>(end - Clock::now());
    if (left.count() <= 0 || pollOnce(fd_, POLLIN, left) <= 0) return;
    const ssize_t n = ::recv(fd_, sink, sizeof sink, 0);
    if (n <= 0) return;
    dropped += size_t(n);
  }
}

bool ConnectionStream::is_readable() const {
  return hasBuffered() || pollOnce(fd_, POLLIN, readTimeout_) > 0;
}

bool ConnectionStream::is_writable() const {
  return pollOnce(fd_, POLLOUT, writeTimeout_) > 0;
}

ssize_t ConnectionStream::read(char* ptr, size_t size) {
  if (!hasBuffered()) {
    const ssize_t n = fill(readTimeout_);
    if (n <= 0) return n;
  }
  const size_t n = std::min(size, buffer_.size() - pos_);
  std::memcpy(ptr, buffer_.data() + pos_, n);
  pos_ += n;
  return ssize_t(n);
}

ssize_t ConnectionStream::write(const char* ptr, size_t size) {
  if (!is_writable()) return -1;
  ssize_t n;
  do n = ::send(fd_, ptr, size, MSG_NOSIGNAL);
  while (n < 0 && errno == EINTR);
  return n;
}

void socketAddress(int fd, bool peer, std::string& ip, int& port) {
  sockaddr_storage addr{};
  socklen_t len = sizeof addr;
  auto* sa = reinterpret_cast<sockaddr*>(&addr);
  if ((peer ? ::getpeername(fd, sa, &len) : ::getsockname(fd, sa, &len)) != 0) return;
  char host[NI_MAXHOST], serv[NI_MAXSERV];
  if (::getnameinfo(sa, len, host, sizeof host, serv, sizeof serv, NI_NUMERICHOST | NI_NUMERICSERV) != 0) return;
  ip = host;
  port = std::atoi(serv);
}

void ConnectionStream::get_remote_ip_and_port(std::string& ip, int& port) const { socketAddress(fd_, true, ip, port); }

void ConnectionStream::get_local_ip_and_port(std::string& ip, int& port) const { socketAddress(fd_, false, ip, port); }

}  // namespace specula::server
