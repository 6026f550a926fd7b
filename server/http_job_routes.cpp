// /v1/jobs: submit, list, status, cancel, delete, image (final or partial), events.
#include <algorithm>

#include "server/http_routes.h"
#include "server/http_util.h"
#include "server/sse.h"

namespace specula::server {
namespace {

namespace problems = api::problems;
using api::JobState;

constexpr size_t kMaxIdempotencyKey = 255;

// The job named by the path, or a 404 sent.
std::optional<api::JobStatus> findJob(RouteContext& ctx, const httplib::Request& req, httplib::Response& res) {
  const std::string id = req.matches[1];
  std::optional<api::JobStatus> job = isJobId(id) ? ctx.jobs.status(id) : std::nullopt;
  if (!job) http::sendProblem(res, problems::notFound("no job with id \"" + id + "\""));
  return job;
}

void submit(RouteContext& ctx, const httplib::Request& req, httplib::Response& res) {
  if (!ctx.jobs.accepting()) return http::sendProblem(res, problems::shuttingDown());
  JobOrigin origin;
  if (req.has_header("Idempotency-Key")) {
    const std::string key = req.get_header_value("Idempotency-Key");
    const bool visible = std::all_of(key.begin(), key.end(), [](char c) { return c > ' ' && c < 0x7f; });
    if (key.empty() || key.size() > kMaxIdempotencyKey || !visible)
      return http::sendProblem(res, problems::invalidParameter("Idempotency-Key must be 1 to 255 visible ASCII characters"));
    origin.idempotencyKey = key;
  }
  auto parsed = http::readSceneRequest(req, ctx.config);
  if (auto* p = std::get_if<api::Problem>(&parsed)) return http::sendProblem(res, *p);
  auto& scene = std::get<http::SceneRequest>(parsed);
  origin.digest = scene.digest;
  const JobBackend::Submission sub = ctx.jobs.submit(std::move(scene.submission), origin);
  using Admission = JobBackend::Admission;
  switch (sub.admission) {
    case Admission::Accepted:
      res.set_header("Location", "/v1/jobs/" + sub.job->id);
      return http::sendJson(res, 202, api::toJson(*sub.job));
    case Admission::Replayed:
      res.set_header("Location", "/v1/jobs/" + sub.job->id);
      res.set_header("Idempotent-Replayed", "true");
      return http::sendJson(res, 200, api::toJson(*sub.job));
    case Admission::KeyReused:
      return http::sendProblem(res, problems::idempotencyKeyReused(sub.job->id));
    case Admission::QueueFull:
      return http::sendProblem(res, problems::queueFull(ctx.jobs.retryAfterSeconds()));
    case Admission::ShuttingDown:
      return http::sendProblem(res, problems::shuttingDown());
    case Admission::StorageFailed:
      return http::sendProblem(res, problems::storageUnavailable(sub.storageError));
  }
}

void list(RouteContext& ctx, const httplib::Request& req, httplib::Response& res) {
  std::optional<JobState> only;
  if (req.has_param("state")) {
    only = api::parseJobState(req.get_param_value("state"));
    if (!only)
      return http::sendProblem(res, problems::invalidParameter(
                                        "state must be queued, running, succeeded, failed or canceled"));
  }
  nlohmann::json jobs = nlohmann::json::array();
  for (const api::JobStatus& s : ctx.jobs.list())
    if (!only || s.state == *only) jobs.push_back(api::toJson(s));
  http::sendJson(res, 200, {{"jobs", jobs}});
}

void get(RouteContext& ctx, const httplib::Request& req, httplib::Response& res) {
  if (auto job = findJob(ctx, req, res)) http::sendJson(res, 200, api::toJson(*job));
}

void cancel(RouteContext& ctx, const httplib::Request& req, httplib::Response& res) {
  const std::string id = req.matches[1];
  const JobBackend::Cancel c = isJobId(id) ? ctx.jobs.cancel(id, CancelReason::Client) : JobBackend::Cancel::NotFound;
  // The status after the request: a running job stops within one tile; its state says canceled once it has.
  const std::optional<api::JobStatus> s = c == JobBackend::Cancel::NotFound ? std::nullopt : ctx.jobs.status(id);
  if (!s) return http::sendProblem(res, problems::notFound("no job with id \"" + id + "\""));
  if (c == JobBackend::Cancel::Finished) return http::sendProblem(res, problems::jobFinished(id, api::jobStateName(s->state)));
  http::sendJson(res, 202, api::toJson(*s));
}

void remove(RouteContext& ctx, const httplib::Request& req, httplib::Response& res) {
  const std::string id = req.matches[1];
  if (!isJobId(id) || !ctx.jobs.remove(id)) return http::sendProblem(res, problems::notFound("no job with id \"" + id + "\""));
  res.status = 204;
}

void image(RouteContext& ctx, const httplib::Request& req, httplib::Response& res) {
  const auto partial = http::queryFlag(req, "partial");
  const auto job = findJob(ctx, req, res);
  if (!job) return;
  if (auto* p = std::get_if<api::Problem>(&partial)) return http::sendProblem(res, *p);
  const api::JobStatus& s = *job;
  const std::string state = api::jobStateName(s.state);
  const auto format = http::negotiateImage(req.get_header_value("Accept"), s.format);
  if (s.state == JobState::Succeeded) {
    if (!format || *format != s.format)
      return http::sendProblem(res, problems::notAcceptable(std::string("the image of this job is ") +
                                                            api::imageMediaType(s.format)));
    const ImageBytes bytes = ctx.jobs.image(s.id);
    if (!bytes) return http::sendProblem(res, problems::internalError("the image of job " + s.id + " is missing"));
    res.set_header("Cache-Control", "private, max-age=31536000, immutable");
    return http::sendImage(res, *bytes, s.format);
  }
  if (s.state == JobState::Running && std::get<bool>(partial)) {
    if (!format) return http::sendProblem(res, problems::notAcceptable("previews are image/png or image/x-exr"));
    if (const auto preview = ctx.jobs.preview(s.id, *format)) {
      res.set_header("Cache-Control", "no-store");
      res.set_header("X-Specula-Partial", "true");
      res.set_header("X-Specula-Progress", std::to_string(preview->progress));
      return http::sendImage(res, preview->bytes, *format);
    }
  }
  if (!api::isTerminal(s.state)) return http::sendProblem(res, problems::imageNotReady(s.id, state));
  http::sendProblem(res, problems::noImage(s.id, state));
}

void events(RouteContext& ctx, const httplib::Request& req, httplib::Response& res) {
  if (auto job = findJob(ctx, req, res)) streamJobEvents(res, job->id, ctx.jobs);
}

}  // namespace

std::vector<Route> jobRoutes(RouteContext& ctx) {
  auto bind = [&ctx](void (*fn)(RouteContext&, const httplib::Request&, httplib::Response&)) {
    return [&ctx, fn](const httplib::Request& req, httplib::Response& res) { fn(ctx, req, res); };
  };
  constexpr const char* kJob = "/v1/jobs/([^/]+)";
  return {
      {"POST", "/v1/jobs", "/v1/jobs", bind(submit)},
      {"GET", "/v1/jobs", "/v1/jobs", bind(list)},
      {"GET", kJob, "/v1/jobs/{id}", bind(get)},
      {"DELETE", kJob, "/v1/jobs/{id}", bind(remove)},
      {"POST", std::string(kJob) + "/cancel", "/v1/jobs/{id}/cancel", bind(cancel)},
      {"GET", std::string(kJob) + "/image", "/v1/jobs/{id}/image", bind(image)},
      {"GET", std::string(kJob) + "/events", "/v1/jobs/{id}/events", bind(events)},
  };
}

}  // namespace specula::server
