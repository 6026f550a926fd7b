#pragma once
// The scene's primitives grouped by type, ready to be handed to Embree: one Embree geometry per
// analytic type (N primitives each), one per triangle mesh, one for the visible area lights.
#include <vector>

#include "core/geometry/ellipsoid.h"
#include "core/geometry/plane.h"
#include "core/geometry/rectangle.h"
#include "core/geometry/sphere.h"
#include "core/geometry/triangle_mesh.h"

namespace specula {

template <class Shape>
struct ShapeGroup {
  std::vector<Shape> shapes;
  std::vector<int> ids;  // per shape: object index (light index for the area-light group)
  void add(const Shape& s, int id) { shapes.push_back(s); ids.push_back(id); }
  bool empty() const { return shapes.empty(); }
};

struct GeometrySet {
  ShapeGroup<Sphere> spheres;
  ShapeGroup<Ellipsoid> ellipsoids;
  ShapeGroup<Plane> planes;
  ShapeGroup<Rectangle> rectangles;
  std::vector<TriangleMesh> meshes;
  std::vector<int> meshObjects;
  ShapeGroup<Rectangle> areaLights;  // visible area lights: seen by camera/secondary rays only
};

}  // namespace specula
