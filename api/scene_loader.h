#pragma once
// The scene format (docs/scene-format.md) -> specula::SceneDesc. Every rule of the contract is
// checked here; a document that breaks any is rejected with all its issues in one SceneError.
#include <filesystem>
#include <functional>
#include <optional>
#include <string_view>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/scene_error.h"
#include "core/scene/scene_desc.h"

namespace specula::api {

// Resource limits a scene must stay within (the server may lower them per deployment).
struct LoadLimits {
  long long maxPixels = 1LL << 26;         // image width * height
  int maxSpp = 1 << 16;                    // render.spp
  int maxDepth = 64;                       // render.max_depth
  long long maxTriangles = 20'000'000;     // over all meshes
  long long maxTexturePixels = 1LL << 26;  // over all decoded texture images
  long long maxLightSamples = 1024;        // render.light_samples
  long long maxAssetFileBytes = 512LL << 20;  // each texture or mesh file, read whole into memory
};

struct LoadOptions {
  // Files named by the scene resolve against this folder and may never leave it.
  // Empty: the scene may not reference files at all.
  std::filesystem::path assetRoot;
  LoadLimits limits;
  // false: check structure and that referenced files exist, but decode no image or mesh file
  // (the server's fast validation). Image textures then hold a 1x1 grey placeholder and file
  // meshes are empty: such a SceneDesc is for validation only, not for rendering.
  bool loadAssets = true;
  // Where the files a scene names come from. Unset: beneath assetRoot (asset_file.h). Set: this
  // reader, given the name as the scene wrote it and the size limit, returning the bytes or the
  // message for the scene's error (the cluster records a job's files as the accepting replica
  // reads them, and serves them from its database to the replicas that render the job).
  std::function<std::variant<std::vector<unsigned char>, std::string>(const std::string& name, long long maxBytes)>
      readAsset;
};

SceneDesc parseScene(const nlohmann::json& doc, const LoadOptions& options);  // throws SceneError
// JSON syntax errors give one issue at pointer "": `invalid JSON at line L, column C: ...`;
// a key repeated within one object is an issue too (JSON parsers would silently keep one).
SceneDesc parseSceneText(std::string_view text, const LoadOptions& options);
// CLI helper: the asset root defaults to the file's folder; an unreadable file is a SceneError.
SceneDesc loadSceneFile(const std::filesystem::path& file,
                        std::optional<std::filesystem::path> assetRoot = std::nullopt);

}  // namespace specula::api
