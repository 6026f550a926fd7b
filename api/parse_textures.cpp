// The "textures" section: checker and image textures, and their core Textures per use.
#include <exception>

#include "api/asset_file.h"
#include "api/data_uri.h"
#include "api/did_you_mean.h"
#include "api/json_values.h"
#include "api/load_context.h"
#include "api/type_table.h"
#include "core/image/image_io.h"
#include "core/image/tonemap.h"

namespace specula::api {
namespace {

void parseChecker(ObjectReader& r, LoadContext&, TextureSpec& spec) {
  // The contract gives no defaults here; these are CheckerTexture's (scale 1, white on black).
  if (auto n = r.get("scale"))
    if (auto v = readPositiveScale2(*n)) spec.checker.scale = *v;
  if (auto n = r.get("color_a"))
    if (auto v = readColor(*n)) spec.checker.colorA = *v;
  if (auto n = r.get("color_b"))
    if (auto v = readColor(*n)) spec.checker.colorB = *v;
}

// Counts the decoded pixels against the scene's texture budget.
void keepImage(LoadContext& ctx, const JsonNode& node, FloatImage image, TextureSpec& spec) {
  if (image.width <= 0 || image.height <= 0) {
    node.fail("the image is empty");
    return;
  }
  const long long pixels = (long long)image.width * image.height;
  ctx.texturePixels += pixels;
  if (ctx.texturePixels > ctx.options.limits.maxTexturePixels) {
    node.fail("decoded textures total " + std::to_string(ctx.texturePixels) + " pixels, over the limit of " +
              std::to_string(ctx.options.limits.maxTexturePixels));
    return;
  }
  spec.raw = std::make_shared<const FloatImage>(std::move(image));
}

void loadImageFile(LoadContext& ctx, const JsonNode& node, TextureSpec& spec) {
  auto name = readString(node);
  if (!name) return;
  if (!ctx.options.loadAssets) {
    if (auto problem = checkAsset(ctx, *name)) node.fail(*problem);
    return;
  }
  auto bytes = readAsset(ctx, *name);
  if (auto* problem = std::get_if<std::string>(&bytes)) return node.fail(*problem);
  try {
    // Errors name the image as the scene wrote it: decoding is from memory, no path is involved.
    keepImage(ctx, node, decodeImageMemory(std::get<AssetBytes>(bytes), ctx.options.limits.maxTexturePixels, *name),
              spec);
  } catch (const std::exception& e) {
    node.fail(std::string("cannot read the image: ") + e.what());
  }
}

void loadImageData(LoadContext& ctx, const JsonNode& node, TextureSpec& spec) {
  auto uri = readString(node);
  if (!uri) return;
  std::string error;
  auto data = parseImageDataUri(*uri, error);
  if (!data) return node.fail(error);
  if (!ctx.options.loadAssets) return;
  try {
    keepImage(ctx, node, decodeImageMemory(data->bytes, ctx.options.limits.maxTexturePixels), spec);
  } catch (const std::exception& e) {
    node.fail(std::string("cannot decode the ") + data->mediaType + " data: " + e.what());
  }
}

void parseImage(ObjectReader& r, LoadContext& ctx, TextureSpec& spec) {
  spec.isImage = true;
  auto file = r.get("file");
  auto data = r.get("data");
  if (file && data) {
    r.node().fail("an image texture takes either \"file\" or \"data\", not both");
  } else if (!file && !data) {
    r.node().fail("an image texture needs \"file\" (a path) or \"data\" (a data URI)");
  } else if (file) {
    loadImageFile(ctx, *file, spec);
  } else {
    loadImageData(ctx, *data, spec);
  }
  if (auto n = r.get("wrap"))
    if (auto v = readEnum<bool>(*n, {{"repeat", true}, {"clamp", false}})) spec.repeat = *v;
  if (auto n = r.get("color_space"))
    if (auto v = readEnum<bool>(*n, {{"srgb", true}, {"linear", false}})) spec.srgb = *v;
}

using TextureParser = void (*)(ObjectReader&, LoadContext&, TextureSpec&);
const TypeTable<TextureParser>& textureFactories() {
  static const TypeTable<TextureParser> table = {
      {"checker", parseChecker}, {"image", parseImage}};
  return table;
}

std::shared_ptr<const FloatImage> placeholderImage() {
  // Validation-only loads decode nothing; a grey texel keeps the SceneDesc well formed.
  static const auto image = [] {
    auto img = std::make_shared<FloatImage>(1, 1);
    img->set(0, 0, Color(0.5f));
    return std::shared_ptr<const FloatImage>(img);
  }();
  return image;
}

std::shared_ptr<const FloatImage> linearized(const FloatImage& raw) {
  auto out = std::make_shared<FloatImage>(raw);
  for (float& v : out->rgb) v = srgbToLinear(v);
  return out;
}

}  // namespace

void parseTextures(LoadContext& ctx, const JsonNode& node) {
  if (!node.value().is_object()) return node.expected("an object mapping texture names to textures");
  for (const auto& item : node.value().items()) {
    TextureSpec& spec = ctx.textures[item.key()];
    const JsonNode texNode = node.child(item.key());
    spec.pointer = texNode.pointer();
    ObjectReader r(texNode);
    if (!r.valid()) continue;
    const size_t issuesBefore = ctx.issues.size();
    const TextureParser parser = lookupType(r, textureFactories(), "texture");
    if (!parser) continue;
    parser(r, ctx, spec);
    r.reportUnknownKeys();
    spec.valid = ctx.issues.size() == issuesBefore;
  }
}

bool checkTextureName(LoadContext& ctx, const JsonNode& node, const std::string& name) {
  if (ctx.textures.count(name)) return true;
  std::vector<std::string> names;
  for (const auto& entry : ctx.textures) names.push_back(entry.first);
  node.fail("unknown texture " + quote(name) +
            suggestionSuffix(name, names, "defined textures", "no textures are defined"));
  return false;
}

int textureIndex(LoadContext& ctx, const std::string& name, TextureUse use) {
  TextureSpec& spec = ctx.textures.at(name);
  if (!spec.valid) return -1;
  // Checkers and linear images read the same for colour and normal maps: one core Texture.
  const bool needsLinearizing = spec.isImage && spec.srgb && use == TextureUse::Color;
  int& slot = needsLinearizing ? spec.colorIndex : spec.rawIndex;
  if (slot >= 0) return slot;
  Texture texture;
  if (!spec.isImage) {
    texture = Texture::checker(spec.checker);
  } else {
    std::shared_ptr<const FloatImage> image = placeholderImage();
    if (spec.raw) image = needsLinearizing ? linearized(*spec.raw) : spec.raw;
    texture = Texture::image(ImageTexture{image, spec.repeat});
  }
  slot = int(ctx.scene.textures.size());
  ctx.scene.textures.push_back(std::move(texture));
  return slot;
}

}  // namespace specula::api
