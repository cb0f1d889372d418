// An independent reference for the ray-primitive routines of geometry/primitives.cpp, for the tests.
// It is written differently on purpose, so that the two cannot share a mistake: spheres by the
// textbook quadratic in long double, triangles by a plane hit and signed edge distances in
// double, polygons by a plane hit and the winding number (a sum of angles) in an in-plane basis,
// cones by the quadratic in a frame where the axis is z. The inputs are the float primitives and
// rays themselves (widened exactly), so the reference answers the question the float routines
// are asked, only without their rounding.
//
// Rather than one answer, a reference lists every crossing of the ray's line with the whole
// surface (plane, sphere, infinite cone) together with how far each one is from deciding
// differently: its distance to the edge of the patch, its angle to the surface, and for quadrics
// how near the line is to tangency. Classify() turns that into hit / miss / too close to call for
// given tolerances, so a test asserts only where the answer does not hinge on rounding.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <glm/glm.hpp>

#include "common/geometry/geometry.h"
#include "common/geometry/scene.h"

namespace setmpi::ref {

constexpr double kDInf = std::numeric_limits<double>::infinity();
constexpr double kDNaN = std::numeric_limits<double>::quiet_NaN();

// Rounds to float behind a call the optimiser cannot look through, for test code that makes
// float inputs from double and widens them again. g++ 12.2's SLP vectorizer folds
// double(float(x)) back to x when both conversions sit in one function (seen at -O2 and -O3: cvtpd2ps
// makes the floats, and the unrounded doubles are reused for the widening), which would give
// the reference other coordinates than those the routine under test is given.
// clang has no noipa; a function it neither inlines nor optimises is as opaque.
#if defined(__clang__)
#define SET_NO_IPA __attribute__((noinline, optnone))
#else
#define SET_NO_IPA [[gnu::noipa]]
#endif
SET_NO_IPA inline Vec3 ToFloat(const DVec3& p) { return Vec3(p); }
SET_NO_IPA inline float ToFloat(double x) { return float(x); }

// The float ray widened to double; t is the parameter along dir (|dir| may differ from 1 by
// rounding, which the reference honours rather than assumes away).
struct DRay {
    DVec3 o{0.0};
    DVec3 d{0.0, 0.0, 1.0};
    double tMin = 0.0;
    double tMax = kDInf;
};

inline DRay ToDouble(const Ray& r) {
    return DRay{DVec3(r.origin), DVec3(r.dir), double(r.t.min), double(r.t.max)};
}

// One crossing of the ray's line with the primitive's whole surface.
struct Crossing {
    double t = kDNaN;
    bool front = false;     // the ray meets the side the outward (front) normal points to
    double inside = kDInf;  // signed distance to the edge of the patch: > 0 on the primitive
    double cosine = 1.0;    // |cos| of the angle between the ray and the surface normal
};

struct Crossings {
    int n = 0;
    Crossing c[2];  // in increasing t
    // Quadrics: the line's signed closeness to tangency, relative (0 = tangent, < 0 = the line
    // misses). Planes: +inf, or 0 for a line lying in the plane.
    double tangency = kDInf;

