#pragma once
// The job status document of the HTTP API (schema JobStatus in api/openapi.yaml): what the server
// answers for GET /v1/jobs/{id}, streams as SSE events and persists for finished jobs.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "core/image/tonemap.h"

namespace specula::api {

enum class JobState { Queued, Running, Succeeded, Failed, Canceled };

const char* jobStateName(JobState state);  // "queued", "running", ...
std::optional<JobState> parseJobState(std::string_view name);
inline bool isTerminal(JobState s) { return s != JobState::Queued && s != JobState::Running; }

const char* imageFormatName(ImageFormat format);  // "png" | "exr"
const char* imageMediaType(ImageFormat format);   // "image/png" | "image/x-exr"

// Monotone: samples, tiles and fraction only grow. fraction is the share of the way to the end
// (core/render/render_eta.h): of the samples planned, or for an adaptive render of the samples it is
// forecast to take, or of the time limit when that ends it first; 1 once succeeded.
struct JobProgress {
  int64_t samplesDone = 0, samplesPlanned = 0;
  int64_t tilesDone = 0, tilesTotal = 0;
  uint64_t rays = 0;
  double elapsedS = 0;
  double fraction = 0;
  std::optional<double> etaS;           // seconds left; unknown while queued and until timed
  std::optional<double> errorEstimate;  // the image's estimated relative RMSE so far, where honest
};

// Present when the job succeeded.
struct JobResult {
  std::string renderStatus = "completed";  // "completed" | "time_limit" (the scene's own time_limit_s)
  double renderSeconds = 0;
  uint64_t rays = 0;
  int64_t samples = 0;
  uint64_t imageBytes = 0;
  std::optional<double> errorEstimate;  // the final image's estimated relative RMSE, where honest
};

// Present when the job failed or was canceled. reason is one of: "interrupted" (the server stopped
// while the job was queued or running), "time_limit" (the server's --job-time-limit),
// "render_error", "memory_limit" (the scene's build needed more than --max-scene-memory-mb), "canceled" (a client asked), "client_disconnected" (synchronous render),
// "shutdown" (the server stopped before the job finished).
struct JobError {
  std::string reason;
  std::string message;
};

struct JobStatus {
  std::string id;
  JobState state = JobState::Queued;
  int queuePosition = 0;  // 1 = next to start; 0 when not queued
  std::optional<double> queueEtaS;  // queued: seconds until a worker is expected to start it
  int width = 0, height = 0;
  ImageFormat format = ImageFormat::Png;
  JobProgress progress;
  std::optional<JobResult> result;
  std::optional<JobError> error;
  double createdAt = 0;  // unix seconds
  std::optional<double> startedAt, finishedAt;
  std::optional<std::string> storageError;  // finished, but the store could not save it (why)
};

nlohmann::json toJson(const JobStatus& status);
// The inverse of toJson (links are ignored); throws std::exception on a malformed document.
JobStatus jobStatusFromJson(const nlohmann::json& doc);

// RFC 3339 UTC with milliseconds, e.g. "2024-05-01T12:00:00.250Z"; and back (nullopt if malformed).
std::string formatTimestamp(double unixSeconds);
std::optional<double> parseTimestamp(std::string_view text);

}  // namespace specula::api
