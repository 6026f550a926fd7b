#pragma once
// Reading a file a scene names, beneath the asset root: the name is checked (asset_path.h), then
// the file is opened by the kernel beneath the root (asset_open.h), must be a regular file within
// the size limit, and is read whole from that one fd. Loaders decode the bytes; nothing reopens
// the file by name, so a symlink swapped in after the check cannot lead out of the root.
// Error messages name the file as the scene wrote it, never the server's absolute path.
#include <filesystem>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "api/asset_open.h"

namespace specula::api {

using AssetBytes = std::vector<unsigned char>;

// The file's bytes, or the message (e.g. `file not found: "a.png" (relative to the asset root)`).
std::variant<AssetBytes, std::string> readAssetFile(const std::filesystem::path& root, const std::string& relative,
                                                    long long maxBytes, BeneathMethod method = BeneathMethod::Auto);

// The same checks without reading: nullopt when readAssetFile would get the bytes (validation).
std::optional<std::string> checkAssetFile(const std::filesystem::path& root, const std::string& relative,
                                          long long maxBytes, BeneathMethod method = BeneathMethod::Auto);

}  // namespace specula::api
