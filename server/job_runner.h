#pragma once
// What a worker does with one job: build the Embree scene, render with progress and
// cancellation (a client, shutdown, or the server's hard time limit), encode the image.
// Every failure becomes the job's outcome; nothing escapes to the worker thread.
#include <cstddef>
#include <functional>

#include "server/job.h"

namespace specula::server {

struct RunSettings {
  int threads = 1;           // render threads
  double timeLimitS = 0;     // hard cap from start to finish; 0 = none
  size_t maxSceneMemoryBytes = 0;  // Embree memory a scene's build may use; 0 = no cap
};

// Requires job.start() to have handed over `scene`. Reports the render's seconds and rays
// through `onRendered` (for the metrics) and returns the outcome for Job::finish.
JobOutcome runJob(Job& job, SceneDesc scene, const RunSettings& settings,
                  const std::function<void(const RenderStats&)>& onRendered);

}  // namespace specula::server
