#include "server/job_runner.h"

#include <chrono>
#include <exception>

#include "core/embree/embree_errors.h"
#include "core/image/image_io.h"
#include "core/scene/prepared_scene.h"

namespace specula::server {
namespace {

JobOutcome renderError(const std::string& what, const char* reason = "render_error") {
  JobOutcome o;
  o.state = api::JobState::Failed;
  o.error = api::JobError{reason, what};
  return o;
}

}  // namespace

JobOutcome runJob(Job& job, SceneDesc scene, const RunSettings& settings,
                  const std::function<void(const RenderStats&)>& onRendered) {
  const auto start = std::chrono::steady_clock::now();
  auto overTime = [&] {
    return settings.timeLimitS > 0 &&
           std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() > settings.timeLimitS;
  };
  try {
    const PreparedScene prepared(scene, settings.maxSceneMemoryBytes);
    if (overTime()) job.requestCancel(CancelReason::TimeLimit);

    RenderOptions options;
    options.threads = settings.threads;
    options.cancel = job.cancelFlag();
    options.onProgress = [&](const RenderProgress& p) {
      job.progress(p);
      if (overTime()) job.requestCancel(CancelReason::TimeLimit);
    };
    auto renderer = std::make_shared<Renderer>(prepared, std::move(options));
    // The film lives inside the renderer: an aliasing pointer keeps the renderer alive for a
    // preview that is still encoding after the render ended.
    job.attachFilm(std::shared_ptr<const Film>(renderer, &renderer->film()));
    const RenderStats stats = renderer->run();
    if (onRendered) onRendered(stats);
    if (stats.status == RenderStatus::Canceled) return canceledOutcome(job.cancelReason(), settings.timeLimitS);

    const ImageSettings& image = scene.image;
    JobOutcome o;
    o.state = api::JobState::Succeeded;
    o.image = std::make_shared<const std::vector<unsigned char>>(
        encodeImage(renderer->film().image(), image.format, image.exposure, image.tonemap));
    o.result = api::JobResult{stats.status == RenderStatus::TimeLimit ? "time_limit" : "completed", stats.seconds,
                              stats.rays, stats.samples, uint64_t(o.image->size()), std::nullopt};
    if (stats.estimatedRelError >= 0) o.result->errorEstimate = stats.estimatedRelError;
    return o;
  } catch (const SceneMemoryLimitError& e) {
    return renderError(std::string(e.what()) + ", the server's --max-scene-memory-mb", "memory_limit");
  } catch (const std::exception& e) {
    return renderError(e.what());
  } catch (...) {
    return renderError("unknown error");
  }
}

}  // namespace specula::server
