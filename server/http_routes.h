#pragma once
// The route table of `specula serve`. Handlers parse and validate, then go through the JobBackend
// (server/job_backend.h) to submit, wait, read status or fetch images: they never render. Renders
// run on the backend's workers (the process's own JobService, or in cluster mode the piece
// workers of whichever replica claims the pieces). The table is also what the access log and the
// metrics use to name a request by its route pattern ("/v1/jobs/{id}") rather than its raw path.
#include <functional>
#include <string>
#include <vector>

#include <httplib.h>

#include "server/job_backend.h"
#include "server/metrics.h"
#include "server/serve_config.h"

namespace specula::server {

struct RouteContext {
  JobBackend& jobs;
  Metrics& metrics;
  const cli::ServeConfig& config;
};

struct Route {
  std::string method;   // GET, POST, DELETE
  std::string pattern;  // httplib regex matched against the whole path
  std::string label;    // the pattern as documented, for logs and metrics
  httplib::Server::Handler handler;
  bool open = false;    // served without the bearer token
};

std::vector<Route> jobRoutes(RouteContext& ctx);     // /v1/jobs...
std::vector<Route> renderRoutes(RouteContext& ctx);  // POST /v1/render
std::vector<Route> opsRoutes(RouteContext& ctx);     // /healthz, /livez, /readyz, /metrics, /v1/openapi.yaml,
                                                     // /v1/scene.schema.json
std::vector<Route> uiRoutes(RouteContext& ctx);      // / (the web page or the JSON index), /ui/..., /v1/scenes

}  // namespace specula::server
