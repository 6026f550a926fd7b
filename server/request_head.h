#pragma once
// Where a request's head ends in the bytes read so far, checked against the server's bounds before
// httplib parses it: the request line (414 past kMaxRequestLine), each header line, the number of
// fields and their bytes in all (431). httplib's own limits are set above these (CMakeLists.txt),
// so every oversized head gets the same answer; none is read further than one read past its bound.
#include <cstddef>
#include <string_view>

namespace specula::server {

inline constexpr size_t kMaxRequestLine = 8192;      // bytes, with its CRLF
inline constexpr size_t kMaxHeaderLine = 8192;       // bytes of one field line, with its CRLF
inline constexpr size_t kMaxHeaderFields = 100;
inline constexpr size_t kMaxHeaderBytes = 64 * 1024;  // all field lines, with their CRLFs

struct HeadScan {
  enum class State {
    incomplete,       // no end yet, nothing over a bound: read more
    complete,         // `length` bytes, up to and with the empty line
    requestLineLong,  // 414
    headTooLarge,     // 431: a field line, the field count or the head's bytes over the bound
    bareLineFeed,     // 400: a line of the head ends in LF without CR
  };
  State state = State::incomplete;
  size_t length = 0;
};

// Scans `bytes` from the start of a request. A line ends at CRLF; the head ends at the first line
// after the request line that is empty. A line that ends in a bare LF is refused (RFC 9112 lets a
// server refuse them; httplib would skip such a field line and wait for a CRLF that may never come).
HeadScan scanRequestHead(std::string_view bytes);

}  // namespace specula::server
