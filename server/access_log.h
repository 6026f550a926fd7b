#pragma once
// One structured line per request on stderr, e.g.
//   access method=POST path=/v1/jobs route=/v1/jobs status=202 bytes=512 ms=1.9 remote=127.0.0.1
// The start time is stamped per HTTP thread before routing (httplib answers a request on one thread).
#include <string>

#include <httplib.h>

namespace specula::server {

void markRequestStart();
void logAccess(const httplib::Request& req, const httplib::Response& res, const std::string& route);

}  // namespace specula::server
