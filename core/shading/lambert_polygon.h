#pragma once
// Lambert's formula: how much of a diffuse surface's hemisphere a polygonal light fills, weighted by
// the cosine, in closed form. What the analytic half of the direct-light estimators needs
// (docs/numerics.md, "Light sampling"): an unshadowed Lambertian point under a light of uniform
// radiance L reflects rho / pi * L * clippedCosineIntegral(...).
#include "core/math/dvec.h"

namespace specula {

// The integral over the directions w from x through the polygon of max(0, n . w) dw, for a planar
// convex polygon with corners c[0..count-1] (count <= 8) and a unit normal n at x. The polygon is
// clipped to the half-space above x's tangent plane first (where the cosine is positive), then
// (1/2) |sum_i Theta_i n . (u_i x u_(i+1)) / |u_i x u_(i+1)||, u_i = c_i - x and Theta_i the angle
// between u_i and u_(i+1) (Lambert 1760; Arvo 1995). Double precision throughout; 0 when nothing of
// the polygon is above the plane. Either side of the polygon may face x.
double clippedCosineIntegral(const DVec3* corners, int count, DVec3 x, DVec3 n);

}  // namespace specula
