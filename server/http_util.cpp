#include "server/http_util.h"

#include "api/asset_file.h"

#include <algorithm>
#include <cctype>
#include <climits>

#include "api/job_status.h"
#include "api/scene_loader.h"
#include "server/request_id.h"

namespace specula::server::http {
namespace {

std::string trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return std::string(s);
}

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// The q-value the Accept header gives `type` ("image/png"): that of its most specific range.
double quality(const std::string& accept, const std::string& type) {
  const std::string major = type.substr(0, type.find('/')) + "/*";
  double q = 0;
  int best = -1;  // specificity: 2 exact, 1 type/*, 0 */*
  size_t start = 0;
  while (start <= accept.size()) {
    size_t end = accept.find(',', start);
    if (end == std::string::npos) end = accept.size();
    const std::string range = accept.substr(start, end - start);
    start = end + 1;
    const std::string media = lower(trim(range.substr(0, range.find(';'))));
    const int spec = media == type ? 2 : media == major ? 1 : media == "*/*" ? 0 : -1;
    if (spec < 0 || spec < best) continue;
    double rangeQ = 1;
    if (const size_t qp = range.find("q="); qp != std::string::npos) rangeQ = std::atof(range.c_str() + qp + 2);
    best = spec;
    q = rangeQ;
  }
  return q;
}

}  // namespace

void sendJson(httplib::Response& res, int status, const nlohmann::json& body) {
  res.status = status;
  res.set_content(body.dump() + "\n", "application/json");
}

void sendProblem(httplib::Response& res, const api::Problem& problem) {
  res.status = problem.status;
  if (problem.retryAfterS > 0) res.set_header("Retry-After", std::to_string(problem.retryAfterS));
  if (problem.status == 401) res.set_header("WWW-Authenticate", "Bearer realm=\"specula\"");
  if (problem.status == 405 && problem.extensions.contains("allow"))
    res.set_header("Allow", problem.extensions["allow"].get<std::string>());
  nlohmann::json body = problem.toJson();
  // The request's id (server/request_id.h), so that a client's report points at its log line.
  if (res.has_header(kRequestIdHeader)) body["request_id"] = res.get_header_value(kRequestIdHeader);
  res.set_content(body.dump() + "\n", api::kProblemMediaType);
}

void sendImage(httplib::Response& res, const std::vector<unsigned char>& bytes, ImageFormat format) {
  res.status = 200;
  res.set_content(reinterpret_cast<const char*>(bytes.data()), bytes.size(), api::imageMediaType(format));
}

bool bearerMatches(const httplib::Request& req, const std::string& token) {
  const std::string header = req.get_header_value("Authorization");
  constexpr std::string_view kScheme = "Bearer ";
  if (header.size() < kScheme.size() || lower(header.substr(0, kScheme.size())) != "bearer ") return false;
  const std::string given = header.substr(kScheme.size());
  // Constant time in the content: every byte of the longer string is looked at.
  unsigned diff = given.size() == token.size() ? 0u : 1u;
  const size_t n = std::max(given.size(), token.size());
  for (size_t i = 0; i < n; ++i) {
    const unsigned char a = i < given.size() ? static_cast<unsigned char>(given[i]) : 0;
    const unsigned char b = i < token.size() ? static_cast<unsigned char>(token[i]) : 0;
    diff |= unsigned(a ^ b);
  }
  return diff == 0;
}

std::optional<ImageFormat> negotiateImage(const std::string& accept, ImageFormat preferred) {
  if (trim(accept).empty()) return preferred;
  const ImageFormat other = preferred == ImageFormat::Png ? ImageFormat::Exr : ImageFormat::Png;
  const double qp = quality(accept, api::imageMediaType(preferred));
  const double qo = quality(accept, api::imageMediaType(other));
  if (qp > 0 && qp >= qo) return preferred;
  if (qo > 0) return other;
  return std::nullopt;
}

std::variant<bool, api::Problem> queryFlag(const httplib::Request& req, const char* name) {
  if (!req.has_param(name)) return false;
  const std::string v = lower(req.get_param_value(name));
  if (v == "1" || v == "true" || v.empty()) return true;
  if (v == "0" || v == "false") return false;
  return api::problems::invalidParameter(std::string("query parameter \"") + name +
                                         "\" must be 1, true, 0 or false, got \"" + v + "\"");
}

api::LoadOptions sceneLoadOptions(const cli::ServeConfig& config) {
  api::LoadOptions options;
  options.assetRoot = config.assetsDir;
  options.limits = config.limits;
  options.limits.maxPixels = LLONG_MAX;
  return options;
}

std::variant<SceneRequest, api::Problem> readSceneRequest(const httplib::Request& req, const cli::ServeConfig& config) {
  const std::string type = req.get_header_value("Content-Type");
  if (lower(trim(type.substr(0, type.find(';')))) != "application/json")
    return api::problems::unsupportedMediaType(type);

  api::LoadOptions options = sceneLoadOptions(config);
  SceneRequest out;
  if (!config.clusterUrl.empty()) {
    // The replicas that render the job read its files from the database, as read here.
    auto& assets = out.submission.assets;
    options.readAsset = [root = config.assetsDir, &assets](const std::string& name, long long maxBytes)
        -> std::variant<std::vector<unsigned char>, std::string> {
      auto bytes = api::readAssetFile(root, name, maxBytes);
      if (auto* b = std::get_if<std::vector<unsigned char>>(&bytes)) assets.emplace_back(name, *b);
      return bytes;
    };
    out.submission.body = req.body;
  }
  try {
    out.submission.scene = api::parseSceneText(req.body, options);
  } catch (const api::SceneError& e) {
    if (!nlohmann::json::accept(req.body)) return api::problems::invalidJson(e);
    return api::problems::invalidScene(e);
  } catch (const std::exception& e) {
    return api::problems::invalidScene(api::SceneError(std::vector<api::SceneIssue>{{"", e.what()}}));
  }
  const long long pixels = (long long)out.submission.scene.image.width * out.submission.scene.image.height;
  if (pixels > config.limits.maxPixels) return api::problems::imageTooLarge(pixels, config.limits.maxPixels);
  out.digest = digestBody(req.body);
  return out;
}

}  // namespace specula::server::http
