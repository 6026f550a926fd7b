#pragma once
// The closed set of primitive types, listed once.
//
// Analytic shapes are Embree user geometry: one Embree geometry per type holds every primitive of
// that type (core/embree/geometry_set.h makes one group per entry of AnalyticShapes, and
// core/embree/embree_scene.cpp one dispatch record per group). Each type provides:
//   using Desc = ...;                   the scene format's description of it (what api/ fills)
//   static constexpr bool kFlat;        true when a ray leaving one of its primitives can never hit
//                                       that primitive again (a plane is crossed once): shadow and
//                                       secondary rays then skip it (EmbreeScene's `leaving`)
//   explicit Shape(const Desc&);
//   Bounds3 bounds() const;
//   bool intersect(const Ray&, float tmin, float tmax, float& tHit) const;
//   SurfaceHit surface(const Ray&, float tHit, bool parametric = true) const;
//                                       parametric false: uv and tangents may be left unset (hasUV
//                                       false); the sphere and the ellipsoid then skip their trigonometry
// and may provide (core/embree/user_geometry.h uses it for camera packets where it exists)
//   void intersectLanes(const RayLanes&, int n, int* hit, float* tHit) const;
//                                       intersect() for n rays at once, bit for bit, vectorisable
// Triangle meshes are Embree's own triangles, one geometry per mesh (MeshDesc).
//
// A new analytic primitive is its own header and source, one entry below, and its parser in
// api/parse_objects.cpp (plus the scene format's documentation and schema).
#include <variant>

#include "core/geometry/ellipsoid.h"
#include "core/geometry/plane.h"
#include "core/geometry/rectangle.h"
#include "core/geometry/sphere.h"
#include "core/geometry/triangle_mesh.h"
#include "core/math/type_list.h"

namespace specula {

using AnalyticShapes = TypeList<Sphere, Ellipsoid, Plane, Rectangle>;

struct MeshDesc { TriangleMesh mesh; };  // already transformed into world space

namespace detail {
template <class... Shapes>
using DescVariant = std::variant<typename Shapes::Desc..., MeshDesc>;
}  // namespace detail

// An object's shape in a SceneDesc: the Desc of one analytic type, or a mesh.
using ShapeDesc = AnalyticShapes::apply<detail::DescVariant>;

// The analytic type whose Desc is `Desc`.
template <class Desc>
using ShapeOf = TypeWithDesc<AnalyticShapes, Desc>;

}  // namespace specula
