#pragma once
// What the fuzz targets run on one input, header-only so that tests/unit/fuzz_regression_test.cpp
// replays saved inputs through exactly the same code under gtest (and any compiler):
//   sceneLoaderInput  the scene loader, then the engine on every scene it accepts
//   meshFileInput     the PLY / OBJ readers, then the engine on every mesh they accept
// A broken invariant throws FuzzFailure; the fuzz targets turn it into an abort (a libFuzzer
// crash), the regression test into a test failure. SPECULA_SOURCE_DIR must name the source tree.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/scene_error.h"
#include "api/scene_loader.h"
#include "core/geometry/mesh_io.h"
#include "core/image/image_io.h"
#include "core/render/renderer.h"
#include "core/scene/prepared_scene.h"

#ifndef SPECULA_SOURCE_DIR
#error "SPECULA_SOURCE_DIR must name the source tree"
#endif

namespace specula::fuzz {

struct FuzzFailure : std::logic_error {
  using std::logic_error::logic_error;
};
[[noreturn]] inline void fuzzFail(const std::string& what) { throw FuzzFailure(what); }

namespace detail {
namespace fs = std::filesystem;

inline void copyFiles(const fs::path& from, const fs::path& to, bool meshesOnly) {
  fs::create_directories(to);
  for (const auto& entry : fs::directory_iterator(from)) {
    if (!entry.is_regular_file()) continue;
    const std::string ext = entry.path().extension().string();
    if (meshesOnly && ext != ".obj" && ext != ".ply") continue;
    fs::copy_file(entry.path(), to / entry.path().filename(), fs::copy_options::overwrite_existing);
  }
}

inline fs::path makeAssetRoot() {
  std::string pattern = (fs::temp_directory_path() / "specula-fuzz-XXXXXX").string();
  if (!mkdtemp(pattern.data())) throw std::runtime_error("cannot make a temporary asset root");
  const fs::path dir(pattern);
  const char* env = std::getenv("SPECULA_SOURCE_DIR");
  const fs::path src = env && *env ? fs::path(env) : fs::path(SPECULA_SOURCE_DIR);
  copyFiles(src / "scenes" / "assets", dir / "assets", false);
  copyFiles(src / "scenes" / "assets", dir, false);
  copyFiles(src / "tests" / "data" / "loader", dir, true);
  return dir;
}

inline const fs::path* rootToRemove = nullptr;
inline void removeAssetRoot() {
  std::error_code ec;
  if (rootToRemove) fs::remove_all(*rootToRemove, ec);
}

}  // namespace detail

// A temporary folder, made on first use and removed at exit, holding copies of the bundled assets:
// scenes/assets both as assets/ (what scenes/*.json name) and at the top, plus the meshes of
// tests/data/loader at the top (what its scenes name). The sources are found through
// $SPECULA_SOURCE_DIR, else the tree the code was built from.
inline const std::filesystem::path& assetRoot() {
  static const std::filesystem::path root = [] {
    auto dir = detail::makeAssetRoot();
    detail::rootToRemove = new std::filesystem::path(dir);
    std::atexit(detail::removeAssetRoot);
    return dir;
  }();
  return root;
}

// Limits small enough that every accepted scene loads and renders in milliseconds.
inline api::LoadLimits smallLimits() {
  api::LoadLimits l;
  l.maxPixels = 1LL << 16;
  l.maxSpp = 64;
  l.maxDepth = 8;
  l.maxTriangles = 100'000;
  l.maxTexturePixels = 1LL << 20;
  l.maxLightSamples = 16;
  return l;
}

// A rejection must be well formed: 1..50 issues (IssueList::kMax), each with a non-empty message
// and a pointer that is "" or a syntactically valid RFC 6901 JSON Pointer.
inline void checkRejection(const api::SceneError& error) {
  const auto& issues = error.issues();
  if (issues.empty()) fuzzFail("SceneError without issues");
  if (issues.size() > 50) fuzzFail("SceneError with " + std::to_string(issues.size()) + " issues (limit 50)");
  for (const api::SceneIssue& issue : issues) {
    if (issue.message.empty()) fuzzFail("issue without a message at \"" + issue.pointer + "\"");
    if (issue.pointer.empty()) continue;
    try {
      (void)nlohmann::json::json_pointer(issue.pointer);
    } catch (const nlohmann::json::exception& e) {
      fuzzFail("issue pointer \"" + issue.pointer + "\" is not a JSON Pointer: " + e.what());
    }
  }
  if (std::string(error.what()).empty()) fuzzFail("SceneError::what() is empty");
}

// Renders at no more than 8x8 pixels and 2 spp on one thread; every pixel must be finite and
// >= 0, and the image must encode in the scene's format.
inline void renderTiny(SceneDesc scene) {
  scene.image.width = std::min(scene.image.width, 8);
  scene.image.height = std::min(scene.image.height, 8);
  scene.render.spp = std::min(scene.render.spp, 2);
  const PreparedScene prepared(scene);
  RenderOptions options;
  options.threads = 1;
  options.tileSize = 4;
  Renderer renderer(prepared, options);
  const RenderStats stats = renderer.run();
  if (stats.status == RenderStatus::Canceled) fuzzFail("a render nobody canceled reports Canceled");
  const FloatImage image = renderer.film().image();
  if (image.width != scene.image.width || image.height != scene.image.height)
    fuzzFail("the film's size differs from the image size");
  for (size_t i = 0; i < image.rgb.size(); ++i)
    if (!std::isfinite(image.rgb[i]) || image.rgb[i] < 0.0f)
      fuzzFail("pixel value " + std::to_string(image.rgb[i]) + " at float " + std::to_string(i) +
               " (must be finite and >= 0)");
  if (encodeImage(image, scene.image.format, scene.image.exposure, scene.image.tonemap).empty())
    fuzzFail("the encoded image is empty");
}

// One scene document. The loader runs with loadAssets = true against assetRoot() and
// smallLimits(); only api::SceneError may come out of it, and a rejection must be well formed.
// The validation-only load (loadAssets = false, the server's quick check) must accept whatever
// the full load accepts. Accepted scenes are rendered (renderTiny). Any other exception escaping
// is a bug.
inline void sceneLoaderInput(std::string_view text) {
  api::LoadOptions options;
  options.assetRoot = assetRoot();
  options.limits = smallLimits();
  options.loadAssets = true;
  std::optional<SceneDesc> scene;
  try {
    scene = api::parseSceneText(text, options);
  } catch (const api::SceneError& e) {
    checkRejection(e);
  }

  api::LoadOptions quick = options;
  quick.loadAssets = false;
  try {
    (void)api::parseSceneText(text, quick);
  } catch (const api::SceneError& e) {
    checkRejection(e);
    if (scene)
      fuzzFail("the full load accepts the scene but the validation-only load rejects it:\n" + std::string(e.what()));
  }

  if (scene) renderTiny(std::move(*scene));
}

// One mesh file's bytes, read as PLY when they start with "ply", else as OBJ (through a scratch
// file: the readers take paths). A malformed file must be a std::runtime_error naming the file;
// an accepted mesh must validate and render (a 4x4 image of it with one point light).
inline void meshFileInput(const unsigned char* data, size_t size) {
  const bool ply = size >= 3 && data[0] == 'p' && data[1] == 'l' && data[2] == 'y';
  static const std::string base =
      (std::filesystem::temp_directory_path() / ("specula-fuzz-mesh-" + std::to_string(getpid()))).string();
  const std::string path = base + (ply ? ".ply" : ".obj");
  {
    FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) throw std::runtime_error("cannot write " + path);
    const bool ok = size == 0 || std::fwrite(data, 1, size, f) == size;
    std::fclose(f);
    if (!ok) throw std::runtime_error("cannot write " + path);
  }
  TriangleMesh mesh;
  bool loaded = false;
  try {
    mesh = loadMeshFile(path);
    loaded = true;
  } catch (const std::runtime_error& e) {
    if (std::string(e.what()).rfind(path + ": ", 0) != 0)
      fuzzFail(std::string("the mesh error does not start with the file name: ") + e.what());
  }
  std::remove(path.c_str());
  if (!loaded) return;
  if (const std::string problem = validateMesh(mesh); !problem.empty())
    fuzzFail("the loader returned an invalid mesh: " + problem);
  if (mesh.indices.empty()) return;

  SceneDesc scene;
  scene.image.width = scene.image.height = 4;
  scene.render.spp = 1;
  scene.camera.position = Vec3(0.0f, 0.0f, 5.0f);
  scene.camera.lookAt = Vec3(0.0f);
  scene.materials.push_back(Material{});
  scene.objects.push_back(ObjectDesc{MeshDesc{std::move(mesh)}, 0});
  scene.lights.push_back(PointLightDesc{Vec3(1.0f, 2.0f, 3.0f), Color(10.0f)});
  renderTiny(std::move(scene));
}

// For the fuzz targets: runs `body`, and on a FuzzFailure prints it to `out` and aborts.
template <class F>
void abortOnFailure(F&& body, FILE* out = stderr) {
  try {
    body();
  } catch (const FuzzFailure& f) {
    std::fprintf(out, "\nFUZZ INVARIANT BROKEN: %s\n", f.what());
    std::fflush(out);
    std::abort();
  }
}

}  // namespace specula::fuzz
