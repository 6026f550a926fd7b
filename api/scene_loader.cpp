#include "api/scene_loader.h"

#include <cerrno>
#include <climits>
#include <cstring>
#include <fstream>
#include <sstream>

#include "api/json_text.h"
#include "api/json_values.h"
#include "api/load_context.h"

namespace specula::api {
namespace {

// Sections in the contract's order; issues come out in this order (object members of a
// nlohmann::json are sorted by key, so the text's own order is not available).
void parseDocument(LoadContext& ctx, const JsonNode& root) {
  ObjectReader r(root);
  if (!r.valid()) return;
  if (auto n = r.get("version")) {
    auto v = readInteger(*n, LLONG_MIN, LLONG_MAX);
    if (!v) return;
    if (*v != 1) {
      // Everything else would be judged by the wrong rules: stop here.
      n->fail("unsupported version " + std::to_string(*v) + " (this loader reads version 1)");
      return;
    }
  }
  if (auto n = r.require("image")) parseImageSettings(ctx, *n);
  if (auto n = r.get("render")) parseRenderSettings(ctx, *n);
  if (auto n = r.require("camera")) parseCamera(ctx, *n);
  if (auto n = r.get("background"))
    if (auto c = readColor(*n)) ctx.scene.background = *c;
  if (auto n = r.get("textures")) parseTextures(ctx, *n);
  if (auto n = r.get("materials")) parseMaterials(ctx, *n);
  if (auto n = r.require("objects")) parseObjects(ctx, *n);
  if (auto n = r.get("lights")) parseLights(ctx, *n);
  r.reportUnknownKeys();
}

SceneDesc parseWithPriorIssues(const nlohmann::json& doc, const LoadOptions& options,
                               std::vector<SceneIssue> prior) {
  LoadContext ctx(options);
  try {
    for (SceneIssue& issue : prior) ctx.issues.add(std::move(issue.pointer), std::move(issue.message));
    parseDocument(ctx, JsonNode(doc, "", ctx.issues));
  } catch (const IssueLimitReached&) {
    // Enough to act on; the rest of the document is not examined.
  }
  if (!ctx.issues.empty()) throw SceneError(ctx.issues.take());
  return std::move(ctx.scene);
}

}  // namespace

SceneDesc parseScene(const nlohmann::json& doc, const LoadOptions& options) {
  return parseWithPriorIssues(doc, options, {});
}

SceneDesc parseSceneText(std::string_view text, const LoadOptions& options) {
  nlohmann::json doc;
  std::vector<SceneIssue> issues;
  if (!parseJsonText(text, doc, issues)) throw SceneError(std::move(issues));
  return parseWithPriorIssues(doc, options, std::move(issues));
}

SceneDesc loadSceneFile(const std::filesystem::path& file, std::optional<std::filesystem::path> assetRoot) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw SceneError({{"", "cannot read scene file " + quote(file.string()) + ": " +
                               (std::filesystem::exists(file, ec) ? "not a regular file" : "no such file")}});
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  if (in) text << in.rdbuf();
  if (!in || in.bad())
    throw SceneError({{"", "cannot read scene file " + quote(file.string()) + ": " + std::strerror(errno)}});
  LoadOptions options;
  options.assetRoot = assetRoot ? *assetRoot : file.parent_path();
  if (options.assetRoot.empty()) options.assetRoot = ".";
  return parseSceneText(text.str(), options);
}

}  // namespace specula::api