    void Add(const Crossing& x) {
        c[n++] = x;
        if (n == 2 && c[0].t > c[1].t) std::swap(c[0], c[1]);
    }
};

// Below these the reference does not claim to know what rounding will decide.
struct Tolerance {
    double length = 0.0;    // distances to an edge or to the ends of the t interval
    double cosine = 0.0;    // grazing crossings (the side seen is then uncertain too)
    double tangency = 0.0;  // near-tangent lines of quadrics
};

enum class Verdict { kHit, kMiss, kUnsure };

struct Expected {
    Verdict verdict = Verdict::kMiss;
    double t = kDInf;
};

// ---------------------------------------------------------------------------------------------
// Spheres: t^2 (d.d) + 2 t (f.d) + (f.f - r^2) = 0 with f = o - c, in long double. The
// float inputs are exact in long double, their products nearly so, and the 64-bit mantissa
// absorbs the textbook formula's cancellation for every configuration the tests use.
inline Crossings SphereCrossings(const DVec3& center, double radius, const DRay& ray) {
    using LD = long double;
    const LD fx = LD(ray.o.x) - LD(center.x), fy = LD(ray.o.y) - LD(center.y),
             fz = LD(ray.o.z) - LD(center.z);
    const LD dx = ray.d.x, dy = ray.d.y, dz = ray.d.z;
    const LD r = radius;
    const LD a = dx * dx + dy * dy + dz * dz;
    const LD b = 2 * (fx * dx + fy * dy + fz * dz);
    const LD c = fx * fx + fy * fy + fz * fz - r * r;
    const LD disc = b * b - 4 * a * c;
    Crossings x;
    // disc / (4 a r^2) = (r^2 - dist(centre, line)^2) / r^2: cos^2 of the crossing angle.
    x.tangency = double(disc / (4 * a * r * r));
    if (disc < 0) return x;
    const LD s = std::sqrt(disc);
    const LD cosine = s / (2 * std::sqrt(a) * r);  // |d.n| / |d| at both roots
    x.Add(Crossing{double((-b - s) / (2 * a)), true, kDInf, double(cosine)});
    x.Add(Crossing{double((-b + s) / (2 * a)), false, kDInf, double(cosine)});
    return x;
}

// ---------------------------------------------------------------------------------------------
// Planar patches: the crossing of the line with the plane through `point` with normal `n`.
inline bool PlaneCrossing(const DVec3& n, const DVec3& point, const DRay& ray, Crossings& x,
                          Crossing& c, DVec3& p) {
    const double dn = glm::dot(ray.d, n);
    if (dn == 0.0) {
        // Parallel: in the plane (every point crossing, edge-on) or beside it (none).
        x.tangency = glm::dot(point - ray.o, n) == 0.0 ? 0.0 : kDInf;
        return false;
    }
    c.t = glm::dot(point - ray.o, n) / dn;
    c.front = dn < 0.0;
    c.cosine = std::abs(dn) / (glm::length(ray.d) * glm::length(n));
    p = ray.o + c.t * ray.d;
    return true;
}

// Triangles: plane hit, then the signed distances from the hit point to the three edge lines
// (positive on the inner side for a CCW triangle seen from its front).
inline Crossings TriangleCrossings(const DVec3& v0, const DVec3& v1, const DVec3& v2,
                                   const DRay& ray) {
    Crossings x;
    const DVec3 n = glm::cross(v1 - v0, v2 - v0);
    const double len = glm::length(n);
    if (!(len > 0.0)) return x;  // no area: nothing to hit
    const DVec3 un = n / len;
    Crossing c;
    DVec3 p;
    if (!PlaneCrossing(un, (v0 + v1 + v2) / 3.0, ray, x, c, p)) return x;
    const DVec3 v[3] = {v0, v1, v2};
    double inside = kDInf;
    for (int i = 0; i < 3; ++i) {
        const DVec3 a = v[i], b = v[(i + 1) % 3];
        const DVec3 e = b - a;
        inside = std::min(inside, glm::dot(un, glm::cross(e, p - a)) / glm::length(e));
    }
    c.inside = inside;
    x.Add(c);
    return x;
}

// Point-to-segment distance in 2-D.
inline double SegmentDistance(const glm::dvec2& p, const glm::dvec2& a, const glm::dvec2& b) {
    const glm::dvec2 e = b - a;
    const double ee = glm::dot(e, e);
    const double u = ee > 0.0 ? std::clamp(glm::dot(p - a, e) / ee, 0.0, 1.0) : 0.0;
    return glm::length(p - (a + u * e));
}

// The polygon's unit normal by the fan of cross products about its centroid (equal to
// Newell's for a planar polygon, computed another way), oriented by the winding.
inline DVec3 FanNormal(const std::vector<DVec3>& v) {
    DVec3 centroid(0.0);
    for (const DVec3& p : v) centroid += p;
    centroid /= double(v.size());
    DVec3 n(0.0);
    for (size_t i = 0; i < v.size(); ++i) {
        n += glm::cross(v[i] - centroid, v[(i + 1) % v.size()] - centroid);
    }
    const double len = glm::length(n);
    return len > 0.0 ? n / len : DVec3(0.0);
}

// Polygons (simple, convex or not): plane hit, then the winding number of the polygon about
// the hit point as a sum of signed angles in an orthonormal in-plane basis.
inline Crossings PolygonCrossings(const std::vector<DVec3>& v, const DRay& ray) {
    Crossings x;
    if (v.size() < 3) return x;
    const DVec3 n = FanNormal(v);
    if (n == DVec3(0.0)) return x;
    DVec3 centroid(0.0);
    for (const DVec3& p : v) centroid += p;
    centroid /= double(v.size());
    Crossing c;
    DVec3 p;
    if (!PlaneCrossing(n, centroid, ray, x, c, p)) return x;
    // An in-plane basis (u, w) with u x w = n.
    const DVec3 helper = std::abs(n.x) < 0.6 ? DVec3(1, 0, 0) : DVec3(0, 1, 0);
    const DVec3 u = glm::normalize(glm::cross(helper, n));
    const DVec3 w = glm::cross(n, u);
    auto To2 = [&](const DVec3& q) { return glm::dvec2(glm::dot(q - p, u), glm::dot(q - p, w)); };
    double angle = 0.0, dist = kDInf;
    const glm::dvec2 origin2(0.0);
    for (size_t i = 0; i < v.size(); ++i) {
        const glm::dvec2 a = To2(v[i]), b = To2(v[(i + 1) % v.size()]);
        angle += std::atan2(a.x * b.y - a.y * b.x, a.x * b.x + a.y * b.y);
        dist = std::min(dist, SegmentDistance(origin2, a, b));
    }
    const long winding = std::lround(angle / (2.0 * M_PI));
    c.inside = winding != 0 ? dist : -dist;
    x.Add(c);
    return x;
}

// ---------------------------------------------------------------------------------------------
// Cones: in an orthonormal frame (e1, e2, axis) at the base the surface is
// x^2 + y^2 = (rb + k z)^2, k = (ra - rb) / h, and the patch is 0 <= z <= h.
inline Crossings ConeCrossings(const DVec3& base, const DVec3& axisIn, double height,
                               double baseRadius, double apexRadius, const DRay& ray) {
    using LD = long double;
    Crossings x;
    if (!(height > 0.0)) return x;
    const DVec3 az = glm::normalize(axisIn);
    // Duff et al.'s branchless orthonormal basis.
    const double sign = std::copysign(1.0, az.z);
    const double a = -1.0 / (sign + az.z), b = az.x * az.y * a;
    const DVec3 e1(1.0 + sign * az.x * az.x * a, sign * b, -sign * az.x);
    const DVec3 e2(b, sign + az.y * az.y * a, -az.y);
    const DVec3 rel = ray.o - base;
    const LD ox = glm::dot(rel, e1), oy = glm::dot(rel, e2), oz = glm::dot(rel, az);
    const LD dx = glm::dot(ray.d, e1), dy = glm::dot(ray.d, e2), dz = glm::dot(ray.d, az);
    const LD rb = baseRadius, k = (LD(apexRadius) - rb) / LD(height);
    const LD r0 = rb + k * oz, rd = k * dz;  // radius along the ray: r0 + t rd
    const LD qa = dx * dx + dy * dy - rd * rd;
    const LD qb = 2 * (ox * dx + oy * dy - r0 * rd);
    const LD qc = ox * ox + oy * oy - r0 * r0;
    LD roots[2];
    int nRoots = 0;
    if (qa == 0) {
        if (qb == 0) return x;
        roots[nRoots++] = -qc / qb;
    } else {
        const LD disc = qb * qb - 4 * qa * qc;
        // As for spheres, (R^2 - dist^2) / R^2 in effect: for a cylinder disc / (4 qa) is
        // R^2 minus the squared distance of the projected line from the axis.
        const LD radius = std::max(std::abs(baseRadius), std::abs(apexRadius));
        x.tangency = double(disc / (4 * std::abs(qa) * radius * radius));
        if (disc < 0) return x;
        const LD s = std::sqrt(disc);
        const LD q = qb >= 0 ? -(qb + s) / 2 : (s - qb) / 2;
        if (q == 0) {
            roots[nRoots++] = 0;
        } else {
            roots[nRoots++] = q / qa;
            roots[nRoots++] = qc / q;
        }
    }
    const LD dlen = std::sqrt(dx * dx + dy * dy + dz * dz);
    for (int i = 0; i < nRoots; ++i) {
        const LD t = roots[i];
        const LD px = ox + t * dx, py = oy + t * dy, pz = oz + t * dz;
        // Outward normal: the gradient of x^2 + y^2 - r(z)^2, halved.
        const LD nx = px, ny = py, nz = -(rb + k * pz) * k;
        const LD dn = dx * nx + dy * ny + dz * nz;
        const LD nlen = std::sqrt(nx * nx + ny * ny + nz * nz);
        Crossing c;
        c.t = double(t);
        c.front = dn < 0;
        c.cosine = nlen > 0 ? double(std::abs(dn) / (dlen * nlen)) : 0.0;
        // Distance along the axis to the nearer rim; the mirror nappe (r < 0) is never on it.
        c.inside = double(std::min(pz, LD(height) - pz));
        if (rb + k * pz < 0) c.inside = -kDInf;
        x.Add(c);
    }
    return x;
}

// ---------------------------------------------------------------------------------------------
// Which crossing the specification says the routine reports (interface.md, "Hits, sides and
// ties"): the first one on the patch, inside the ray's interval, whose side is visible.
// Opaque surfaces show their front (outside) only; kInsideVisible flips that; kTwoSided shows
// both. The first crossing that is not clearly excluded decides: a hit if every condition is
// clear, unsure if any is too close to call.
inline Expected Classify(const Crossings& x, uint8_t flags, const DRay& ray, const Tolerance& tol) {
    if (std::abs(x.tangency) < tol.tangency) return {Verdict::kUnsure, kDNaN};
    enum Tri { kNo, kYes, kMaybe };
    auto Decide = [](double margin, double tolerance) {
        return margin > tolerance ? kYes : (margin < -tolerance ? kNo : kMaybe);
    };
    for (int i = 0; i < x.n; ++i) {
        const Crossing& c = x.c[i];
        // Rounding moves a crossing along the ray by about (error of the surface) / cosine, so
        // below the grazing threshold the length tolerance grows like 1 / cosine; a grazing
        // crossing's side is undecided whatever the flags.
        const double lenTol = tol.length * std::max(1.0, tol.cosine / c.cosine);
        const Tri onPatch = c.inside == kDInf ? kYes : Decide(c.inside, lenTol);
        const Tri afterMin = Decide(c.t - ray.tMin, lenTol);
        const Tri beforeMax = ray.tMax == kDInf ? kYes : Decide(ray.tMax - c.t, lenTol);
        const bool shows = (flags & kTwoSided) ||
                           ((flags & kInsideVisible) ? !c.front : c.front);
        const Tri visible = c.cosine < tol.cosine ? kMaybe : (shows ? kYes : kNo);
        const Tri all[4] = {onPatch, afterMin, beforeMax, visible};
        bool no = false, maybe = false;
        for (Tri v : all) {
            no |= v == kNo;
            maybe |= v == kMaybe;
        }
        if (no) continue;
        if (maybe) return {Verdict::kUnsure, c.t};
        return {Verdict::kHit, c.t};
    }
    return {Verdict::kMiss, kDInf};
}

}  // namespace setmpi::ref
