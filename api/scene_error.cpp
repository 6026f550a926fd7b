#include "api/scene_error.h"

namespace specula::api {

std::string formatIssues(const std::vector<SceneIssue>& issues) {
  std::string out;
  for (const SceneIssue& issue : issues) {
    if (!out.empty()) out += '\n';
    if (!issue.pointer.empty()) out += issue.pointer + ": ";
    out += issue.message;
  }
  return out;
}

SceneError::SceneError(std::vector<SceneIssue> issues)
    : std::runtime_error(formatIssues(issues)), issues_(std::move(issues)) {}

}  // namespace specula::api
