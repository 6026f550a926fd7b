#pragma once
// RFC 9457 problem details: every error the HTTP API answers is one of these, served as
// application/problem+json. The factories below make them; api/problem_types.h is the single list
// of problem types, each a stable URI (kProblemTypeBase + slug) documented in api/openapi.yaml.
#include <string>

#include <nlohmann/json.hpp>

#include "api/scene_error.h"

namespace specula::api {

inline constexpr const char* kProblemTypeBase = "https://specula.dev/problems/";
inline constexpr const char* kProblemMediaType = "application/problem+json";

struct Problem {
  int status = 500;
  std::string slug;    // the type URI is kProblemTypeBase + slug
  std::string title;   // short, the same for every instance of the type
  std::string detail;  // this occurrence
  nlohmann::json extensions = nlohmann::json::object();  // extra members (errors, pointer, job_id, ...)
  int retryAfterS = 0;  // > 0: the response carries Retry-After (not part of the body)

  nlohmann::json toJson() const;
};

namespace problems {

// 400: the body is not JSON at all / is JSON but breaks the scene format. Both carry
// `errors: [{pointer, message}]` and `pointer` (the first error's).
Problem invalidJson(const SceneError& error);
Problem invalidScene(const SceneError& error);
Problem invalidParameter(const std::string& detail);            // 400: a query parameter or header
Problem unauthorized();                                         // 401
Problem notFound(const std::string& detail);                    // 404
Problem methodNotAllowed(const std::string& method, const std::string& allow);  // 405; allow "": unknown
Problem notAcceptable(const std::string& detail);               // 406
Problem imageNotReady(const std::string& jobId, const std::string& state);     // 409: queued / running
Problem noImage(const std::string& jobId, const std::string& state);           // 409: failed / canceled
Problem jobFinished(const std::string& jobId, const std::string& state);       // 409: cancel too late
Problem payloadTooLarge(unsigned long long limitBytes);         // 413: request body
Problem imageTooLarge(long long pixels, long long limit);       // 413: width x height over the limit
Problem unsupportedMediaType(const std::string& got);           // 415
Problem headersTooLarge(size_t maxFields, size_t maxLineBytes, size_t maxBytes);  // 431
Problem uriTooLong(size_t maxBytes);                              // 414
Problem requestTimeout(long long headS, long long bodyS);         // 408: head or body not in time
Problem rangeNotSatisfiable();                                  // 416: a Range header httplib cannot parse
Problem idempotencyKeyReused(const std::string& jobId);         // 422
Problem queueFull(int retryAfterS);                             // 429
// 500 render-failed; 413 scene-too-large when the reason is memory_limit (--max-scene-memory-mb).
Problem renderFailed(const std::string& jobId, const std::string& reason, const std::string& message);
Problem internalError(const std::string& detail);               // 500
Problem shuttingDown();                                         // 503
Problem backendUnavailable(const std::string& detail);          // 503: the cluster's database is out of reach
Problem storageUnavailable(const std::string& detail);          // 503: the job cannot be recorded in --data-dir
Problem serviceUnavailable();                                   // 503: answered by httplib, not by a route
Problem tooManyConnections(size_t max);                         // 503: at the connection bound
// Any other status an HTTP layer answers by itself: bad-request (4xx) or internal (5xx), with
// `status` the given one.
Problem otherError(int status);

}  // namespace problems
}  // namespace specula::api
