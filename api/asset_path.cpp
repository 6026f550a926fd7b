#include "api/asset_path.h"

#include <nlohmann/json.hpp>

namespace specula::api {
namespace fs = std::filesystem;

std::string quotedName(const std::string& s) {
  return nlohmann::json(s).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string leavesRootMessage(const std::string& relative) {
  return "path " + quotedName(relative) + " leaves the asset root (files must stay inside it)";
}

std::optional<std::string> assetNameProblem(const fs::path& root, const std::string& relative) {
  if (relative.empty()) return std::string("must be a file path relative to the asset root, got \"\"");
  if (relative.find('\0') != std::string::npos) return std::string("must not contain NUL characters");
  const fs::path rel(relative);
  if (rel.is_absolute() || rel.has_root_name() || rel.has_root_directory())
    return "must be a path relative to the asset root (absolute paths are not allowed), got " + quotedName(relative);
  if (root.empty())
    return "file references are not allowed here (no asset root is configured), got " + quotedName(relative);
  // Read as written, a `..` that climbs above the root is refused whether or not the folders
  // before it exist (the answer must not tell what exists). Symlinks are the open's business.
  int depth = 0;
  for (const fs::path& part : rel) {
    if (part == "..") {
      if (--depth < 0) return leavesRootMessage(relative);
    } else if (!part.empty() && part != ".") {
      ++depth;
    }
  }
  return std::nullopt;
}

}  // namespace specula::api
