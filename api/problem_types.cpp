#include "api/problem_types.h"

#include <stdexcept>

namespace specula::api {

const std::vector<ProblemType>& problemTypes() {
  static const std::vector<ProblemType> kTypes = {
      {"invalid-json", 400, "Request body is not valid JSON"},
      {"invalid-scene", 400, "Scene document is invalid"},
      {"invalid-parameter", 400, "Invalid request parameter"},
      {"bad-request", 400, "Bad request"},  // a 4xx httplib answers by itself with no type of its own
      {"unauthorized", 401, "Missing or wrong bearer token"},
      {"not-found", 404, "Not found"},
      {"method-not-allowed", 405, "Method not allowed"},
      {"not-acceptable", 406, "No acceptable representation"},
      {"request-timeout", 408, "Request not received in time"},
      {"image-not-ready", 409, "Image not ready"},
      {"no-image", 409, "Job has no image"},
      {"job-finished", 409, "Job already finished"},
      {"payload-too-large", 413, "Request body too large"},
      {"image-too-large", 413, "Image too large"},
      {"scene-too-large", 413, "Scene too large to build"},
      {"uri-too-long", 414, "Request target too long"},
      {"unsupported-media-type", 415, "Unsupported media type"},
      {"range-not-satisfiable", 416, "Range not satisfiable"},
      {"idempotency-key-reused", 422, "Idempotency key reused"},
      {"queue-full", 429, "Job queue is full"},
      {"headers-too-large", 431, "Request header fields too large"},
      {"render-failed", 500, "Render failed"},
      {"internal", 500, "Internal server error"},  // also any other 5xx
      {"shutting-down", 503, "Server is shutting down"},
      {"storage-unavailable", 503, "Job storage is unavailable"},
      {"service-unavailable", 503, "Service unavailable"},
  };
  return kTypes;
}

std::vector<std::string> problemSlugs() {
  std::vector<std::string> out;
  for (const ProblemType& t : problemTypes()) out.emplace_back(t.slug);
  return out;
}

const ProblemType& problemType(std::string_view slug) {
  for (const ProblemType& t : problemTypes())
    if (slug == t.slug) return t;
  throw std::logic_error("problem type \"" + std::string(slug) + "\" is not in the catalogue");
}

}  // namespace specula::api
