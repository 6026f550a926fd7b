#pragma once
// The rules for file names in scenes, checked on the name alone before anything is opened:
// relative to the asset root, no NUL, not absolute, no `..` that climbs above the root.
#include <filesystem>
#include <optional>
#include <string>

namespace specula::api {

// Why `relative` may not name a file beneath `root`, or nullopt when its name is fine (the file
// may still be missing or lead out through a symlink: opening it decides, see asset_file.h).
// An empty root means no files may be referenced.
std::optional<std::string> assetNameProblem(const std::filesystem::path& root, const std::string& relative);

// `path "../x.png" leaves the asset root (files must stay inside it)`, for `relative`.
std::string leavesRootMessage(const std::string& relative);

// `relative` as a JSON string (control characters escaped, invalid UTF-8 replaced).
std::string quotedName(const std::string& relative);

}  // namespace specula::api
