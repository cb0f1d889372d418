#include "common/geometry/primitives.h"

#include <cmath>

namespace setmpi {
namespace {

// Which of a surface's two sides a ray reaching it from direction `facing` sees, and whether
// that side is a hit. `frontFacing`: the ray meets the side the outward (front) normal points to.
inline bool SideVisible(uint8_t flags, bool frontFacing) {
    if (flags & kTwoSided) return true;
    return (flags & kInsideVisible) ? !frontFacing : frontFacing;
}

}  // namespace

// Spheres: the formulation of Haines et al., "Precision Improvements for Ray/Sphere
// Intersection" (Ray Tracing Gems, 2019). The discriminant is r^2 - |f - (f.d)d|^2, which
// keeps its precision when the ray starts far away, and the near root avoids cancellation.
bool IntersectSphere(const Sphere& s, uint8_t flags, const Ray& ray, float& t) {
    const Vec3 f = ray.origin - s.center;
    const float b = -glm::dot(f, ray.dir);
    const Vec3 l = f + b * ray.dir;
    const float r2 = s.radius * s.radius;
    const float disc = r2 - glm::dot(l, l);
    if (disc < 0.0f) return false;
    const float c = glm::dot(f, f) - r2;
    const float q = b + std::copysign(std::sqrt(disc), b);
    float t0, t1;
    if (q == 0.0f) {
        t0 = t1 = 0.0f;  // origin at the centre of a zero-size sphere; cannot happen for r > 0
    } else {
        t0 = c / q;
        t1 = q;
    }
    if (t0 > t1) std::swap(t0, t1);
    // The near root is where the ray enters (the outer side), the far one where it leaves.
    if (SideVisible(flags, true) && ray.t.Contains(t0)) {
        t = t0;
        return true;
    }
    if (SideVisible(flags, false) && ray.t.Contains(t1)) {
        t = t1;
        return true;
    }
    return false;
}

// Watertight ray/triangle test (Woop, Benthin, Wald 2013; as in pbrt-v4). Vertices are
// translated to the ray origin, permuted so the direction's largest component is z, and
// sheared so the ray is the z axis; the 2-D edge functions then decide inside-ness exactly
// enough that a ray through a shared edge or vertex hits at least one of the triangles.
bool IntersectTriangle(const Triangle& tri, uint8_t flags, const Ray& ray, float& t) {
    const Vec3 ad = glm::abs(ray.dir);
    const int kz = (ad.x > ad.y) ? (ad.x > ad.z ? 0 : 2) : (ad.y > ad.z ? 1 : 2);
    const int kx = kz == 2 ? 0 : kz + 1;
    const int ky = kx == 2 ? 0 : kx + 1;  // cyclic permutation: keeps orientation
    // Plain arrays: glm's vec3 indexing by a variable is a switch.
    const float dir[3] = {ray.dir.x, ray.dir.y, ray.dir.z};
    const float dz = dir[kz];
    const float sx = -dir[kx] / dz;
    const float sy = -dir[ky] / dz;
    const float sz = 1.0f / dz;

    const Vec3 q0 = tri.v0 - ray.origin, q1 = tri.v1 - ray.origin, q2 = tri.v2 - ray.origin;
    const float a0[3] = {q0.x, q0.y, q0.z}, a1[3] = {q1.x, q1.y, q1.z}, a2[3] = {q2.x, q2.y, q2.z};
    Vec3 p0(a0[kx], a0[ky], a0[kz]);
    Vec3 p1(a1[kx], a1[ky], a1[kz]);
    Vec3 p2(a2[kx], a2[ky], a2[kz]);
    p0.x += sx * p0.z;
    p0.y += sy * p0.z;
    p1.x += sx * p1.z;
    p1.y += sy * p1.z;
    p2.x += sx * p2.z;
    p2.y += sy * p2.z;

    float e0 = p1.x * p2.y - p1.y * p2.x;
    float e1 = p2.x * p0.y - p2.y * p0.x;
    float e2 = p0.x * p1.y - p0.y * p1.x;
    // On an exact zero the float products may have lost the sign: redo them in double.
    if (e0 == 0.0f || e1 == 0.0f || e2 == 0.0f) {
        e0 = float(double(p1.x) * p2.y - double(p1.y) * p2.x);
        e1 = float(double(p2.x) * p0.y - double(p2.y) * p0.x);
        e2 = float(double(p0.x) * p1.y - double(p0.y) * p1.x);
    }
    if ((e0 < 0 || e1 < 0 || e2 < 0) && (e0 > 0 || e1 > 0 || e2 > 0)) return false;
    const float det = e0 + e1 + e2;
    if (det == 0.0f) return false;

    // det = dot(N, dir) / dir[kz] with N = (v1-v0)x(v2-v0) (the permutation is cyclic and the
    // shear has unit determinant), so the ray meets the front side iff det * dz < 0.
    const bool front = (det < 0) != (dz < 0);
    if (!SideVisible(flags, front)) return false;

    p0.z *= sz;
    p1.z *= sz;
    p2.z *= sz;
    const float tScaled = e0 * p0.z + e1 * p1.z + e2 * p2.z;
    const float tHit = tScaled / det;
    if (!(tHit >= ray.t.min && tHit <= ray.t.max)) return false;
    t = tHit;
    return true;
}

// Planar polygon: plane hit, then the crossing-number test in the projection that drops the
// normal's dominant axis. Works for concave polygons; computed relative to the first vertex
// so the numbers stay as small as the polygon.
// Aligned on a cache line: gears spends a third of its trace in the crossing-number loop, and
// that loop ran 12% slower when unrelated code elsewhere moved the function to 48 bytes past a
// 64-byte boundary (the same instructions, counted by scripts/bench/bench-instructions).
__attribute__((aligned(64))) bool IntersectPolygon(const Polygon& poly, const Vec3* vertices, uint8_t flags, const Ray& ray,
                      float& t) {
    const float denom = glm::dot(poly.normal, ray.dir);
    if (denom == 0.0f) return false;  // parallel to the plane (edge-on): no area is hit
    if (!SideVisible(flags, denom < 0.0f)) return false;
    const Vec3* v = vertices + poly.firstVertex;
    const Vec3 w = v[0] - ray.origin;
    const float tHit = glm::dot(poly.normal, w) / denom;
    if (!(tHit >= ray.t.min && tHit <= ray.t.max)) return false;

    const int ax = poly.dropAxis == 0 ? 1 : 0;
    const int ay = poly.dropAxis == 2 ? 1 : 2;
    // Hit point relative to v[0]: (origin - v0) + t * dir.
    const float px = -w[ax] + tHit * ray.dir[ax];
    const float py = -w[ay] + tHit * ray.dir[ay];
    bool inside = false;
    const uint32_t n = poly.nVertices;
    float bx = v[n - 1][ax] - v[0][ax], by = v[n - 1][ay] - v[0][ay];
    for (uint32_t i = 0; i < n; ++i) {
        const float cx = v[i][ax] - v[0][ax], cy = v[i][ay] - v[0][ay];
        // Half-open rule on y so a vertex on the scan line is counted once.
        if ((cy > py) != (by > py)) {
            const float cross = (bx - cx) * (py - cy) - (px - cx) * (by - cy);
            if ((cross > 0) == (by > cy)) inside = !inside;
        }
        bx = cx;
        by = cy;
    }
    if (!inside) return false;
    t = tHit;
    return true;
}

// Open cone or cylinder: |q|^2 = r(s)^2 where s is the distance along the axis from the base,
// q the offset perpendicular to the axis, r(s) = rb + k s. Solved in double: cones are few in
// the SPD scenes and the quadratic is badly conditioned for rays nearly along a generator.
bool IntersectCone(const Cone& cone, uint8_t flags, const Ray& ray, float& t) {
    const glm::dvec3 a(cone.axis);
    const glm::dvec3 d(ray.dir);
    const glm::dvec3 w = glm::dvec3(ray.origin) - glm::dvec3(cone.base);
    const double h = cone.height;
    const double rb = cone.baseRadius;
    const double k = (double(cone.apexRadius) - rb) / h;
    const double ws = glm::dot(w, a), ds = glm::dot(d, a);
    const glm::dvec3 wp = w - ws * a, dp = d - ds * a;
    const double r0 = rb + k * ws;
    const double A = glm::dot(dp, dp) - k * k * ds * ds;
    const double B = 2.0 * (glm::dot(dp, wp) - k * r0 * ds);
    const double C = glm::dot(wp, wp) - r0 * r0;

    double roots[2];
    int nRoots = 0;
    const double scaleA = glm::dot(dp, dp) + k * k * ds * ds;
    if (std::abs(A) <= 1e-12 * scaleA) {
        // Parallel to a generator line: the quadratic degenerates to B t + C = 0.
        if (B == 0.0) return false;
        roots[nRoots++] = -C / B;
    } else {
        const double disc = B * B - 4.0 * A * C;
        if (disc < 0.0) return false;
        const double q = -0.5 * (B + std::copysign(std::sqrt(disc), B));
        if (q == 0.0) {
            roots[nRoots++] = 0.0;
        } else {
            roots[nRoots++] = q / A;
            roots[nRoots++] = C / q;
        }
        if (nRoots == 2 && roots[0] > roots[1]) std::swap(roots[0], roots[1]);
    }
    for (int i = 0; i < nRoots; ++i) {
        const float tf = float(roots[i]);
        if (!(tf >= ray.t.min && tf <= ray.t.max)) continue;
        const double s = ws + roots[i] * ds;
        if (s < 0.0 || s > h) continue;
        const glm::dvec3 q = wp + roots[i] * dp;
        // Outward normal: the gradient of |q|^2 - r(s)^2.
        const glm::dvec3 n = q - (rb + k * s) * k * a;
        const double dn = glm::dot(d, n);
        if (!SideVisible(flags, dn < 0.0)) continue;
        t = tf;
        return true;
    }
    return false;
}

bool IntersectPrimitive(const Scene& scene, uint32_t primId, const Ray& ray, float& t) {
    const PrimRef& p = scene.prims[primId];
    if (p.flags & kDegenerate) return false;
    // Shadow rays ignore the back faces of opaque primitives, two-sided or not.
    const uint8_t flags = (ray.shadow && (p.flags & kOpaqueTwoSided))
                              ? uint8_t(p.flags & ~kTwoSided)
                              : p.flags;
    switch (p.kind) {
        case PrimKind::kSphere:
            return IntersectSphere(scene.spheres[p.index], flags, ray, t);
        case PrimKind::kTriangle:
            return IntersectTriangle(scene.triangles[p.index], flags, ray, t);
        case PrimKind::kPolygon:
            return IntersectPolygon(scene.polygons[p.index], scene.polygonVertices.data(),
                                    flags, ray, t);
        case PrimKind::kCone:
            return IntersectCone(scene.cones[p.index], flags, ray, t);
    }
    return false;
}

Vec3 GeometricNormal(const Scene& scene, uint32_t primId, const Vec3& point) {
    const PrimRef& p = scene.prims[primId];
    switch (p.kind) {
        case PrimKind::kSphere: {
            const Sphere& s = scene.spheres[p.index];
            return glm::normalize(point - s.center);
        }
        case PrimKind::kTriangle: {
            const Triangle& tr = scene.triangles[p.index];
            return glm::normalize(glm::cross(tr.v1 - tr.v0, tr.v2 - tr.v0));
        }
        case PrimKind::kPolygon:
            return scene.polygons[p.index].normal;
        case PrimKind::kCone: {
            const Cone& c = scene.cones[p.index];
            const Vec3 w = point - c.base;
            const float s = glm::dot(w, c.axis);
            const Vec3 q = w - s * c.axis;
            const float k = (c.apexRadius - c.baseRadius) / c.height;
            const float len = glm::length(q);
            const Vec3 n = (len > 0 ? q / len : Vec3(0)) - k * c.axis;
            return glm::normalize(n);
        }
    }
    return Vec3(0, 0, 1);
}

}  // namespace setmpi
