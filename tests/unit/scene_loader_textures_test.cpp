// Textures: checker values, image files and data URIs, colour spaces per use, path safety.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "api/base64.h"
#include "api/scene_loader.h"
#include "core/image/image_io.h"
#include "support/loader_errors.h"

using namespace specula;
using namespace specula::api;
using json = nlohmann::json;
namespace fs = std::filesystem;

namespace {

using test::onlyIssue;

// A fresh asset root with a 2x2 PNG of uniform linear 0.5 at tex/grey.png, removed afterwards.
struct AssetDir {
  fs::path root;
  std::vector<unsigned char> png;
  explicit AssetDir(const std::string& name) {
    root = fs::temp_directory_path() / ("specula_loader_tex_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(root);
    fs::create_directories(root / "tex");
    FloatImage img(2, 2);
    for (int y = 0; y < 2; ++y)
      for (int x = 0; x < 2; ++x) img.set(x, y, Color(0.5f));
    png = encodeImage(img, ImageFormat::Png, 1.0f, Tonemap::Clamp);
    std::ofstream(root / "tex/grey.png", std::ios::binary).write(reinterpret_cast<const char*>(png.data()),
                                                                 std::streamsize(png.size()));
  }
  ~AssetDir() { fs::remove_all(root); }  // removes links, not what they point to
  LoadOptions options() const {
    LoadOptions o;
    o.assetRoot = root;
    return o;
  }
  std::string dataUri() const { return "data:image/png;base64," + encodeBase64(png); }
};

json sceneWith(json textures, json materials) {
  json doc = test::minimalScene();
  doc["textures"] = std::move(textures);
  doc["materials"] = materials;
  for (const auto& item : materials.items())
    doc["objects"].push_back({{"type", "sphere"}, {"center", {0, 0, 0}}, {"radius", 1}, {"material", item.key()}});
  return doc;
}

json colorUse(const char* texture) { return {{"m", {{"color", texture}}}}; }

// The 8-bit sRGB code PNG encoding gives linear 0.5, as the decoder returns it.
float encodedHalf() { return std::round(linearToSrgb(0.5f) * 255.0f) / 255.0f; }

}  // namespace

TEST(SceneLoaderTextures, CheckerValuesAndDefaults) {
  const json textures = {{"a", {{"type", "checker"}}},
                         {"b", {{"type", "checker"}, {"scale", {2, 3}}, {"color_a", 0.9}, {"color_b", {0.1, 0.2, 0.3}}}}};
  const SceneDesc s = parseScene(sceneWith(textures, {{"m1", {{"color", "a"}}}, {"m2", {{"color", "b"}}}}), {});
  ASSERT_EQ(s.textures.size(), 2u);
  const Texture& a = s.textures[size_t(s.materials[0].color.texture)];
  const Texture& b = s.textures[size_t(s.materials[1].color.texture)];
  EXPECT_FALSE(a.isImage());
  // Defaults (CheckerTexture's): scale 1, colour_a 1, colour_b 0. Square (0,0) is colour_a.
  EXPECT_EQ(a.eval(Vec2(0.25f, 0.25f)), Color(1.0f));
  EXPECT_EQ(a.eval(Vec2(1.25f, 0.25f)), Color(0.0f));
  EXPECT_EQ(b.eval(Vec2(0.1f, 0.1f)), Color(0.9f));
  EXPECT_EQ(b.eval(Vec2(0.6f, 0.1f)), Color(0.1f, 0.2f, 0.3f));   // u * 2 crosses 1
  EXPECT_EQ(b.eval(Vec2(0.1f, 0.4f)), Color(0.1f, 0.2f, 0.3f));   // v * 3 crosses 1
}

TEST(SceneLoaderTextures, CheckerRules) {
  auto checker = [](const char* key, json v) {
    json t = {{"type", "checker"}};
    t[key] = std::move(v);
    return sceneWith({{"c", t}}, colorUse("c"));
  };
  EXPECT_TRUE(onlyIssue(checker("scale", 0), "/textures/c/scale", "must be > 0, got 0"));
  EXPECT_TRUE(onlyIssue(checker("scale", {1, -2}), "/textures/c/scale/1", "must be > 0, got -2"));
  EXPECT_TRUE(onlyIssue(checker("color_a", -1), "/textures/c/color_a", "must be >= 0"));
  EXPECT_TRUE(onlyIssue(checker("colour_b", 1), "/textures/c/colour_b", "unknown key (did you mean \"color_b\"?)"));
  EXPECT_TRUE(onlyIssue(checker("wrap", "clamp"), "/textures/c/wrap", "unknown key"));  // an image key
  EXPECT_TRUE(onlyIssue(sceneWith({{"c", {{"type", "noise"}}}}, colorUse("c")), "/textures/c/type",
                        "unknown texture type \"noise\" (expected one of: checker, image)"));
  EXPECT_TRUE(onlyIssue(sceneWith({{"c", {{"scale", 1}}}}, colorUse("c")), "/textures/c/type", "required"));
  // A broken texture is reported even when nothing uses it, and only once when something does.
  EXPECT_TRUE(onlyIssue(sceneWith({{"c", {{"type", "checker"}, {"scale", -1}}}}, json::object()), "/textures/c/scale", "> 0"));
  EXPECT_TRUE(onlyIssue(sceneWith({{"c", 5}}, colorUse("c")), "/textures/c", "must be an object, got 5"));
}

TEST(SceneLoaderTextures, ImageFileColourUseIsLinearizedNormalMapUseIsRaw) {
  AssetDir dir("file");
  const json textures = {{"grey", {{"type", "image"}, {"file", "tex/grey.png"}}}};
  const json materials = {{"a", {{"color", "grey"}}}, {"b", {{"color", "grey"}, {"normal_map", "grey"}}}};
  const SceneDesc s = parseScene(sceneWith(textures, materials), dir.options());
  // One texture per use: the sRGB image linearized for colour, raw for the normal map.
  ASSERT_EQ(s.textures.size(), 2u);
  EXPECT_EQ(s.materials[0].color.texture, s.materials[1].color.texture);
  ASSERT_NE(s.materials[1].normalMap, s.materials[1].color.texture);
  const Texture& colour = s.textures[size_t(s.materials[0].color.texture)];
  const Texture& normal = s.textures[size_t(s.materials[1].normalMap)];
  EXPECT_TRUE(colour.isImage());
  EXPECT_NEAR(colour.eval(Vec2(0.5f, 0.5f)).x, srgbToLinear(encodedHalf()), 1e-4f);
  EXPECT_NEAR(colour.eval(Vec2(0.5f, 0.5f)).x, 0.5f, 0.01f);
  EXPECT_NEAR(normal.eval(Vec2(0.5f, 0.5f)).y, encodedHalf(), 1e-4f);
}

TEST(SceneLoaderTextures, LinearColourSpaceSharesOneTexture) {
  AssetDir dir("linear");
  const json textures = {{"grey", {{"type", "image"}, {"file", "tex/grey.png"}, {"color_space", "linear"}, {"wrap", "clamp"}}}};
  const SceneDesc s = parseScene(sceneWith(textures, {{"b", {{"color", "grey"}, {"normal_map", "grey"}}}}), dir.options());
  ASSERT_EQ(s.textures.size(), 1u);
  EXPECT_EQ(s.materials[0].color.texture, s.materials[0].normalMap);
  EXPECT_NEAR(s.textures[0].eval(Vec2(0.5f, 0.5f)).z, encodedHalf(), 1e-4f);  // raw values as colour
}

TEST(SceneLoaderTextures, DataUriDecodesLikeTheFile) {
  AssetDir dir("data");
  const json textures = {{"grey", {{"type", "image"}, {"data", dir.dataUri()}}}};
  const SceneDesc s = parseScene(sceneWith(textures, colorUse("grey")), {});  // no asset root needed
  ASSERT_EQ(s.textures.size(), 1u);
  EXPECT_TRUE(s.textures[0].isImage());
  EXPECT_NEAR(s.textures[0].eval(Vec2(0.5f, 0.5f)).x, srgbToLinear(encodedHalf()), 1e-4f);
}

TEST(SceneLoaderTextures, ImageRules) {
  AssetDir dir("rules");
  auto image = [](json keys) {
    keys["type"] = "image";
    return sceneWith({{"t", keys}}, colorUse("t"));
  };
  const LoadOptions o = dir.options();
  EXPECT_TRUE(onlyIssue(image({{"file", "tex/grey.png"}, {"data", dir.dataUri()}}), "/textures/t",
                        "either \"file\" or \"data\", not both", o));
  EXPECT_TRUE(onlyIssue(image(json::object()), "/textures/t", "needs \"file\" (a path) or \"data\" (a data URI)", o));
  EXPECT_TRUE(onlyIssue(image({{"file", "tex/grey.png"}, {"wrap", "mirror"}}), "/textures/t/wrap",
                        "must be one of \"repeat\", \"clamp\", got \"mirror\"", o));
  EXPECT_TRUE(onlyIssue(image({{"file", "tex/grey.png"}, {"color_space", "sRGB"}}), "/textures/t/color_space",
                        "(did you mean \"srgb\"?)", o));
  EXPECT_TRUE(onlyIssue(image({{"data", "data:image/png;base64,iVBORw0KGgo*"}}), "/textures/t/data",
                        "invalid base64: '*' at offset", o));
  EXPECT_TRUE(onlyIssue(image({{"data", "data:image/png;base64,iVBORw0KGh=="}}), "/textures/t/data",
                        "invalid base64: non-zero padding bits", o));
  EXPECT_TRUE(onlyIssue(image({{"data", "data:text/html;base64,aGk="}}), "/textures/t/data",
                        "unsupported media type \"text/html\"", o));
  EXPECT_TRUE(onlyIssue(image({{"data", "tex/grey.png"}}), "/textures/t/data", "must be a data URI", o));
  EXPECT_TRUE(onlyIssue(image({{"data", "data:image/png;base64," + encodeBase64({'h', 'e', 'l', 'l', 'o', '!'})}}),
                        "/textures/t/data", "cannot decode the image/png data", o));
  std::ofstream(dir.root / "tex/bad.png") << "not a png";
  EXPECT_TRUE(onlyIssue(image({{"file", "tex/bad.png"}}), "/textures/t/file", "cannot read the image: tex/bad.png", o));
}

TEST(SceneLoaderTextures, FilesMustStayInsideTheAssetRoot) {
  AssetDir dir("paths");
  const fs::path outside = dir.root.parent_path() / (dir.root.filename().string() + "_outside.png");
  fs::copy_file(dir.root / "tex/grey.png", outside, fs::copy_options::overwrite_existing);
  fs::create_symlink(outside, dir.root / "tex/link.png");
  fs::create_directory_symlink(dir.root.parent_path(), dir.root / "up");
  auto file = [](const std::string& path) {
    return sceneWith({{"t", {{"type", "image"}, {"file", path}}}}, colorUse("t"));
  };
  const LoadOptions o = dir.options();
  EXPECT_NO_THROW(parseScene(file("tex/../tex/grey.png"), o));
  EXPECT_TRUE(onlyIssue(file("../" + outside.filename().string()), "/textures/t/file", "leaves the asset root", o));
  EXPECT_TRUE(onlyIssue(file(outside.string()), "/textures/t/file", "absolute paths are not allowed", o));
  EXPECT_TRUE(onlyIssue(file("tex/link.png"), "/textures/t/file", "leaves the asset root", o));
  EXPECT_TRUE(onlyIssue(file("up/" + outside.filename().string()), "/textures/t/file", "leaves the asset root", o));
  EXPECT_TRUE(onlyIssue(file("tex/nothere.png"), "/textures/t/file", "file not found: \"tex/nothere.png\"", o));
  EXPECT_TRUE(onlyIssue(file("tex"), "/textures/t/file", "not a regular file", o));
  fs::remove(outside);
}

TEST(SceneLoaderTextures, PixelBudgetAndValidationOnlyLoads) {
  AssetDir dir("limits");
  LoadOptions o = dir.options();
  o.limits.maxTexturePixels = 3;  // the 2x2 image has 4
  const json one = {{"t", {{"type", "image"}, {"file", "tex/grey.png"}}}};
  EXPECT_TRUE(onlyIssue(sceneWith(one, colorUse("t")), "/textures/t/file", "limit of 3", o));
  o.limits.maxTexturePixels = 6;  // each image fits, both together do not
  const json two = {{"t", {{"type", "image"}, {"file", "tex/grey.png"}}}, {"u", {{"type", "image"}, {"data", dir.dataUri()}}}};
  EXPECT_TRUE(onlyIssue(sceneWith(two, colorUse("t")), "/textures/u/data", "decoded textures total 8 pixels, over the limit of 6", o));

  o = dir.options();
  o.loadAssets = false;  // validation only: files must exist, nothing is decoded
  std::ofstream(dir.root / "tex/bad.png") << "not a png";
  const SceneDesc s = parseScene(sceneWith({{"t", {{"type", "image"}, {"file", "tex/bad.png"}}}}, colorUse("t")), o);
  ASSERT_EQ(s.textures.size(), 1u);
  EXPECT_TRUE(s.textures[0].isImage());
  EXPECT_TRUE(onlyIssue(sceneWith({{"t", {{"type", "image"}, {"file", "tex/none.png"}}}}, colorUse("t")), "/textures/t/file",
                        "file not found", o));
  EXPECT_TRUE(onlyIssue(sceneWith({{"t", {{"type", "image"}, {"data", "data:image/png;base64,@@@@"}}}}, colorUse("t")),
                        "/textures/t/data", "invalid base64", o));
}

// LoadOptions::readAsset replaces the asset root: the loader asks it for each file by the name the
// scene wrote (the cluster serves a job's files from its database so), its message becomes the
// issue at the file's pointer, and the size limit still holds.
TEST(SceneLoaderTextures, AFileReaderServesTheFilesByName) {
  AssetDir dir("reader");
  std::vector<std::string> asked;
  LoadOptions o;  // no asset root at all
  o.readAsset = [&](const std::string& name, long long) -> std::variant<std::vector<unsigned char>, std::string> {
    asked.push_back(name);
    if (name == "tex/grey.png") return dir.png;
    return "\"" + name + "\" was not stored with the job";
  };
  const json ok = sceneWith({{"grey", {{"type", "image"}, {"file", "tex/grey.png"}}}}, colorUse("grey"));
  const SceneDesc s = parseScene(ok, o);
  ASSERT_EQ(s.textures.size(), 1u);
  EXPECT_NEAR(s.textures[0].eval(Vec2(0.5f, 0.5f)).x, srgbToLinear(encodedHalf()), 1e-4f);
  EXPECT_EQ(asked, std::vector<std::string>{"tex/grey.png"});
  EXPECT_TRUE(onlyIssue(sceneWith({{"g", {{"type", "image"}, {"file", "tex/other.png"}}}}, colorUse("g")),
                        "/textures/g/file", "\"tex/other.png\" was not stored with the job", o));
  o.limits.maxAssetFileBytes = 10;
  EXPECT_TRUE(onlyIssue(ok, "/textures/grey/file", "over the limit of 10", o));
  o.loadAssets = false;  // validation asks the reader too
  asked.clear();
  EXPECT_TRUE(onlyIssue(sceneWith({{"g", {{"type", "image"}, {"file", "tex/other.png"}}}}, colorUse("g")),
                        "/textures/g/file", "was not stored", o));
  EXPECT_EQ(asked, std::vector<std::string>{"tex/other.png"});
}
