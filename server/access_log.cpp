#include "server/access_log.h"

#include <cmath>
#include <cstdio>

#include "server/log_line.h"

namespace specula::server {

std::string accessLine(const AccessRecord& r) {
  nlohmann::ordered_json fields = {{"request_id", r.requestId}, {"method", r.method}, {"path", r.path},
                                   {"route", r.route},          {"status", r.status}, {"bytes", r.bytes},
                                   {"ms", std::round(r.ms * 1000) / 1000},            {"remote", r.remote}};
  if (!r.jobId.empty()) fields["job_id"] = r.jobId;
  return logLine(r.time, "access", fields);
}

void logAccess(const AccessRecord& r) {
  const std::string line = accessLine(r) + "\n";
  std::fwrite(line.data(), 1, line.size(), stderr);
}

}  // namespace specula::server
