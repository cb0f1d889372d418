// Small value types shared by every part of the geometry core: rays, intervals, boxes, hits.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include <glm/glm.hpp>

namespace setmpi {

using Vec3 = glm::vec3;
using DVec3 = glm::dvec3;

constexpr float kInf = std::numeric_limits<float>::infinity();

// pbrt's gamma(n): a bound on the relative error of n chained float operations.
constexpr float Gamma(int n) {
    constexpr float eps = std::numeric_limits<float>::epsilon() * 0.5f;
    return (n * eps) / (1 - n * eps);
}

// A closed parameter range [min, max] along a ray.
struct Interval {
    float min = 0.0f;
    float max = kInf;
    bool Contains(float t) const { return t >= min && t <= max; }
};

// A ray with a unit direction; t is the distance along it.
struct Ray {
    Vec3 origin{0.0f};
    Vec3 dir{0.0f, 0.0f, 1.0f};
    Interval t;
    // A shadow ray: the back faces of opaque primitives never stop it, even where
    // --two-sided makes them hits for eye and secondary rays (the SPD procedure).
    bool shadow = false;
};

// An axis-aligned box; default-constructed it is empty (lo > hi).
struct Aabb {
    Vec3 lo{kInf};
    Vec3 hi{-kInf};

    bool Empty() const { return lo.x > hi.x || lo.y > hi.y || lo.z > hi.z; }
    void Extend(const Vec3& p) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    void Extend(const Aabb& b) {
        lo = glm::min(lo, b.lo);
        hi = glm::max(hi, b.hi);
    }
    Vec3 Extent() const { return hi - lo; }
    Vec3 Center() const { return 0.5f * (lo + hi); }
    bool Overlaps(const Aabb& b) const {
        return lo.x <= b.hi.x && hi.x >= b.lo.x && lo.y <= b.hi.y && hi.y >= b.lo.y &&
               lo.z <= b.hi.z && hi.z >= b.lo.z;
    }
    bool Contains(const Vec3& p) const {
        return p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y && p.z >= lo.z &&
               p.z <= hi.z;
    }
    // Grown by a relative margin (of the box's own size and position), so that float rounding
    // in hit points can never put a point on a primitive outside its box.
    Aabb Inflated(float rel) const {
        Aabb b = *this;
        Vec3 m = rel * (glm::abs(lo) + glm::abs(hi) + Extent()) + Vec3(1e-30f);
        b.lo -= m;
        b.hi += m;
        return b;
    }
};

// Slab test of a ray against a box, conservative as in pbrt (far side widened by 2*gamma(3)).
// Returns false when the ray's interval misses the box; otherwise [t0, t1] is the overlap.
inline bool IntersectBox(const Aabb& box, const Vec3& origin, const Vec3& invDir, Interval range,
                         float& t0, float& t1) {
    t0 = range.min;
    t1 = range.max;
    for (int a = 0; a < 3; ++a) {
        if (std::isinf(invDir[a])) {
            // A zero direction component (of either sign): inside the slab or never in it.
            if (origin[a] < box.lo[a] || origin[a] > box.hi[a]) return false;
            continue;
        }
        float tNear = (box.lo[a] - origin[a]) * invDir[a];
        float tFar = (box.hi[a] - origin[a]) * invDir[a];
        if (tNear > tFar) std::swap(tNear, tFar);
        tFar *= 1 + 2 * Gamma(3);
        t0 = tNear > t0 ? tNear : t0;
        t1 = tFar < t1 ? tFar : t1;
        if (t0 > t1) return false;
    }
    return true;
}

// The nearest hit of a ray: distance and primitive id (ids are file order, interface.md).
struct Hit {
    float t = kInf;
    int32_t primId = -1;
    bool Valid() const { return primId >= 0; }
};

// Nearest first; equal t goes to the lower primitive id (interface.md "ties").
inline bool Closer(float t, int32_t id, const Hit& than) {
    return t < than.t || (t == than.t && id < than.primId);
}

}  // namespace setmpi
