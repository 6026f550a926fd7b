#include "api/job_status.h"

#include <cmath>
#include <cstdio>
#include <ctime>
#include <stdexcept>

namespace specula::api {
namespace {

constexpr std::pair<JobState, const char*> kStateNames[] = {
    {JobState::Queued, "queued"},       {JobState::Running, "running"},   {JobState::Succeeded, "succeeded"},
    {JobState::Failed, "failed"},       {JobState::Canceled, "canceled"},
};

ImageFormat parseFormat(const std::string& name) {
  if (name == "png") return ImageFormat::Png;
  if (name == "exr") return ImageFormat::Exr;
  throw std::runtime_error("unknown image format \"" + name + "\"");
}

void putTime(nlohmann::json& j, const char* key, const std::optional<double>& t) {
  if (t) j[key] = formatTimestamp(*t);
}

nlohmann::json orNull(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }

std::optional<double> optionalNumber(const nlohmann::json& j, const char* key) {
  if (!j.contains(key) || j.at(key).is_null()) return std::nullopt;
  return j.at(key).get<double>();
}

std::optional<double> getTime(const nlohmann::json& j, const char* key) {
  if (!j.contains(key)) return std::nullopt;
  auto t = parseTimestamp(j.at(key).get<std::string>());
  if (!t) throw std::runtime_error(std::string("malformed timestamp in \"") + key + "\"");
  return t;
}

}  // namespace

const char* jobStateName(JobState state) {
  for (const auto& [s, name] : kStateNames)
    if (s == state) return name;
  return "unknown";
}

std::optional<JobState> parseJobState(std::string_view name) {
  for (const auto& [s, n] : kStateNames)
    if (name == n) return s;
  return std::nullopt;
}

const char* imageFormatName(ImageFormat format) { return format == ImageFormat::Exr ? "exr" : "png"; }
const char* imageMediaType(ImageFormat format) { return format == ImageFormat::Exr ? "image/x-exr" : "image/png"; }

nlohmann::json toJson(const JobStatus& s) {
  nlohmann::json j;
  j["id"] = s.id;
  j["state"] = jobStateName(s.state);
  if (s.state == JobState::Queued) {
    j["queue_position"] = s.queuePosition;
    j["queue_eta_s"] = orNull(s.queueEtaS);
  }
  j["image"] = {{"width", s.width}, {"height", s.height}, {"format", imageFormatName(s.format)}};
  const JobProgress& p = s.progress;
  j["progress"] = {{"fraction", p.fraction},       {"samples_done", p.samplesDone}, {"samples_planned", p.samplesPlanned},
                   {"tiles_done", p.tilesDone},    {"tiles_total", p.tilesTotal},   {"rays", p.rays},
                   {"elapsed_s", p.elapsedS},      {"eta_s", orNull(p.etaS)},       {"error_estimate", orNull(p.errorEstimate)}};
  if (s.result)
    j["result"] = {{"render_status", s.result->renderStatus}, {"render_seconds", s.result->renderSeconds},
                   {"rays", s.result->rays}, {"samples", s.result->samples}, {"image_bytes", s.result->imageBytes},
                   {"error_estimate", orNull(s.result->errorEstimate)}};
  if (s.error) j["error"] = {{"reason", s.error->reason}, {"message", s.error->message}};
  if (s.storageError) j["storage_error"] = *s.storageError;
  putTime(j, "created_at", s.createdAt);
  putTime(j, "started_at", s.startedAt);
  putTime(j, "finished_at", s.finishedAt);
  const std::string self = "/v1/jobs/" + s.id;
  j["links"] = {{"self", self}, {"image", self + "/image"}, {"events", self + "/events"}};
  return j;
}

JobStatus jobStatusFromJson(const nlohmann::json& j) {
  JobStatus s;
  s.id = j.at("id").get<std::string>();
  const auto state = parseJobState(j.at("state").get<std::string>());
  if (!state) throw std::runtime_error("unknown job state");
  s.state = *state;
  s.queuePosition = j.value("queue_position", 0);
  const auto& image = j.at("image");
  s.width = image.at("width").get<int>();
  s.height = image.at("height").get<int>();
  s.format = parseFormat(image.at("format").get<std::string>());
  const auto& p = j.at("progress");
  s.progress.fraction = p.at("fraction").get<double>();
  s.progress.samplesDone = p.at("samples_done").get<int64_t>();
  s.progress.samplesPlanned = p.at("samples_planned").get<int64_t>();
  s.progress.tilesDone = p.at("tiles_done").get<int64_t>();
  s.progress.tilesTotal = p.at("tiles_total").get<int64_t>();
  s.progress.rays = p.at("rays").get<uint64_t>();
  s.progress.elapsedS = p.at("elapsed_s").get<double>();
  s.progress.etaS = optionalNumber(p, "eta_s");  // absent in documents stored by older versions
  s.progress.errorEstimate = optionalNumber(p, "error_estimate");
  if (j.contains("result")) {
    const auto& r = j.at("result");
    s.result = JobResult{r.at("render_status").get<std::string>(), r.at("render_seconds").get<double>(),
                         r.at("rays").get<uint64_t>(), r.at("samples").get<int64_t>(),
                         r.at("image_bytes").get<uint64_t>(), optionalNumber(r, "error_estimate")};
  }
  if (j.contains("error"))
    s.error = JobError{j.at("error").at("reason").get<std::string>(), j.at("error").at("message").get<std::string>()};
  if (j.contains("storage_error")) s.storageError = j.at("storage_error").get<std::string>();
  const auto created = getTime(j, "created_at");
  if (!created) throw std::runtime_error("missing created_at");
  s.createdAt = *created;
  s.startedAt = getTime(j, "started_at");
  s.finishedAt = getTime(j, "finished_at");
  return s;
}

std::string formatTimestamp(double unixSeconds) {
  const double whole = std::floor(unixSeconds);
  const std::time_t t = std::time_t(whole);
  int ms = int(std::lround((unixSeconds - whole) * 1000.0));
  if (ms > 999) ms = 999;
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday,
                tm.tm_hour, tm.tm_min, tm.tm_sec, ms);
  return buf;
}

std::optional<double> parseTimestamp(std::string_view text) {
  std::tm tm{};
  int ms = 0, used = 0;
  const std::string s(text);
  if (std::sscanf(s.c_str(), "%4d-%2d-%2dT%2d:%2d:%2d.%3dZ%n", &tm.tm_year, &tm.tm_mon, &tm.tm_mday, &tm.tm_hour,
                  &tm.tm_min, &tm.tm_sec, &ms, &used) != 7 ||
      size_t(used) != s.size())
    return std::nullopt;
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  return double(timegm(&tm)) + ms / 1000.0;
}

}  // namespace specula::api
