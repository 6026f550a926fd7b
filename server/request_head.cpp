#include "server/request_head.h"

namespace specula::server {

HeadScan scanRequestHead(std::string_view bytes) {
  using State = HeadScan::State;
  const size_t firstEnd = bytes.find('\n');
  if (firstEnd == std::string_view::npos)
    return {bytes.size() > kMaxRequestLine ? State::requestLineLong : State::incomplete, 0};
  if (firstEnd + 1 > kMaxRequestLine) return {State::requestLineLong, 0};
  if (firstEnd == 0 || bytes[firstEnd - 1] != '\r') return {State::bareLineFeed, 0};

  size_t at = firstEnd + 1, fields = 0;
  while (true) {
    const size_t headBytes = at - (firstEnd + 1);
    const size_t end = bytes.find('\n', at);
    const size_t lineBytes = (end == std::string_view::npos ? bytes.size() : end + 1) - at;
    if (end != std::string_view::npos && lineBytes == 2 && bytes[at] == '\r') return {State::complete, end + 1};
    if (lineBytes > kMaxHeaderLine || headBytes + lineBytes > kMaxHeaderBytes) return {State::headTooLarge, 0};
    if (end == std::string_view::npos) return {State::incomplete, 0};
    if (lineBytes < 2 || bytes[end - 1] != '\r') return {State::bareLineFeed, 0};
    if (++fields > kMaxHeaderFields) return {State::headTooLarge, 0};
    at = end + 1;
  }
}

}  // namespace specula::server
