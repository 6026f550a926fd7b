// The web page and what it reads that the rest of the API has not: GET / (the page for a browser,
// the JSON index for everyone else), its script and style sheet (server/ui/, compiled in), and the
// bundled scenes (the *.json files at the top of --assets-dir) to start from.
#include <algorithm>
#include <filesystem>
#include <regex>
#include <string>
#include <system_error>
#include <variant>
#include <vector>

#include "api/asset_file.h"
#include "server/http_routes.h"
#include "server/http_util.h"
#include "specula_ui_app_css.h"    // generated from server/ui/ at configure time
#include "specula_ui_app_js.h"
#include "specula_ui_index_html.h"

namespace specula::server {
namespace {

namespace problems = api::problems;
namespace fs = std::filesystem;

constexpr long long kMaxSceneFileBytes = 16ll << 20;
const std::regex kSceneName("[A-Za-z0-9_-]{1,128}");

// A browser asks for text/html first; curl, scripts and clients send */* or application/json.
bool wantsHtml(const httplib::Request& req) {
  return req.get_header_value("Accept").find("text/html") != std::string::npos;
}

void sendIndex(const httplib::Request& req, httplib::Response& res) {
  res.set_header("Vary", "Accept");
  if (wantsHtml(req)) {
    res.set_header("Cache-Control", "no-cache");
    return res.set_content(kSpeculaUiIndexHtml, "text/html; charset=utf-8");
  }
  http::sendJson(res, 200,
                 {{"name", "specula"},
                  {"links",
                   {{"jobs", "/v1/jobs"},
                    {"render", "/v1/render"},
                    {"scenes", "/v1/scenes"},
                    {"openapi", "/v1/openapi.yaml"},
                    {"scene_schema", "/v1/scene.schema.json"},
                    {"metrics", "/metrics"},
                    {"validate", "/v1/validate"},
                    {"live", "/livez"},
                    {"ready", "/readyz"}}}});
}

// The bundled scenes' names: the regular *.json files at the top of the asset folder, sorted.
std::vector<std::string> sceneNames(const fs::path& root) {
  std::vector<std::string> names;
  if (root.empty()) return names;
  std::error_code ec;
  for (fs::directory_iterator it(root, ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path& p = it->path();
    const std::string stem = p.stem().string();
    if (p.extension() == ".json" && it->is_regular_file(ec) && !it->is_symlink(ec) && std::regex_match(stem, kSceneName))
      names.push_back(stem);
  }
  std::sort(names.begin(), names.end());
  return names;
}

void listScenes(RouteContext& ctx, const httplib::Request&, httplib::Response& res) {
  nlohmann::json scenes = nlohmann::json::array();
  for (const std::string& name : sceneNames(ctx.config.assetsDir))
    scenes.push_back({{"name", name}, {"links", {{"self", "/v1/scenes/" + name}}}});
  http::sendJson(res, 200, {{"scenes", scenes}});
}

void getScene(RouteContext& ctx, const httplib::Request& req, httplib::Response& res) {
  const std::string name = req.matches.size() > 1 ? std::string(req.matches[1]) : "";
  if (!std::regex_match(name, kSceneName) || ctx.config.assetsDir.empty())
    return http::sendProblem(res, problems::notFound("no bundled scene \"" + name + "\""));
  const auto bytes = api::readAssetFile(ctx.config.assetsDir, name + ".json", kMaxSceneFileBytes);
  if (std::holds_alternative<std::string>(bytes))
    return http::sendProblem(res, problems::notFound("no bundled scene \"" + name + "\""));
  const auto& b = std::get<api::AssetBytes>(bytes);
  res.set_content(std::string(b.begin(), b.end()), "application/json");
}

}  // namespace

std::vector<Route> uiRoutes(RouteContext& ctx) {
  auto bind = [&ctx](void (*fn)(RouteContext&, const httplib::Request&, httplib::Response&)) {
    return [&ctx, fn](const httplib::Request& req, httplib::Response& res) { fn(ctx, req, res); };
  };
  auto file = [](const char* text, const char* type) {
    return [text, type](const httplib::Request&, httplib::Response& res) {
      res.set_header("Cache-Control", "no-cache");
      res.set_content(text, type);
    };
  };
  return {
      {"GET", "/", "/", sendIndex, true},
      {"GET", "/ui/app\\.js", "/ui/app.js", file(kSpeculaUiAppJs, "text/javascript; charset=utf-8"), true},
      {"GET", "/ui/app\\.css", "/ui/app.css", file(kSpeculaUiAppCss, "text/css; charset=utf-8"), true},
      {"GET", "/v1/scenes", "/v1/scenes", bind(listScenes)},
      {"GET", "/v1/scenes/([^/]+)", "/v1/scenes/{name}", bind(getScene)},
  };
}

}  // namespace specula::server
