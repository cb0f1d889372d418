#include "common/set/extent_pieces.h"

#include <algorithm>
#include <cmath>

#include "common/set/structure.h"

namespace setmpi {

namespace {

using DVec3 = glm::dvec3;

// Sutherland-Hodgman: the part of a convex or concave planar polygon on the side x_a >= c
// (keepAbove) or x_a <= c of a plane. Exact enough: the pieces' bounds are inflated after.
std::vector<DVec3> ClipPolygon(const std::vector<DVec3>& poly, int a, double c, bool keepAbove) {
    std::vector<DVec3> out;
    const size_t n = poly.size();
    for (size_t i = 0; i < n; ++i) {
        const DVec3& p = poly[i];
        const DVec3& q = poly[(i + 1) % n];
        const double fp = keepAbove ? p[a] - c : c - p[a];
        const double fq = keepAbove ? q[a] - c : c - q[a];
        if (fp >= 0.0) out.push_back(p);
        if ((fp >= 0.0) != (fq >= 0.0)) {
            const double s = fp / (fp - fq);
            DVec3 x = p + s * (q - p);
            x[a] = c;
            out.push_back(x);
        }
    }
    return out;
}

std::vector<DVec3> Vertices(const Scene& scene, uint32_t id) {
    const PrimRef& p = scene.prims[id];
    std::vector<DVec3> v;
    if (p.kind == PrimKind::kTriangle) {
        const Triangle& t = scene.triangles[p.index];
        v = {DVec3(t.v0), DVec3(t.v1), DVec3(t.v2)};
    } else if (p.kind == PrimKind::kPolygon) {
        const Polygon& poly = scene.polygons[p.index];
        for (uint32_t i = 0; i < poly.nVertices; ++i) {
            v.emplace_back(scene.polygonVertices[poly.firstVertex + i]);
        }
    }
    return v;
}

}  // namespace

std::vector<ExtentPiece> ExtentPieces(const SetStructure& set, bool newMarking) {
    const Scene& scene = set.GetScene();
    std::vector<ExtentPiece> pieces;
    pieces.reserve(set.InsertedIds().size());
    for (uint32_t id : set.InsertedIds()) {
        const Aabb& extent = set.Extents()[id];
        const std::vector<DVec3> verts = newMarking ? Vertices(scene, id) : std::vector<DVec3>{};
        if (verts.empty()) {
            pieces.push_back(ExtentPiece{id, extent});
            continue;
        }
        // Split the axes that are long against the longest into 2 or 3, so a slanted
        // primitive leaves out the boxes it does not pass through.
        DVec3 lo(verts[0]), hi(verts[0]);
        for (const DVec3& v : verts) {
            lo = glm::min(lo, v);
            hi = glm::max(hi, v);
        }
        const DVec3 e = hi - lo;
        const double eMax = std::max(std::max(e.x, e.y), e.z);
        int k[3];
        for (int a = 0; a < 3; ++a) {
            k[a] = eMax > 0.0 ? std::clamp(int(std::lround(3.0 * e[a] / eMax)), 1, 3) : 1;
        }
        for (int i = 0; i < k[0]; ++i) {
            for (int j = 0; j < k[1]; ++j) {
                for (int l = 0; l < k[2]; ++l) {
                    const int cell[3] = {i, j, l};
                    std::vector<DVec3> part = verts;
                    for (int a = 0; a < 3 && !part.empty(); ++a) {
                        if (k[a] == 1) continue;
                        const double c0 = lo[a] + e[a] * cell[a] / k[a];
                        const double c1 = cell[a] + 1 == k[a] ? hi[a] : lo[a] + e[a] * (cell[a] + 1) / k[a];
                        if (cell[a] > 0) part = ClipPolygon(part, a, c0, true);
                        if (!part.empty() && cell[a] + 1 < k[a]) part = ClipPolygon(part, a, c1, false);
                    }
                    if (part.empty()) continue;
                    // The part's bounds rounded outward to float, so they hold it exactly.
                    Aabb raw;
                    for (const DVec3& v : part) {
                        Vec3 down, up;
                        for (int a = 0; a < 3; ++a) {
                            down[a] = float(v[a]);
                            up[a] = down[a];
                            if (double(down[a]) > v[a]) down[a] = std::nextafter(down[a], -kInf);
                            if (double(up[a]) < v[a]) up[a] = std::nextafter(up[a], kInf);
                        }
                        raw.Extend(down);
                        raw.Extend(up);
                    }
                    // Inside the extent, inflated like it.
                    Aabb box = set.InflateBox(raw);
                    box.lo = glm::max(box.lo, extent.lo);
                    box.hi = glm::min(box.hi, extent.hi);
                    pieces.push_back(ExtentPiece{id, box});
                }
            }
        }
    }
    return pieces;
}

}  // namespace setmpi
