// `specula render`: load a scene file, render it with a progress bar, write PNG or EXR.
#include <chrono>
#include <cstdio>
#include <limits>
#include <filesystem>
#include <iostream>

#include "api/scene_loader.h"
#include "core/image/image_io.h"
#include "core/render/renderer.h"
#include "server/cli_args.h"
#include "server/commands.h"
#include "server/progress_bar.h"

namespace specula::cli {
namespace {

constexpr const char* kUsage =
    "usage: specula render SCENE.json -o OUT.png|OUT.exr [--spp N] [--threads N] [--seed N]\n"
    "                      [--assets-dir DIR] [--max-scene-memory-mb N] [--quiet]\n";

ImageFormat formatFromName(const std::string& out) {
  std::string ext = std::filesystem::path(out).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".png") return ImageFormat::Png;
  if (ext == ".exr") return ImageFormat::Exr;
  throw UsageError("output file must end in .png or .exr, got \"" + out + "\"");
}

int render(const Args& args) {
  if (args.positional().size() != 1) throw UsageError("expected exactly one scene file");
  const auto out = args.value("-o") ? args.value("-o") : args.value("--output");
  if (!out) throw UsageError("missing -o OUT.png|OUT.exr");
  const ImageFormat format = formatFromName(*out);
  std::optional<std::filesystem::path> assets;
  if (auto a = args.value("--assets-dir")) assets = *a;

  SceneDesc desc = api::loadSceneFile(args.positional()[0], assets);
  if (auto spp = args.integer("--spp", 1, 1 << 20)) desc.render.spp = int(*spp);
  if (auto seed = args.integer("--seed", 0, std::numeric_limits<long long>::max())) desc.render.seed = uint64_t(*seed);
  desc.image.format = format;

  RenderOptions options;
  if (auto threads = args.integer("--threads", 1, 1024)) options.threads = int(*threads);
  const bool quiet = args.has("--quiet");
  ProgressBar bar(stderr, int64_t(desc.image.width) * desc.image.height, desc.render.timeLimitS.value_or(0.0));
  if (!quiet) options.onProgress = [&bar](const RenderProgress& p) { bar.update(p); };

  const auto buildStart = std::chrono::steady_clock::now();
  const size_t memoryCap = size_t(args.integer("--max-scene-memory-mb", 0, 1 << 20).value_or(0)) << 20;
  const PreparedScene scene(desc, memoryCap);
  const double buildS = std::chrono::duration<double>(std::chrono::steady_clock::now() - buildStart).count();
  Renderer renderer(scene, options);
  const RenderStats stats = renderer.run();
  if (!quiet) bar.finish(stats);
  writeImageFile(*out, renderer.film().image(), format, desc.image.exposure, desc.image.tonemap);
  const double mrays = stats.seconds > 0 ? double(stats.rays) / stats.seconds / 1e6 : 0.0;
  char error[48] = "";
  if (stats.estimatedRelError >= 0) std::snprintf(error, sizeof error, ", error %.2f%%", 100.0 * stats.estimatedRelError);
  std::fprintf(stderr, "%s: %dx%d, %d spp, build %.3f s, render %.3f s, %.1f M rays, %.1f Mrays/s%s -> %s\n",
               stats.status == RenderStatus::TimeLimit ? "stopped at the time limit" : "rendered",
               desc.image.width, desc.image.height, desc.render.spp, buildS, stats.seconds,
               double(stats.rays) / 1e6, mrays, error, out->c_str());
  return 0;
}

}  // namespace

int runRender(int argc, char** argv) {
  try {
    const Args args(argc, argv, 2, {"-o", "--output", "--spp", "--threads", "--seed", "--assets-dir", "--max-scene-memory-mb"}, {"--quiet"});
    return render(args);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "specula render: %s\n%s", e.what(), kUsage);
    return 2;
  } catch (const api::SceneError& e) {
    std::fprintf(stderr, "specula render: invalid scene:\n%s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "specula render: %s\n", e.what());
    return 1;
  }
}

}  // namespace specula::cli
