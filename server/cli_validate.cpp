// `specula validate`: check a scene file against the format without rendering.
#include <cstdio>

#include "api/scene_loader.h"
#include "server/cli_args.h"
#include "server/commands.h"

namespace specula::cli {

int runValidate(int argc, char** argv) {
  try {
    const Args args(argc, argv, 2, {"--assets-dir"}, {});
    if (args.positional().size() != 1) throw UsageError("expected exactly one scene file");
    std::optional<std::filesystem::path> assets;
    if (auto a = args.value("--assets-dir")) assets = *a;
    const SceneDesc desc = api::loadSceneFile(args.positional()[0], assets);
    std::printf("%s: valid (%dx%d, %zu objects, %zu lights)\n", args.positional()[0].c_str(), desc.image.width,
                desc.image.height, desc.objects.size(), desc.lights.size());
    return 0;
  } catch (const UsageError& e) {
    std::fprintf(stderr, "specula validate: %s\nusage: specula validate SCENE.json [--assets-dir DIR]\n", e.what());
    return 2;
  } catch (const api::SceneError& e) {
    std::fprintf(stderr, "specula validate: invalid scene:\n%s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "specula validate: %s\n", e.what());
    return 1;
  }
}

}  // namespace specula::cli
