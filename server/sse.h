#pragma once
// GET /v1/jobs/{id}/events: a text/event-stream of the job's status. An `event: status` whenever
// the status document has changed (checked every 200 ms), `: keep-alive` comments when idle, and
// a final `event: done` with the last status as soon as the job ends, after which the stream ends.
#include <string>

#include <httplib.h>

#include "server/job_backend.h"

namespace specula::server {

void streamJobEvents(httplib::Response& res, std::string id, const JobBackend& jobs);

}  // namespace specula::server
