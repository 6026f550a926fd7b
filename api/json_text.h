#pragma once
// JSON text -> nlohmann::json with the checks a DOM parse alone cannot make: repeated keys
// (which a parser silently collapses to one) and absurd nesting. Syntax errors become issues.
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/scene_error.h"

namespace specula::api {

constexpr int kMaxJsonDepth = 64;

// On success returns true; `issues` may still hold repeated-key issues (the document is usable).
// On a syntax error returns false with one issue at pointer "": `invalid JSON at line L, column C: ...`.
bool parseJsonText(std::string_view text, nlohmann::json& out, std::vector<SceneIssue>& issues);

}  // namespace specula::api
