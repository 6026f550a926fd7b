// The "materials" section and object material references (a name or an inline material).
#include "api/did_you_mean.h"
#include "api/json_values.h"
#include "api/load_context.h"

namespace specula::api {
namespace {

void parseMaterialBody(LoadContext& ctx, const JsonNode& node, MaterialSpec& spec) {
  spec.pointer = node.pointer();
  const size_t issuesBefore = ctx.issues.size();
  ObjectReader r(node);
  if (!r.valid()) return;
  Material& m = spec.material;
  if (auto n = r.get("color")) {
    if (n->value().is_string()) {
      const std::string name = n->value().get<std::string>();
      if (checkTextureName(ctx, *n, name)) spec.colorTexture = name;
    } else if (n->value().is_number() || n->value().is_array()) {
      if (auto v = readColor(*n)) m.color.constant = *v;
    } else {
      n->expected("a colour ([r, g, b] or a single number) or a texture name");
    }
  }
  if (auto n = r.get("specular"))
    if (auto v = readColor(*n)) m.specular = *v;
  if (auto n = r.get("shininess"))
    if (auto v = readFloat(*n, NumberRule::nonNegative())) m.shininess = *v;
  std::optional<double> reflect = 0.0, transmit = 0.0;
  if (auto n = r.get("reflect")) reflect = readNumber(*n, NumberRule::unit());
  if (auto n = r.get("transmit")) transmit = readNumber(*n, NumberRule::unit());
  if (reflect && transmit) {
    // A tiny tolerance so that 0.3 + 0.7 written in decimal is accepted.
    if (*reflect + *transmit > 1.0 + 1e-9) {
      node.fail("reflect + transmit must be <= 1, got " + formatNumber(*reflect) + " + " +
                formatNumber(*transmit) + " = " + formatRounded(*reflect + *transmit));
    }
    m.reflect = float(*reflect);
    m.transmit = float(*transmit);
  }
  if (auto n = r.get("ior"))
    if (auto v = readFloat(*n, NumberRule::positive())) m.ior = *v;
  if (auto n = r.get("fresnel"))
    if (auto v = readBool(*n)) m.fresnel = *v;
  if (auto n = r.get("normal_map")) {
    if (auto name = readString(*n))
      if (checkTextureName(ctx, *n, *name)) spec.normalMap = *name;
  }
  r.reportUnknownKeys();
  spec.valid = ctx.issues.size() == issuesBefore;
}

int instantiate(LoadContext& ctx, const MaterialSpec& spec) {
  Material m = spec.material;
  if (!spec.colorTexture.empty()) m.color.texture = textureIndex(ctx, spec.colorTexture, TextureUse::Color);
  if (!spec.normalMap.empty()) m.normalMap = textureIndex(ctx, spec.normalMap, TextureUse::NormalMap);
  ctx.scene.materials.push_back(m);
  return int(ctx.scene.materials.size()) - 1;
}

}  // namespace

void parseMaterials(LoadContext& ctx, const JsonNode& node) {
  if (!node.value().is_object()) return node.expected("an object mapping material names to materials");
  for (const auto& item : node.value().items())
    parseMaterialBody(ctx, node.child(item.key()), ctx.materials[item.key()]);
}

std::optional<int> materialReference(LoadContext& ctx, const JsonNode& node) {
  if (node.value().is_string()) {
    const std::string name = node.value().get<std::string>();
    auto it = ctx.materials.find(name);
    if (it == ctx.materials.end()) {
      std::vector<std::string> names;
      for (const auto& entry : ctx.materials) names.push_back(entry.first);
      node.fail("unknown material " + quote(name) +
                suggestionSuffix(name, names, "defined materials", "no materials are defined"));
      return std::nullopt;
    }
    MaterialSpec& spec = it->second;
    if (!spec.valid) return std::nullopt;  // its issues are already reported
    if (spec.index < 0) spec.index = instantiate(ctx, spec);
    return spec.index;
  }
  if (node.value().is_object()) {
    MaterialSpec spec;
    parseMaterialBody(ctx, node, spec);
    if (!spec.valid) return std::nullopt;
    return instantiate(ctx, spec);
  }
  node.expected("a material name or an inline material object");
  return std::nullopt;
}

}  // namespace specula::api
