#pragma once
// The scene's primitives grouped by type, ready to be handed to Embree: one Embree geometry per
// analytic type (a ShapeGroup per entry of AnalyticShapes, core/geometry/shape_list.h), one per
// triangle mesh, one for the visible area lights.
#include <tuple>
#include <vector>

#include "core/geometry/shape_list.h"

namespace specula {

template <class Shape>
struct ShapeGroup {
  std::vector<Shape> shapes;
  std::vector<int> ids;  // per shape: object index (light index for the area-light group)
  void add(const Shape& s, int id) { shapes.push_back(s); ids.push_back(id); }
  bool empty() const { return shapes.empty(); }
};

template <class... Shapes>
using ShapeGroups = std::tuple<ShapeGroup<Shapes>...>;

struct GeometrySet {
  AnalyticShapes::apply<ShapeGroups> analytic;
  std::vector<TriangleMesh> meshes;
  std::vector<int> meshObjects;
  ShapeGroup<Rectangle> areaLights;  // visible area lights: seen by camera/secondary rays only

  template <class Shape>
  ShapeGroup<Shape>& group() { return std::get<ShapeGroup<Shape>>(analytic); }
  template <class Shape>
  const ShapeGroup<Shape>& group() const { return std::get<ShapeGroup<Shape>>(analytic); }
  // f(group) for each analytic group, in the order of AnalyticShapes.
  template <class F>
  void forEachGroup(F&& f) const {
    std::apply([&f](const auto&... groups) { (f(groups), ...); }, analytic);
  }
  bool hasAnalytic() const {
    bool any = false;
    forEachGroup([&any](const auto& g) { any = any || !g.empty(); });
    return any;
  }
};

}  // namespace specula
