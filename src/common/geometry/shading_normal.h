// The normal a hit is shaded with: the geometric one, or for "pp" patches (and OBJ faces with
// normals) the vertex normals interpolated at the hit point (smooth shading).
#pragma once

#include <cstdint>

#include "common/geometry/geometry.h"
#include "common/geometry/scene.h"

namespace setmpi {

// Interpolated at `point` for primitives with vertex normals, on the side of `geometric`
// (the primitive's geometric normal); `geometric` itself for the others.
Vec3 ShadingNormal(const Scene& scene, uint32_t primId, const Vec3& point, const Vec3& geometric);

}  // namespace setmpi
