#include "server/http_server.h"

#include <algorithm>
#include <chrono>
#include <map>
#include <memory>
#include <regex>
#include <set>
#include <string>
#include <string_view>

#include "server/access_log.h"
#include "server/http_util.h"
#include "server/log_line.h"
#include "server/request_framing.h"
#include "server/request_head.h"
#include "server/request_id.h"
#include "server/request_timer.h"

namespace specula::server {
namespace {

namespace problems = api::problems;

// Set while handling a request whose connection must end after its response; the logger, which
// httplib calls on the same thread once the response is written, hands it to the connection loop.
thread_local bool tCloseAfterResponse = false;

struct RouteMatcher {
  std::vector<std::pair<std::regex, const Route*>> patterns;  // one per distinct pattern
  std::vector<Route> routes;
  std::map<std::string, std::string> allow;  // pattern -> its methods, as an Allow header

  // The route whose pattern matches `path`; `id`, if given, gets the {id} the path names.
  const Route* find(const std::string& path, std::string* id = nullptr) const {
    std::smatch m;
    for (const auto& [re, route] : patterns)
      if (std::regex_match(path, m, re)) {
        if (id && route->label.find("{id}") != std::string::npos && m.size() > 1) *id = m[1];
        return route;
      }
    return nullptr;
  }
};

// A client may send any token as its method: the metrics name the standard ones, the rest "other".
std::string methodLabel(const std::string& method) {
  for (const char* m : {"GET", "HEAD", "POST", "PUT", "PATCH", "DELETE", "OPTIONS"})
    if (method == m) return method;
  return "other";
}

// The job a request concerns: the one it created (POST /v1/render names it in X-Specula-Job-Id,
// POST /v1/jobs in Location), else the {id} of its path; empty for none.
std::string jobIdOf(const httplib::Response& res, std::string pathId) {
  if (res.has_header("X-Specula-Job-Id")) return res.get_header_value("X-Specula-Job-Id");
  constexpr std::string_view kJobs = "/v1/jobs/";
  const std::string location = res.get_header_value("Location");
  if (location.compare(0, kJobs.size(), kJobs) == 0) return location.substr(kJobs.size());
  return pathId;
}

// httplib reads the body of a POST without Content-Length until the peer closes, so
// `curl -X POST .../cancel` would wait out the read timeout and get 400; and it applies no size
// limit to a chunked body. Here a request without Content-Length or Transfer-Encoding has no body
// (RFC 9112, 6.3), and a body over the limit, chunked or not, is answered with 413. The excess is
// read and dropped (up to kDrainBytes), so that the connection can carry the next request.
httplib::Server::HandlerWithContentReader withDeclaredBody(httplib::Server::Handler handler, size_t limit) {
  return [handler = std::move(handler), limit](const httplib::Request& req, httplib::Response& res,
                                               const httplib::ContentReader& reader) {
    if (!req.has_header("Content-Length") && !req.has_header("Transfer-Encoding")) return handler(req, res);
    httplib::Request withBody = req;
    size_t received = 0;
    const bool ok = reader([&](const char* data, size_t n) {
      received += n;
      if (received <= limit) withBody.body.append(data, n);
      return received <= limit + kDrainBytes;
    });
    if (!ok || received > limit) {  // the error handler writes the problem document
      res.status = received > limit || res.status == 413 ? 413 : 400;
      if (!ok) tCloseAfterResponse = true;  // where the body ends is unknown: nothing can follow it
      return;
    }
    handler(withBody, res);
  };
}

void addHandler(httplib::Server& svr, const std::string& method, const std::string& pattern,
                httplib::Server::Handler handler, size_t bodyLimit) {
  if (method == "GET") svr.Get(pattern, std::move(handler));
  else if (method == "POST") svr.Post(pattern, withDeclaredBody(std::move(handler), bodyLimit));
  else if (method == "PUT") svr.Put(pattern, withDeclaredBody(std::move(handler), bodyLimit));
  else if (method == "PATCH") svr.Patch(pattern, withDeclaredBody(std::move(handler), bodyLimit));
  else if (method == "DELETE") svr.Delete(pattern, withDeclaredBody(std::move(handler), bodyLimit));
}

// The methods httplib dispatches to handlers (HEAD goes to GET's).
const std::set<std::string> kRoutedMethods = {"GET", "HEAD", "POST", "PUT", "PATCH", "DELETE"};

// A well-formed HTTP/1.x request line's version and origin-form path (not `PRI * HTTP/2.0`, not
// a lone word): only such a request is answered as being for a route or for no route.
bool isHttp1Target(const std::string& version, const std::string& path) {
  return (version == "HTTP/1.1" || version == "HTTP/1.0") && !path.empty() && path[0] == '/';
}

// The Allow header of a path pattern: its methods, and HEAD where it has GET.
std::string allowHeader(const std::vector<Route>& routes, const std::string& pattern) {
  std::set<std::string> methods;
  for (const Route& r : routes)
    if (r.pattern == pattern) methods.insert(r.method);
  if (methods.count("GET")) methods.insert("HEAD");
  std::string allow;
  for (const std::string& m : methods) allow += (allow.empty() ? "" : ", ") + m;
  return allow;
}

bool allows(const std::string& allowHeader, const std::string& method) {
  size_t at = 0;
  while (at <= allowHeader.size()) {
    const size_t end = std::min(allowHeader.find(", ", at), allowHeader.size());
    if (allowHeader.compare(at, end - at, method) == 0) return true;
    at = end + 2;
  }
  return false;
}

void setCorsHeaders(httplib::Response& res, const std::string& origin) {
  res.set_header("Access-Control-Allow-Origin", origin);
  if (origin != "*") res.set_header("Vary", "Origin");
  res.set_header("Access-Control-Expose-Headers",
                 "Location, Retry-After, Content-Location, Idempotent-Replayed, X-Specula-Job-Id, "
                 "X-Specula-Render-Status, X-Specula-Render-Seconds, X-Specula-Partial, X-Specula-Progress, "
                 "X-Request-Id");
}

// httplib's own answers (no route, or a request it could not read) get a type of the catalogue.
api::Problem problemForBareError(const httplib::Request& req, int status, const cli::ServeConfig& config) {
  switch (status) {
    case 400: return problems::invalidParameter("the request is malformed");
    case 404: return problems::notFound("no route for " + req.method + " " + req.path);
    case 405: return problems::methodNotAllowed(req.method, "");
    case 413: return problems::payloadTooLarge(config.maxBodyBytes);
    case 408: return problems::requestTimeout(config.headTimeoutS, config.bodyTimeoutS);
    case 414: return problems::uriTooLong(kMaxRequestLine);
    case 416: return problems::rangeNotSatisfiable();
    case 431: return problems::headersTooLarge(kMaxHeaderFields, kMaxHeaderLine, kMaxHeaderBytes);
    case 500: return problems::internalError("the request could not be answered");
    case 503: return problems::serviceUnavailable();
    default: return problems::otherError(status);
  }
}

// The checks before routing: 405 for a method the path lacks, framing, CORS preflight, 404 for an
// unknown method on an unknown path, the bearer token. Handled: `res` is the answer.
httplib::Server::HandlerResponse screenRequest(const RouteMatcher& matcher, const cli::ServeConfig& config,
                                               const httplib::Request& req, httplib::Response& res) {
  const Route* route = matcher.find(req.path);
  // A method the path does not have is a 405 before anything about the request's framing (a GET
  // with a body on a POST-only path): its body is not read, so nothing can follow it.
  if (route && req.method != "OPTIONS" && !allows(matcher.allow.at(route->pattern), req.method)) {
    http::sendProblem(res, problems::methodNotAllowed(req.method, matcher.allow.at(route->pattern)));
    return httplib::Server::HandlerResponse::Handled;
  }
  if (auto problem = framingProblem(req, config.maxBodyBytes)) {
    // The body, if any, cannot be told from a next request: the connection ends after the answer.
    http::sendProblem(res, *problem);
    if (req.get_header_value("Connection") != "close") res.set_header("Connection", "close");
    tCloseAfterResponse = true;
    return httplib::Server::HandlerResponse::Handled;
  }
  if (!config.corsOrigin.empty()) {
    setCorsHeaders(res, config.corsOrigin);
    if (req.method == "OPTIONS") {  // preflight: answered before auth, as browsers send no token
      res.set_header("Access-Control-Allow-Methods", "GET, POST, DELETE, OPTIONS");
      res.set_header("Access-Control-Allow-Headers", "Authorization, Content-Type, Accept, Idempotency-Key");
      res.set_header("Access-Control-Max-Age", "600");
      res.status = 204;
      return httplib::Server::HandlerResponse::Handled;
    }
  }
  // OPTIONS outside a CORS preflight (httplib has no handlers for it) on an unknown path: 404,
  // as for every other method there.
  if (!route && !kRoutedMethods.count(req.method) && isHttp1Target(req.version, req.path)) {
    http::sendProblem(res, problems::notFound("no route for " + req.method + " " + req.path));
    return httplib::Server::HandlerResponse::Handled;
  }
  // On a known path: 405 with Allow, as for the others.
  if (route && !kRoutedMethods.count(req.method)) {
    http::sendProblem(res, problems::methodNotAllowed(req.method, matcher.allow.at(route->pattern)));
    return httplib::Server::HandlerResponse::Handled;
  }
  if (!config.apiToken.empty() && !(route && route->open) && !http::bearerMatches(req, config.apiToken)) {
    http::sendProblem(res, problems::unauthorized());
    return httplib::Server::HandlerResponse::Handled;
  }
  return httplib::Server::HandlerResponse::Unhandled;
}

}  // namespace

void configureServer(GuardedServer& svr, RouteContext& ctx) {
  auto matcher = std::make_shared<RouteMatcher>();
  for (auto* group : {&jobRoutes, &renderRoutes, &opsRoutes, &uiRoutes})
    for (Route& r : (*group)(ctx)) matcher->routes.push_back(std::move(r));
  const cli::ServeConfig& config = ctx.config;
  std::set<std::string> seen;
  for (const Route& r : matcher->routes) {
    addHandler(svr, r.method, r.pattern, r.handler, config.maxBodyBytes);
    if (seen.insert(r.pattern).second) matcher->patterns.emplace_back(std::regex(r.pattern), &r);
  }
  for (const auto& [re, route] : matcher->patterns) matcher->allow[route->pattern] = allowHeader(matcher->routes, route->pattern);

  svr.set_pre_routing_handler([matcher, &config](const httplib::Request& req, httplib::Response& res) {
    markRequestStart();
    assignRequestId(req, res);
    tCloseAfterResponse = false;  // should a response before this one have gone unlogged
    const auto handled = screenRequest(*matcher, config, req, res);
    // Answered before its body was read: were the connection kept, the body would be parsed as the
    // next request.
    if (handled == httplib::Server::HandlerResponse::Handled &&
        (req.has_header("Content-Length") || req.has_header("Transfer-Encoding"))) {
      if (!res.has_header("Connection")) res.set_header("Connection", "close");
      tCloseAfterResponse = true;
    }
    return handled;
  });
  svr.set_error_handler([matcher, &config](const httplib::Request& req, httplib::Response& res) {
    assignRequestId(req, res);  // httplib's own 400, 414 and 416 come before the pre-routing handler
    // A method httplib does not know (QUERY, ...) fails its request-line parse with 400 before any
    // handler runs; on a known path it is a 405 like any other method the path does not have.
    const std::string path = req.path.empty() ? req.target.substr(0, req.target.find('?')) : req.path;
    if (res.status == 400 && res.body.empty() && !req.method.empty() && !kRoutedMethods.count(req.method) &&
        req.method.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZ") == std::string::npos &&
        isHttp1Target(req.version, path)) {
      if (const Route* route = matcher->find(path)) {
        http::sendProblem(res, problems::methodNotAllowed(req.method, matcher->allow.at(route->pattern)));
      } else {
        http::sendProblem(res, problems::notFound("no route for " + req.method + " " + path));
      }
      tCloseAfterResponse = true;  // its header lines were never read
    } else if (res.body.empty() && !res.content_length_) {
      // A body that did not arrive by its deadline: httplib's read failed, and it says 400.
      if (res.status == 400 && requestTimedOut()) res.status = 408;
      http::sendProblem(res, problemForBareError(req, res.status, config));
      // httplib's own 400 and 414: a request it could not parse or read; the stream is lost.
      if (res.status == 400 || res.status == 408 || res.status == 414) tCloseAfterResponse = true;
    }
    if (tCloseAfterResponse) res.set_header("Connection", "close");
  });
  svr.set_exception_handler([](const httplib::Request& req, httplib::Response& res, std::exception_ptr ep) {
    std::string what = "unknown error";
    try {
      std::rethrow_exception(ep);
    } catch (const BackendUnavailable& e) {  // the cluster's database is out of reach: try again later
      writeLog("backend unavailable", {{"request_id", assignRequestId(req, res)}, {"path", req.path}, {"error", e.what()}});
      return http::sendProblem(res, problems::backendUnavailable(e.what()));
    } catch (const std::exception& e) {
      what = e.what();
    } catch (...) {
    }
    writeLog("internal error", {{"request_id", assignRequestId(req, res)}, {"path", req.path}, {"error", what}});
    http::sendProblem(res, problems::internalError(what));
  });
  svr.set_logger([matcher, &ctx](const httplib::Request& req, const httplib::Response& res) {
    std::string pathId;
    const Route* route = matcher->find(req.path, &pathId);
    AccessRecord r;
    r.time = std::chrono::system_clock::now();
    r.requestId = res.get_header_value(kRequestIdHeader);
    r.method = req.method;
    r.path = req.path;
    r.route = route ? route->label : "unmatched";
    r.status = res.status;
    r.bytes = res.body.empty() ? res.content_length_ : res.body.size();
    const double seconds = takeRequestSeconds();
    r.ms = seconds * 1000;
    r.remote = req.remote_addr;
    r.jobId = jobIdOf(res, pathId);
    ctx.metrics.countRequest(r.route, methodLabel(r.method), r.status, seconds);
    logAccess(r);
    if (tCloseAfterResponse) closeConnectionAfterResponse();
    tCloseAfterResponse = false;
  });

  svr.set_payload_max_length(config.maxBodyBytes);
  svr.rejectionResponse = [&ctx](Rejection why, const std::string& remote) {
    const cli::ServeConfig& config = ctx.config;
    httplib::Request req;
    req.remote_addr = remote;
    httplib::Response res;
    assignRequestId(req, res);
    switch (why) {
      case Rejection::requestLineTooLong: http::sendProblem(res, problems::uriTooLong(kMaxRequestLine)); break;
      case Rejection::headTooLarge:
        http::sendProblem(res, problems::headersTooLarge(kMaxHeaderFields, kMaxHeaderLine, kMaxHeaderBytes));
        break;
      case Rejection::bareLineFeed:
        http::sendProblem(res, problems::invalidParameter("every line of a request head must end in CRLF"));
        break;
      case Rejection::headTimeout:
        http::sendProblem(res, problems::requestTimeout(config.headTimeoutS, config.bodyTimeoutS));
        break;
      case Rejection::tooManyConnections: http::sendProblem(res, problems::tooManyConnections(config.maxConnections)); break;
    }
    if (!config.corsOrigin.empty()) setCorsHeaders(res, config.corsOrigin);
    AccessRecord r;
    r.time = std::chrono::system_clock::now();
    r.requestId = res.get_header_value(kRequestIdHeader);
    r.route = "unmatched";
    r.status = res.status;
    r.bytes = res.body.size();
    r.remote = remote;
    ctx.metrics.countRequest(r.route, "other", r.status, 0);
    logAccess(r);
    std::string out = "HTTP/1.1 " + std::to_string(res.status) + " " + httplib::status_message(res.status) + "\r\n";
    for (const auto& [name, value] : res.headers) out += name + ": " + value + "\r\n";
    out += "Content-Length: " + std::to_string(res.body.size()) + "\r\nConnection: close\r\n\r\n" + res.body;
    return out;
  };
}

}  // namespace specula::server
