#pragma once
// One JSON line per answered request on stderr (see server/log_line.h), e.g.
//   {"ts":"2024-05-01T12:34:56.789Z","msg":"access","request_id":"9f2c...","method":"POST",
//    "path":"/v1/jobs","route":"/v1/jobs","status":202,"bytes":512,"ms":1.9,"remote":"127.0.0.1",
//    "job_id":"0123..."}
// job_id only when the request concerns one job.
#include <chrono>
#include <cstddef>
#include <string>

namespace specula::server {

struct AccessRecord {
  std::chrono::system_clock::time_point time;  // when the response was written
  std::string requestId, method, path, route;  // route: the pattern, e.g. /v1/jobs/{id}
  int status = 0;
  size_t bytes = 0;
  double ms = 0;  // from the start of routing to the response
  std::string remote;
  std::string jobId;  // empty: none
};

std::string accessLine(const AccessRecord& r);  // without the newline
void logAccess(const AccessRecord& r);

}  // namespace specula::server
