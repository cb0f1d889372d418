#include "common/geometry/shading_normal.h"

#include <cmath>

namespace setmpi {
namespace {

// Barycentric weights of p's projection in triangle (a, b, c), clamped to the triangle (a hit
// point lies in it up to rounding).
Vec3 Barycentric(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
    const Vec3 n = glm::cross(b - a, c - a);
    const float area = glm::dot(n, n);
    if (!(area > 0.0f)) return Vec3(1.0f / 3.0f);
    float wa = glm::dot(glm::cross(c - b, p - b), n) / area;
    float wb = glm::dot(glm::cross(a - c, p - c), n) / area;
    float wc = glm::dot(glm::cross(b - a, p - a), n) / area;
    wa = std::max(wa, 0.0f);
    wb = std::max(wb, 0.0f);
    wc = std::max(wc, 0.0f);
    const float sum = wa + wb + wc;
    return sum > 0.0f ? Vec3(wa, wb, wc) / sum : Vec3(1.0f / 3.0f);
}

}  // namespace

Vec3 ShadingNormal(const Scene& scene, uint32_t primId, const Vec3& point, const Vec3& geometric) {
    const uint32_t offset = scene.normalOffset.empty() ? UINT32_MAX : scene.normalOffset[primId];
    if (offset == UINT32_MAX) return geometric;
    const PrimRef& ref = scene.prims[primId];
    const Vec3* vn = scene.vertexNormals.data() + offset;
    Vec3 n(0.0f);
    if (ref.kind == PrimKind::kTriangle) {
        const Triangle& t = scene.triangles[ref.index];
        const Vec3 w = Barycentric(point, t.v0, t.v1, t.v2);
        n = w.x * vn[0] + w.y * vn[1] + w.z * vn[2];
    } else if (ref.kind == PrimKind::kPolygon) {
        // A fan from the first vertex: the weights of the fan triangle nearest the point.
        const Polygon& poly = scene.polygons[ref.index];
        const Vec3* v = scene.polygonVertices.data() + poly.firstVertex;
        float bestMiss = kInf;
        for (uint32_t i = 1; i + 1 < poly.nVertices; ++i) {
            const Vec3 w = Barycentric(point, v[0], v[i], v[i + 1]);
            const Vec3 q = w.x * v[0] + w.y * v[i] + w.z * v[i + 1];
            const float miss = glm::length(q - point);
            if (miss < bestMiss) {
                bestMiss = miss;
                n = w.x * vn[0] + w.y * vn[i] + w.z * vn[i + 1];
            }
        }
    } else {
        return geometric;
    }
    const float len = glm::length(n);
    if (!(len > 0.0f)) return geometric;
    n /= len;
    // On the geometric normal's side, so front and back stay what the intersection said.
    return glm::dot(n, geometric) < 0.0f ? -n : n;
}

}  // namespace setmpi
