// POST /v1/render: the synchronous render. The job goes through the same queue as any other (the
// limits and the worker pool apply, and it is listed under /v1/jobs); the handler waits for it and
// answers with the image. A client that hangs up cancels its job.
#include <thread>

#include "server/http_routes.h"
#include "server/http_util.h"

namespace specula::server {
namespace {

namespace problems = api::problems;
using api::JobState;

constexpr auto kPoll = std::chrono::milliseconds(100);

void answer(RouteContext& ctx, httplib::Response& res, const std::string& id) {
  const std::optional<api::JobStatus> status = ctx.jobs.status(id);
  if (!status) return http::sendProblem(res, problems::internalError("job " + id + " was removed before it finished"));
  const api::JobStatus& s = *status;
  res.set_header("X-Specula-Job-Id", s.id);
  if (s.state == JobState::Succeeded) {
    const ImageBytes bytes = ctx.jobs.image(id);
    if (!bytes) return http::sendProblem(res, problems::internalError("the image of job " + s.id + " is missing"));
    res.set_header("Content-Location", "/v1/jobs/" + s.id + "/image");
    res.set_header("X-Specula-Render-Status", s.result->renderStatus);
    res.set_header("X-Specula-Render-Seconds", std::to_string(s.result->renderSeconds));
    return http::sendImage(res, *bytes, s.format);
  }
  const api::JobError error = s.error.value_or(api::JobError{"unknown", "the job ended without a result"});
  if (s.state == JobState::Canceled && error.reason == "shutdown") return http::sendProblem(res, problems::shuttingDown());
  if (s.state == JobState::Canceled) {
    api::Problem p = problems::noImage(s.id, "was canceled");
    p.extensions["reason"] = error.reason;
    return http::sendProblem(res, p);
  }
  http::sendProblem(res, problems::renderFailed(s.id, error.reason, error.message));
}

void render(RouteContext& ctx, const httplib::Request& req, httplib::Response& res) {
  if (!ctx.jobs.accepting()) return http::sendProblem(res, problems::shuttingDown());
  auto parsed = http::readSceneRequest(req, ctx.config);
  if (auto* p = std::get_if<api::Problem>(&parsed)) return http::sendProblem(res, *p);
  auto& request = std::get<http::SceneRequest>(parsed);
  SceneDesc& scene = request.submission.scene;
  const auto format = http::negotiateImage(req.get_header_value("Accept"), scene.image.format);
  if (!format) return http::sendProblem(res, problems::notAcceptable("renders are image/png or image/x-exr"));
  scene.image.format = *format;

  using Admission = JobBackend::Admission;
  const JobBackend::Submission sub = ctx.jobs.submit(std::move(request.submission), JobOrigin{std::nullopt, request.digest});
  if (sub.admission == Admission::QueueFull)
    return http::sendProblem(res, problems::queueFull(ctx.jobs.retryAfterSeconds()));
  if (sub.admission == Admission::StorageFailed)
    return http::sendProblem(res, problems::storageUnavailable(sub.storageError));
  if (sub.admission != Admission::Accepted) return http::sendProblem(res, problems::shuttingDown());

  const std::string id = sub.job->id;
  // A backend that cannot answer for a while (the cluster's database restarting) does not end the
  // wait: the job goes on, and so does the client's request.
  const auto finished = [&] {
    try {
      return ctx.jobs.waitFinished(id, kPoll);
    } catch (const BackendUnavailable&) {
      std::this_thread::sleep_for(kPoll);
      return false;
    }
  };
  while (!finished()) {
    if (req.is_connection_closed()) {
      ctx.jobs.cancel(id, CancelReason::ClientDisconnected);
      res.status = 499;  // nginx's "client closed request", for the access log; nobody reads it
      return;
    }
  }
  answer(ctx, res, id);
}

// POST /v1/validate: the same checks as a render request (content type, size, every rule of the
// scene format, the server's limits), without rendering: 204, or the 400 problem a render gets.
void validate(RouteContext& ctx, const httplib::Request& req, httplib::Response& res) {
  auto parsed = http::readSceneRequest(req, ctx.config);
  if (auto* p = std::get_if<api::Problem>(&parsed)) return http::sendProblem(res, *p);
  res.status = 204;
}

}  // namespace

std::vector<Route> renderRoutes(RouteContext& ctx) {
  return {{"POST", "/v1/render", "/v1/render",
           [&ctx](const httplib::Request& req, httplib::Response& res) { render(ctx, req, res); }},
          {"POST", "/v1/validate", "/v1/validate",
           [&ctx](const httplib::Request& req, httplib::Response& res) { validate(ctx, req, res); }}};
}

}  // namespace specula::server
