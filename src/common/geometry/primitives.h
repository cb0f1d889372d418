// Ray-primitive intersection routines. Every accelerator calls exactly these, so all of them
// return the same t for the same (ray, primitive): the basis of the exactness tests.
#pragma once

#include <cstdint>

#include "common/geometry/geometry.h"
#include "common/geometry/scene.h"

namespace setmpi {

// Each routine returns true and sets t when the ray meets the visible side of the primitive
// at a t inside ray.t. `flags` are the PrimRef flags (sidedness).
bool IntersectSphere(const Sphere& s, uint8_t flags, const Ray& ray, float& t);
bool IntersectTriangle(const Triangle& tri, uint8_t flags, const Ray& ray, float& t);
bool IntersectPolygon(const Polygon& poly, const Vec3* vertices, uint8_t flags, const Ray& ray,
                      float& t);
bool IntersectCone(const Cone& cone, uint8_t flags, const Ray& ray, float& t);

// Dispatch on the primitive's kind. Degenerate primitives never hit.
bool IntersectPrimitive(const Scene& scene, uint32_t primId, const Ray& ray, float& t);

// The geometric normal at a hit point, outward for spheres and cones, the front-face normal
// for polygons (not flipped toward the ray).
Vec3 GeometricNormal(const Scene& scene, uint32_t primId, const Vec3& point);

}  // namespace setmpi
