#pragma once
// Has the client of a request hung up? cpp-httplib 0.11 gives handlers no socket and no
// is_connection_closed(), so a handler that waits long (the synchronous render) finds its
// connection among the process's sockets by the request's address pair, then peeks at it.
#include <string>

namespace httplib {
struct Request;
}

namespace specula::server {

class PeerWatch {
 public:
  explicit PeerWatch(const httplib::Request& req);
  bool found() const { return fd_ >= 0; }
  // True once the peer closed or reset the connection. Never true when the socket was not found.
  bool closed() const;
  // Ends the request stream after the response (shutdown of the read side): httplib 0.11 has no
  // other way for a handler to close a keep-alive connection whose remaining bytes can't be framed.
  void stopReading() const;

 private:
  int fd_ = -1;
};

}  // namespace specula::server
