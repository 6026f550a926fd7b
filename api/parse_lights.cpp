// The "lights" array: one parser per light type, chosen from an explicit table.
#include "api/did_you_mean.h"
#include "api/json_values.h"
#include "api/load_context.h"
#include "api/shape_checks.h"
#include "api/type_table.h"

namespace specula::api {
namespace {

// Positions come back relative to `origin`, the camera position (readPoint).
using LightParser = std::optional<LightDesc> (*)(ObjectReader&, DVec3 origin);

// Power keys (intensity, irradiance, radiance) are required: the contract lists no default, and a
// light whose power was forgotten (or misspelt) is a mistake better reported than rendered black
// or white.
std::optional<LightDesc> parsePoint(ObjectReader& r, DVec3 origin) {
  PointLightDesc l;
  std::optional<Vec3> position;
  std::optional<Color> intensity;
  if (auto n = r.require("position")) position = readPoint(*n, origin);
  if (auto n = r.require("intensity")) intensity = readColor(*n);
  if (!position || !intensity) return std::nullopt;
  l.position = *position;
  l.intensity = *intensity;
  return LightDesc(l);
}

std::optional<LightDesc> parseDirectional(ObjectReader& r, DVec3) {
  DirectionalLightDesc l;
  std::optional<Vec3> direction;
  std::optional<Color> irradiance;
  if (auto n = r.require("direction")) direction = readNonzeroVec3(*n);
  if (auto n = r.require("irradiance")) irradiance = readColor(*n);
  if (!direction || !irradiance) return std::nullopt;
  l.direction = normalisableDirection(*direction);  // any nonzero length (the core normalises in float)
  l.irradiance = *irradiance;
  return LightDesc(l);
}

std::optional<LightDesc> parseArea(ObjectReader& r, DVec3 origin) {
  AreaLightDesc l;
  bool ok = readParallelogram(r, origin, l.corner, l.edgeU, l.edgeV);
  if (auto n = r.require("radiance")) {
    if (auto v = readColor(*n)) l.radiance = *v;
    else ok = false;
  } else {
    ok = false;
  }
  if (auto n = r.get("two_sided")) {
    if (auto v = readBool(*n)) l.twoSided = *v;
    else ok = false;
  }
  if (auto n = r.get("visible")) {
    if (auto v = readBool(*n)) l.visible = *v;
    else ok = false;
  }
  if (!ok) return std::nullopt;
  return LightDesc(l);
}

const TypeTable<LightParser>& lightFactories() {
  static const TypeTable<LightParser> table = {
      {"point", parsePoint}, {"directional", parseDirectional}, {"area", parseArea}};
  return table;
}

void parseLight(LoadContext& ctx, const JsonNode& node) {
  ObjectReader r(node);
  if (!r.valid()) return;
  const LightParser parser = lookupType(r, lightFactories(), "light");
  if (!parser) return;
  auto light = parser(r, ctx.origin);
  r.reportUnknownKeys();
  if (light) ctx.scene.lights.push_back(*light);
}

}  // namespace

void parseLights(LoadContext& ctx, const JsonNode& node) {
  if (!node.value().is_array()) return node.expected("an array of lights");
  for (size_t i = 0; i < node.value().size(); ++i) parseLight(ctx, node.element(i));
}

}  // namespace specula::api
