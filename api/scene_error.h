#pragma once
// What is wrong with a scene document: one issue per offending value, named by JSON Pointer.
#include <stdexcept>
#include <string>
#include <vector>

namespace specula::api {

struct SceneIssue {
  std::string pointer;  // RFC 6901 JSON Pointer of the offending value; "" is the whole document
  std::string message;  // what was expected, e.g. `must be > 0, got -1`
};

// Thrown by the loader with every issue found, in the order the loader visits the document.
// what() is one "POINTER: MESSAGE" line per issue (just "MESSAGE" when the pointer is "").
class SceneError : public std::runtime_error {
 public:
  explicit SceneError(std::vector<SceneIssue> issues);
  const std::vector<SceneIssue>& issues() const { return issues_; }

 private:
  std::vector<SceneIssue> issues_;
};

// "POINTER: MESSAGE" lines joined by '\n'.
std::string formatIssues(const std::vector<SceneIssue>& issues);

}  // namespace specula::api
