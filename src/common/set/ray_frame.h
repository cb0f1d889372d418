// What every SET traversal of a ray computes first: the ray's interval clipped to the
// structure's box, the point tolerance, and whether the ray starts outside the box (then it
// needs no Initial_List). Shared by the single-process tracer (set/tracer.cpp) and the
// distributed walk of a processor unit (dist/remote_walk.h), so both start a ray alike.
#pragma once

#include <algorithm>
#include <cmath>

#include "common/geometry/geometry.h"

namespace setmpi {

// Relative size of the tolerance around a point computed as origin + t * dir: its rounding
// error is a few ulps of |origin| + t, and the tolerance must exceed the error of both the
// crossing point and a primitive's hit point.
constexpr float kPointRel = 1e-6f;

inline float MaxAbs(const Vec3& v) {
    return std::max(std::max(std::abs(v.x), std::abs(v.y)), std::abs(v.z));
}

struct SetRayFrame {
    Vec3 o{0.0f}, d{0.0f}, inv{0.0f};
    float oMag = 0, scale = 1;
    float tStart = 0, tEnd = 0;  // the ray's interval, widened by the tolerance, in the box
    bool startsOutside = false;  // outside the box by more than the tolerance: no Initial_List
    float Tolerance(float t) const { return kPointRel * (oMag + std::abs(t) + scale); }
};

// The frame's ray part (no interval yet): what the walks and the AUs compute from a ray alone.
inline SetRayFrame RayFrame(const Ray& ray, float scale) {
    SetRayFrame f;
    f.o = ray.origin;
    f.d = ray.dir;
    f.inv = 1.0f / ray.dir;
    f.oMag = MaxAbs(ray.origin);
    f.scale = scale;
    return f;
}

// False when the ray misses the box. The box is clipped to the interval widened by the
// tolerance: a hit at the very end of the interval may lie on the box, whose entry then
// rounds to just past the end.
inline bool BeginSetRay(const Ray& ray, const Aabb& box, float scale, SetRayFrame& f) {
    f = RayFrame(ray, scale);
    const Interval widened{ray.t.min - f.Tolerance(ray.t.min), ray.t.max + f.Tolerance(ray.t.max)};
    if (!IntersectBox(box, f.o, f.inv, widened, f.tStart, f.tEnd)) return false;
    // A ray that starts outside the box (by more than the tolerance) needs no Initial_List:
    // before tStart it is outside the box and so outside every extent, so it enters each
    // extent it meets at or after tStart, through a face, and the walks read the faces from a
    // tolerance before tStart.
    const Vec3 p0 = f.o + widened.min * f.d;
    const float tol0 = 2.0f * f.Tolerance(widened.min);
    f.startsOutside = std::isfinite(widened.min) &&
        (p0.x < box.lo.x - tol0 || p0.x > box.hi.x + tol0 || p0.y < box.lo.y - tol0 ||
         p0.y > box.hi.y + tol0 || p0.z < box.lo.z - tol0 || p0.z > box.hi.z + tol0);
    return true;
}

}  // namespace setmpi
