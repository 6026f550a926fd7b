#include "api/asset_path.h"

#include <nlohmann/json.hpp>

namespace specula::api {
namespace fs = std::filesystem;

namespace {

std::string quoted(const std::string& s) {
  // JSON quoting escapes control characters; invalid UTF-8 is replaced rather than thrown on.
  return nlohmann::json(s).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace

std::string hideResolvedPath(std::string message, const fs::path& resolved, const std::string& asWritten) {
  const std::string full = resolved.string();
  if (full.empty()) return message;
  for (size_t at = message.find(full); at != std::string::npos; at = message.find(full, at + asWritten.size())) {
    message.replace(at, full.size(), asWritten);
  }
  return message;
}

bool isWithin(const fs::path& inner, const fs::path& outer) {
  auto i = inner.begin();
  for (auto o = outer.begin(); o != outer.end(); ++o, ++i) {
    if (o->empty()) continue;  // a trailing separator yields an empty last component
    if (i == inner.end() || *i != *o) return false;
  }
  return true;
}

std::optional<fs::path> resolveAssetPath(const fs::path& root, const std::string& relative,
                                         std::string& error) {
  if (relative.empty()) {
    error = "must be a file path relative to the asset root, got \"\"";
    return std::nullopt;
  }
  if (relative.find('\0') != std::string::npos) {
    error = "must not contain NUL characters";
    return std::nullopt;
  }
  const fs::path rel(relative);
  if (rel.is_absolute() || rel.has_root_name() || rel.has_root_directory()) {
    error = "must be a path relative to the asset root (absolute paths are not allowed), got " +
            quoted(relative);
    return std::nullopt;
  }
  if (root.empty()) {
    error = "file references are not allowed here (no asset root is configured), got " + quoted(relative);
    return std::nullopt;
  }
  std::error_code ec;
  const fs::path canonicalRoot = fs::weakly_canonical(fs::absolute(root, ec), ec);
  if (ec) {
    error = "cannot resolve the asset root: " + ec.message();
    return std::nullopt;
  }
  // weakly_canonical resolves `..` and every symlink of the existing prefix, so a link that points
  // out of the root is caught here, not only a literal `..`.
  const fs::path resolved = fs::weakly_canonical(canonicalRoot / rel, ec);
  if (ec) {
    error = "cannot resolve path " + quoted(relative) + ": " + ec.message();
    return std::nullopt;
  }
  if (!isWithin(resolved, canonicalRoot)) {
    error = "path " + quoted(relative) + " leaves the asset root (files must stay inside it)";
    return std::nullopt;
  }
  const fs::file_status status = fs::status(resolved, ec);
  if (ec || !fs::exists(status)) {
    error = "file not found: " + quoted(relative) + " (relative to the asset root)";
    return std::nullopt;
  }
  if (!fs::is_regular_file(status)) {
    error = "not a regular file: " + quoted(relative);
    return std::nullopt;
  }
  return resolved;
}

}  // namespace specula::api
