// The files a scene names: read through LoadOptions::readAsset when the caller gives one, else
// beneath the asset root (asset_file.h), within the per-file size limit either way.
#include "api/asset_file.h"
#include "api/load_context.h"

namespace specula::api {

std::variant<std::vector<unsigned char>, std::string> readAsset(const LoadContext& ctx, const std::string& name) {
  const long long maxBytes = ctx.options.limits.maxAssetFileBytes;
  if (ctx.options.readAsset) {
    auto bytes = ctx.options.readAsset(name, maxBytes);
    if (const auto* b = std::get_if<std::vector<unsigned char>>(&bytes); b && (long long)b->size() > maxBytes)
      return "\"" + name + "\" is " + std::to_string(b->size()) + " bytes, over the limit of " + std::to_string(maxBytes);
    return bytes;
  }
  return readAssetFile(ctx.options.assetRoot, name, maxBytes);
}

std::optional<std::string> checkAsset(const LoadContext& ctx, const std::string& name) {
  if (ctx.options.readAsset) {
    auto bytes = readAsset(ctx, name);
    if (auto* problem = std::get_if<std::string>(&bytes)) return *problem;
    return std::nullopt;
  }
  return checkAssetFile(ctx.options.assetRoot, name, ctx.options.limits.maxAssetFileBytes);
}

}  // namespace specula::api
