#pragma once
// Safe resolution of file names in scenes: relative to the asset root, never outside it (no
// absolute paths, no `..` out of it, no symlink out of it), and the file must exist.
#include <filesystem>
#include <optional>
#include <string>

namespace specula::api {

// The canonical path of `relative` inside `root`, or nullopt with `error` set to a message such as
// `path "../x.png" leaves the asset root`. An empty root means no files may be referenced.
std::optional<std::filesystem::path> resolveAssetPath(const std::filesystem::path& root,
                                                      const std::string& relative, std::string& error);

// `message` with every occurrence of the resolved absolute path replaced by the name the scene
// used: errors sent to clients must not reveal where the server keeps its assets.
std::string hideResolvedPath(std::string message, const std::filesystem::path& resolved,
                             const std::string& asWritten);

// True when `inner` equals `outer` or lies below it, compared component by component
// (so "/a/bc" is not inside "/a/b"). Both should be canonical.
bool isWithin(const std::filesystem::path& inner, const std::filesystem::path& outer);

}  // namespace specula::api
