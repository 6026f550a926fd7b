// Validates many scene files in one process, for tests/schema/scene_schema_test.py: starting
// `specula validate` costs a few hundred milliseconds (library start-up), which is too slow for
// the hundreds of scenes that test generates. Loads each file exactly as `specula validate` does
// (api::loadSceneFile; --assets-dir, when given, is the asset root of every file).
//
// usage: scene_validate_batch [--assets-dir DIR] < FILES   (one path a line)
// prints one JSON line per file: {"file": ..., "valid": bool, "issues": [{"pointer", "message"}]}
#include <cstdio>
#include <exception>
#include <iostream>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "api/scene_loader.h"

int main(int argc, char** argv) {
  std::optional<std::filesystem::path> assets;
  if (argc == 3 && std::string(argv[1]) == "--assets-dir") {
    assets = argv[2];
  } else if (argc != 1) {
    std::fprintf(stderr, "usage: scene_validate_batch [--assets-dir DIR] < FILES\n");
    return 2;
  }
  std::string file;
  while (std::getline(std::cin, file)) {
    if (file.empty()) continue;
    nlohmann::json out = {{"file", file}, {"valid", true}, {"issues", nlohmann::json::array()}};
    try {
      specula::api::loadSceneFile(file, assets);
    } catch (const specula::api::SceneError& e) {
      out["valid"] = false;
      for (const auto& issue : e.issues()) out["issues"].push_back({{"pointer", issue.pointer}, {"message", issue.message}});
    } catch (const std::exception& e) {
      out["valid"] = false;
      out["issues"].push_back({{"pointer", ""}, {"message", std::string("not a scene error: ") + e.what()}});
    }
    std::cout << out.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << std::endl;
  }
  return 0;
}
