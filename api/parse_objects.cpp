// The "objects" array: one parser per object type, chosen from an explicit table.
#include "api/did_you_mean.h"
#include "api/json_values.h"
#include "api/load_context.h"
#include "api/shape_checks.h"
#include "api/type_table.h"

namespace specula::api {
namespace {

using Shape = decltype(ObjectDesc::shape);
using ShapeParser = std::optional<Shape> (*)(ObjectReader&, LoadContext&);

// Shape keys have no defaults in the contract, so every one it lists as non-optional is required.
// Positions are read relative to the camera (readPoint, ctx.origin).
std::optional<Shape> parseSphere(ObjectReader& r, LoadContext& ctx) {
  SphereDesc s;
  std::optional<Vec3> center;
  std::optional<float> radius;
  if (auto n = r.require("center")) center = readPoint(*n, ctx.origin);
  if (auto n = r.require("radius")) radius = readFloat(*n, NumberRule::positive());
  if (!center || !radius) return std::nullopt;
  s.center = *center;
  s.radius = *radius;
  return Shape(s);
}

std::optional<Shape> parseEllipsoid(ObjectReader& r, LoadContext& ctx) {
  EllipsoidDesc e;
  std::optional<Vec3> center;
  if (auto n = r.require("center")) center = readPoint(*n, ctx.origin);
  auto axesNode = r.require("axes");
  if (!axesNode) return std::nullopt;
  const auto& axes = axesNode->value();
  if (!axes.is_array() || axes.size() != 3) {
    axesNode->expected("an array of 3 semi-axis vectors");
    return std::nullopt;
  }
  bool ok = center.has_value();
  for (size_t i = 0; i < 3; ++i) {
    if (auto v = readNonzeroVec3(axesNode->element(i))) e.axes[i] = *v;
    else ok = false;
  }
  if (!ok) return std::nullopt;
  // Relative tolerance: |cos| <= 1e-4 between every pair (an ellipsoid needs an orthogonal frame).
  for (int i = 0; i < 3; ++i) {
    for (int j = i + 1; j < 3; ++j) {
      if (!nearlyOrthogonal(e.axes[i], e.axes[j])) {
        axesNode->fail("the semi-axes must be mutually orthogonal, but axes " + std::to_string(i) + " and " +
                       std::to_string(j) + " have cosine " + formatRounded(cosineBetween(e.axes[i], e.axes[j]), 4));
        return std::nullopt;
      }
    }
  }
  e.center = *center;
  return Shape(e);
}

std::optional<Shape> parsePlane(ObjectReader& r, LoadContext& ctx) {
  PlaneDesc p;
  std::optional<Vec3> point, normal;
  if (auto n = r.require("point")) point = readPoint(*n, ctx.origin);
  if (auto n = r.require("normal")) normal = readNonzeroVec3(*n);
  bool ok = point && normal;
  if (auto n = r.get("u_axis")) {
    auto u = readNonzeroVec3(*n);
    if (u && normal && nearlyParallel(*u, *normal)) {
      n->fail("must not be parallel to the normal, got " + describeJson(n->value()));
      ok = false;
    } else if (u) {
      p.uAxis = *u;
    } else {
      ok = false;
    }
  }
  if (auto n = r.get("uv_scale")) {
    if (auto s = readPositiveScale2(*n)) p.uvScale = *s;
    else ok = false;
  }
  if (!ok) return std::nullopt;
  p.point = *point;
  p.normal = *normal;
  return Shape(p);
}

std::optional<Shape> parseRectangle(ObjectReader& r, LoadContext& ctx) {
  RectangleDesc d;
  if (!readParallelogram(r, ctx.origin, d.corner, d.edgeU, d.edgeV)) return std::nullopt;
  return Shape(d);
}

std::optional<Shape> parseMeshShape(ObjectReader& r, LoadContext& ctx) {
  auto mesh = parseMesh(r, ctx);
  if (!mesh) return std::nullopt;
  return Shape(std::move(*mesh));
}

const TypeTable<ShapeParser>& objectFactories() {
  static const TypeTable<ShapeParser> table = {
      {"sphere", parseSphere}, {"ellipsoid", parseEllipsoid}, {"plane", parsePlane},
      {"rectangle", parseRectangle}, {"mesh", parseMeshShape}};
  return table;
}

void parseObject(LoadContext& ctx, const JsonNode& node) {
  ObjectReader r(node);
  if (!r.valid()) return;
  const ShapeParser parser = lookupType(r, objectFactories(), "object");
  if (!parser) return;
  auto shape = parser(r, ctx);
  std::optional<int> material;
  if (auto n = r.require("material")) material = materialReference(ctx, *n);
  r.reportUnknownKeys();
  if (shape && material) ctx.scene.objects.push_back(ObjectDesc{std::move(*shape), *material});
}

}  // namespace

void parseObjects(LoadContext& ctx, const JsonNode& node) {
  if (!node.value().is_array()) return node.expected("an array of objects");
  for (size_t i = 0; i < node.value().size(); ++i) parseObject(ctx, node.element(i));
}

}  // namespace specula::api
