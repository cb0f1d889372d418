#include "common/geometry/leaving_point.h"

#include <cmath>

namespace setmpi {

Vec3 LeavingPoint(const Scene& scene, const Vec3& p, const Vec3& n, int32_t primId) {
    const Aabb& b = scene.primBounds[primId];
    const float mag = std::max(std::max(std::abs(p.x), std::abs(p.y)), std::abs(p.z));
    const Vec3 e = b.Extent();
    const float size = std::max(std::max(e.x, e.y), e.z);
    const float offset = 64.0f * Gamma(1) * mag + 1e-5f * size;
    return p + offset * n;
}

}  // namespace setmpi
