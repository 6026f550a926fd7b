#include "server/access_log.h"

#include <chrono>
#include <cstdio>
#include <optional>

namespace specula::server {
namespace {

thread_local std::optional<std::chrono::steady_clock::time_point> requestStart;

// Paths are the client's: keep the line one line of key=value words.
std::string escaped(const std::string& s) {
  std::string out;
  for (unsigned char c : s) {
    if (c <= ' ' || c == '"' || c >= 0x7f) {
      char hex[4];
      std::snprintf(hex, sizeof hex, "%%%02X", c);
      out += hex;
    } else {
      out += char(c);
    }
  }
  return out;
}

}  // namespace

void markRequestStart() { requestStart = std::chrono::steady_clock::now(); }

void logAccess(const httplib::Request& req, const httplib::Response& res, const std::string& route) {
  double ms = 0;
  if (requestStart) {
    ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - *requestStart).count();
    requestStart.reset();
  }
  const size_t bytes = res.body.empty() ? res.content_length_ : res.body.size();
  std::fprintf(stderr, "access method=%s path=%s route=%s status=%d bytes=%zu ms=%.1f remote=%s\n",
               escaped(req.method).c_str(), escaped(req.path).c_str(), route.c_str(), res.status, bytes, ms,
               req.remote_addr.c_str());
}

}  // namespace specula::server
