#include "api/problem.h"

#include "api/json_reader.h"
#include "api/problem_types.h"

namespace specula::api {

namespace {

// Details quote the client (a Content-Type header, a percent-decoded path, a query value, the
// body around a syntax error): any bytes. The document must be UTF-8, or dumping it throws and
// the client gets a 500 instead of its 4xx.
void makeValidUtf8(nlohmann::json& j) {
  if (j.is_string()) {
    j = validUtf8(j.get_ref<const std::string&>());
  } else if (j.is_structured()) {
    for (auto& item : j) makeValidUtf8(item);
  }
}

}  // namespace

nlohmann::json Problem::toJson() const {
  nlohmann::json j = extensions.is_object() ? extensions : nlohmann::json::object();
  j["type"] = kProblemTypeBase + slug;
  j["title"] = title;
  j["status"] = status;
  if (!detail.empty()) j["detail"] = detail;
  makeValidUtf8(j);
  return j;
}

namespace problems {
namespace {

// Status and title come from the catalogue (api/problem_types.h).
Problem make(const char* slug, std::string detail) {
  const ProblemType& type = problemType(slug);
  Problem p;
  p.status = type.status;
  p.slug = type.slug;
  p.title = type.title;
  p.detail = std::move(detail);
  return p;
}

Problem withIssues(Problem p, const SceneError& error) {
  nlohmann::json list = nlohmann::json::array();
  for (const SceneIssue& issue : error.issues()) list.push_back({{"pointer", issue.pointer}, {"message", issue.message}});
  p.extensions["errors"] = list;
  if (!error.issues().empty()) p.extensions["pointer"] = error.issues().front().pointer;
  return p;
}

Problem forJob(Problem p, const std::string& jobId, const std::string& state) {
  p.extensions["job_id"] = jobId;
  if (!state.empty()) p.extensions["state"] = state;
  return p;
}

}  // namespace

Problem invalidJson(const SceneError& error) {
  return withIssues(make("invalid-json", formatIssues(error.issues())), error);
}

Problem invalidScene(const SceneError& error) {
  const size_t n = error.issues().size();
  return withIssues(make("invalid-scene", std::to_string(n) + (n == 1 ? " error: " : " errors, the first: ") +
                             formatIssues({error.issues().front()})),
                    error);
}

Problem invalidParameter(const std::string& detail) {
  return make("invalid-parameter", detail);
}

Problem unauthorized() {
  return make("unauthorized", "send the header \"Authorization: Bearer <token>\" with the server's API token");
}

Problem notFound(const std::string& detail) { return make("not-found", detail); }

Problem methodNotAllowed(const std::string& method, const std::string& allow) {
  if (allow.empty()) return make("method-not-allowed", method + " is not allowed here");
  Problem p = make("method-not-allowed", method + " is not allowed here; allowed: " + allow);
  p.extensions["allow"] = allow;
  return p;
}

Problem notAcceptable(const std::string& detail) {
  return make("not-acceptable", detail);
}

Problem imageNotReady(const std::string& jobId, const std::string& state) {
  return forJob(make("image-not-ready", "the job is " + state + "; poll its status, or ask for ?partial=1 while it is running"),
                jobId, state);
}

Problem noImage(const std::string& jobId, const std::string& state) {
  return forJob(make("no-image", "the job " + state + " without an image"), jobId, state);
}

Problem jobFinished(const std::string& jobId, const std::string& state) {
  return forJob(make("job-finished", "the job has already " + state), jobId, state);
}

Problem payloadTooLarge(unsigned long long limitBytes) {
  Problem p = make("payload-too-large", "the body exceeds the limit of " + std::to_string(limitBytes) + " bytes");
  p.extensions["limit"] = limitBytes;
  return p;
}

Problem imageTooLarge(long long pixels, long long limit) {
  Problem p = make("image-too-large", "width x height = " + std::to_string(pixels) + " pixels, over the limit of " +
                       std::to_string(limit));
  p.extensions["pointer"] = "/image";
  p.extensions["limit"] = limit;
  return p;
}

Problem unsupportedMediaType(const std::string& got) {
  return make("unsupported-media-type", "the body must be application/json, got " + (got.empty() ? std::string("no Content-Type") : got));
}

Problem headersTooLarge(size_t maxFields, size_t maxLineBytes, size_t maxBytes) {
  Problem p = make("headers-too-large", "a request may have at most " + std::to_string(maxFields) +
                                            " header fields, each line at most " + std::to_string(maxLineBytes) +
                                            " bytes, " + std::to_string(maxBytes) + " bytes in all");
  p.extensions["max_fields"] = maxFields;
  p.extensions["max_line_bytes"] = maxLineBytes;
  p.extensions["max_bytes"] = maxBytes;
  return p;
}

Problem uriTooLong(size_t maxBytes) {
  Problem p = make("uri-too-long", "the request line is longer than " + std::to_string(maxBytes) + " bytes");
  p.extensions["max_bytes"] = maxBytes;
  return p;
}

Problem requestTimeout(long long headS, long long bodyS) {
  Problem p = make("request-timeout", "a request's head must arrive within " + std::to_string(headS) +
                                          " s of its first byte, and its body within " + std::to_string(bodyS) +
                                          " s of its head");
  p.extensions["head_timeout_s"] = headS;
  p.extensions["body_timeout_s"] = bodyS;
  return p;
}

Problem rangeNotSatisfiable() {
  return make("range-not-satisfiable", "the Range header is malformed or asks for no part of the representation");
}

Problem idempotencyKeyReused(const std::string& jobId) {
  return forJob(make("idempotency-key-reused", "this Idempotency-Key was already used for a different request body"),
                jobId, "");
}

Problem queueFull(int retryAfterS) {
  Problem p = make("queue-full", "too many jobs are queued or running; retry later");
  p.retryAfterS = retryAfterS;
  return p;
}

Problem renderFailed(const std::string& jobId, const std::string& reason, const std::string& message) {
  // A scene over the server's build-memory limit is the request's size, not a server fault.
  Problem p = reason == "memory_limit" ? forJob(make("scene-too-large", message), jobId, "")
                                       : forJob(make("render-failed", message), jobId, "");
  p.extensions["reason"] = reason;
  return p;
}

Problem internalError(const std::string& detail) { return make("internal", detail); }

Problem shuttingDown() {
  Problem p = make("shutting-down", "the server accepts no new jobs; retry later");
  p.retryAfterS = 5;
  return p;
}

Problem storageUnavailable(const std::string& detail) {
  Problem p = make("storage-unavailable", "the job could not be recorded: " + detail);
  p.retryAfterS = 30;
  return p;
}

Problem backendUnavailable(const std::string& detail) {
  Problem p = make("service-unavailable", detail + "; retry later");
  p.retryAfterS = 2;
  return p;
}

Problem serviceUnavailable() {
  Problem p = make("service-unavailable", "the server cannot answer this request now; retry later");
  p.retryAfterS = 5;
  return p;
}

Problem tooManyConnections(size_t max) {
  Problem p = make("service-unavailable", "the server is serving its most connections at once (" +
                                              std::to_string(max) + "); retry later");
  p.retryAfterS = 1;
  return p;
}

Problem otherError(int status) {
  Problem p = status >= 500 ? make("internal", "HTTP error " + std::to_string(status))
                            : make("bad-request", "HTTP error " + std::to_string(status));
  p.status = status;
  return p;
}

}  // namespace problems
}  // namespace specula::api
