// Where secondary and shadow rays leave a surface, so that they never hit it again ("acne").
#pragma once

#include <cstdint>

#include "common/geometry/geometry.h"
#include "common/geometry/scene.h"

namespace setmpi {

// The hit point p moved along n (the geometric normal, on the side the ray goes) by 64 ulps
// of the point's magnitude plus 1e-5 of the primitive's size: never a fixed epsilon, since
// the point's rounding grows with its magnitude and a primitive's own intersection error with
// its size.
Vec3 LeavingPoint(const Scene& scene, const Vec3& p, const Vec3& n, int32_t primId);

}  // namespace setmpi
