#pragma once
// Wires the route table into an httplib::Server: handlers, 405 for a known path with the wrong
// method, bearer auth and CORS before routing, problem bodies for httplib's own errors (404, 413,
// ...), the access log and the request counter, and the answers to requests refused before
// httplib reads them (server/guarded_server.h). `ctx` must outlive the server.
#include "server/guarded_server.h"
#include "server/http_routes.h"

namespace specula::server {

void configureServer(GuardedServer& svr, RouteContext& ctx);

}  // namespace specula::server
