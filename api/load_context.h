#pragma once
// State shared by the section parsers while one document is loaded (internal to api/).
#include <map>
#include <memory>
#include <string>

#include "api/json_reader.h"
#include "api/scene_loader.h"
#include "core/math/dvec.h"

namespace specula::api {

// A named texture, validated (and decoded) once; core Textures are made per use on demand,
// because an sRGB image used as a normal map must keep its raw values.
struct TextureSpec {
  std::string pointer;
  bool valid = false;
  bool isImage = false;
  CheckerTexture checker;
  std::shared_ptr<const FloatImage> raw;  // decoded as stored; null when assets are not loaded
  bool srgb = true;
  bool repeat = true;
  int colorIndex = -1, rawIndex = -1;  // entries in SceneDesc::textures once used
};
enum class TextureUse { Color, NormalMap };

// A material as written; texture names are resolved into indices when an object first uses it.
struct MaterialSpec {
  std::string pointer;
  bool valid = false;
  Material material;
  std::string colorTexture;  // empty: constant colour
  std::string normalMap;     // empty: none
  int index = -1;            // entry in SceneDesc::materials once used (named materials are shared)
};

struct LoadContext {
  explicit LoadContext(const LoadOptions& o) : options(o) {}
  const LoadOptions& options;
  IssueList issues;
  SceneDesc scene;
  std::map<std::string, TextureSpec> textures;
  std::map<std::string, MaterialSpec> materials;
  // The camera position as written, in double. Every position of the scene is stored relative to
  // it (readPoint in api/shape_checks.h): the SceneDesc's camera sits at the origin, so the single
  // precision the renderer works in is spent on what the camera sees (docs/numerics.md).
  DVec3 origin;
  long long triangles = 0;      // over all meshes so far
  long long texturePixels = 0;  // over all decoded images so far
};

// Section parsers, in the order the loader runs them. Each reports issues into ctx.issues.
void parseImageSettings(LoadContext& ctx, const JsonNode& node);
void parseRenderSettings(LoadContext& ctx, const JsonNode& node);
void parseCamera(LoadContext& ctx, const JsonNode& node);
void parseTextures(LoadContext& ctx, const JsonNode& node);
void parseMaterials(LoadContext& ctx, const JsonNode& node);
void parseObjects(LoadContext& ctx, const JsonNode& node);
void parseLights(LoadContext& ctx, const JsonNode& node);

// The bytes of a file the scene names (LoadOptions::readAsset, or beneath the asset root), or the
// message for the scene's error; checkAsset: the same without keeping the bytes (validation).
std::variant<std::vector<unsigned char>, std::string> readAsset(const LoadContext& ctx, const std::string& name);
std::optional<std::string> checkAsset(const LoadContext& ctx, const std::string& name);

// Index into SceneDesc::textures for a texture name (which must be a valid entry), made on first use.
int textureIndex(LoadContext& ctx, const std::string& name, TextureUse use);
// `name` must be in ctx.textures, else `unknown texture "x" (did you mean "y"?)` at node.
bool checkTextureName(LoadContext& ctx, const JsonNode& node, const std::string& name);
// An object's "material": a name in `materials` or an inline object. Index into SceneDesc::materials.
std::optional<int> materialReference(LoadContext& ctx, const JsonNode& node);

// The object "type" tables, for the objects parser; the mesh lives in its own file.
std::optional<MeshDesc> parseMesh(ObjectReader& r, LoadContext& ctx);

}  // namespace specula::api
