#pragma once
// Wires the route table into an httplib::Server: handlers, 405 for a known path with the wrong
// method, bearer auth and CORS before routing, problem bodies for httplib's own errors (404, 413,
// ...), the access log and the request counter. `ctx` must outlive the server.
#include <httplib.h>

#include "server/http_routes.h"

namespace specula::server {

void configureServer(httplib::Server& svr, RouteContext& ctx);

}  // namespace specula::server
