#pragma once
// Helpers for the scene loader's tests (tests/unit/scene_loader_*_test.cpp): the smallest valid
// scene to break, the issues (JSON Pointer and message) a broken one is refused with, and a gtest
// check that there is exactly the one issue expected.
#include <gtest/gtest.h>

#include <string>
#include <string_view>
#include <vector>

#include "api/scene_loader.h"

namespace specula::test {

// The scene the tests start from: a 4 x 2 image, a camera, no objects.
inline nlohmann::json minimalScene() {
  return {{"image", {{"width", 4}, {"height", 2}}},
          {"camera", {{"position", {0, 0, 5}}, {"look_at", {0, 0, 0}}}},
          {"objects", nlohmann::json::array()}};
}

// Where a position of the scene's JSON lands in the loaded SceneDesc: relative to the camera.
inline Vec3 cameraRelative(const SceneDesc& s, Vec3 world) {
  return (DVec3(world) - s.camera.worldPosition).toFloat();
}

// The issues parseScene refuses doc with; none if it loads.
inline std::vector<api::SceneIssue> issuesOf(const nlohmann::json& doc, const api::LoadOptions& options = {}) {
  try {
    api::parseScene(doc, options);
  } catch (const api::SceneError& e) {
    return e.issues();
  }
  return {};
}

// The same for a scene given as text (JSON syntax errors, repeated keys).
inline std::vector<api::SceneIssue> textIssues(std::string_view text) {
  try {
    api::parseSceneText(text, {});
  } catch (const api::SceneError& e) {
    return e.issues();
  }
  return {};
}

// The SceneError's what() for doc; empty if it loads.
inline std::string whatOf(const nlohmann::json& doc) {
  try {
    api::parseScene(doc, {});
  } catch (const api::SceneError& e) {
    return e.what();
  }
  return "";
}

// Exactly one issue, at `pointer`, whose message contains `text`; on failure, every issue found.
inline ::testing::AssertionResult onlyIssue(const nlohmann::json& doc, const std::string& pointer,
                                            const std::string& text, const api::LoadOptions& options = {}) {
  const auto issues = issuesOf(doc, options);
  if (issues.size() == 1 && issues[0].pointer == pointer && issues[0].message.find(text) != std::string::npos)
    return ::testing::AssertionSuccess();
  auto failure = ::testing::AssertionFailure() << "expected one issue " << pointer << ": ..." << text
                                               << "...; got " << issues.size() << ":";
  for (const auto& i : issues) failure << "\n  " << i.pointer << ": " << i.message;
  return failure;
}

}  // namespace specula::test
