#pragma once
// Small pieces every route uses: JSON and problem responses, bearer-token check, content
// negotiation for images, and reading a scene document from a request body.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include <httplib.h>
#include <nlohmann/json.hpp>

#include "api/problem.h"
#include "core/scene/scene_desc.h"
#include "server/body_digest.h"
#include "server/job_backend.h"
#include "server/serve_config.h"

namespace specula::server::http {

void sendJson(httplib::Response& res, int status, const nlohmann::json& body);
// The document gets a member `request_id`: the X-Request-Id already set on `res`.
void sendProblem(httplib::Response& res, const api::Problem& problem);
void sendImage(httplib::Response& res, const std::vector<unsigned char>& bytes, ImageFormat format);

// "Authorization: Bearer <token>", compared in time independent of where the strings differ.
bool bearerMatches(const httplib::Request& req, const std::string& token);

// The image format to answer with, given the Accept header: `preferred` unless the header ranks
// the other one higher; nullopt when it accepts neither (406).
std::optional<ImageFormat> negotiateImage(const std::string& accept, ImageFormat preferred);

// A truthy query flag: absent or "0"/"false" -> false, "1"/"true" -> true, else a 400 problem.
std::variant<bool, api::Problem> queryFlag(const httplib::Request& req, const char* name);

struct SceneRequest {
  SceneSubmission submission;
  BodyDigest digest;  // of the body, for Idempotency-Key replays
};
// How the server parses a scene: its asset folder and limits (the pixel limit is checked apart,
// to answer 413 rather than 400).
api::LoadOptions sceneLoadOptions(const cli::ServeConfig& config);
// Content-Type must be application/json (415); the body must parse (400 invalid-json) and be a
// valid scene under the configured limits (400 invalid-scene with pointers, 413 image-too-large).
// In cluster mode the submission also keeps the body and the files the scene named, as read.
std::variant<SceneRequest, api::Problem> readSceneRequest(const httplib::Request& req, const cli::ServeConfig& config);

}  // namespace specula::server::http
