// specula: the one executable. Subcommands render, validate, serve (the HTTP server) and healthcheck.
#include <cstdio>
#include <cstring>

#include "server/commands.h"

namespace {

constexpr const char* kHelp =
    "specula: an Embree ray tracer\n"
    "\n"
    "usage:\n"
    "  specula render SCENE.json -o OUT.png|OUT.exr [--spp N] [--threads N] [--seed N] [--assets-dir DIR]\n"
    "  specula validate SCENE.json [--assets-dir DIR]\n"
    "  specula serve [--port N] [--workers N] [--data-dir DIR] ... (specula serve --help lists all)\n"
    "  specula healthcheck [--host H] [--port P]\n"
    "\n"
    "The scene format is documented in docs/scene-format.md, the HTTP API in api/openapi.yaml.\n";

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") || !std::strcmp(argv[1], "help")) {
    std::fputs(kHelp, argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  const char* cmd = argv[1];
  if (!std::strcmp(cmd, "render")) return specula::cli::runRender(argc, argv);
  if (!std::strcmp(cmd, "validate")) return specula::cli::runValidate(argc, argv);
  if (!std::strcmp(cmd, "serve")) return specula::cli::runServe(argc, argv);
  if (!std::strcmp(cmd, "healthcheck")) return specula::cli::runHealthcheck(argc, argv);
  std::fprintf(stderr, "specula: unknown command \"%s\"\n\n%s", cmd, kHelp);
  return 2;
}
