// Tests of the ray-primitive routines (src/common/geometry/primitives.cpp) against the independent
// double-precision reference in double_reference.h, plus the properties the reference cannot
// state by itself: sidedness, intervals, edge-on and grazing rays, watertightness of shared
// edges and vertices, and invariance of the answers under translation and scaling of a scene.
//
// Tolerances are relative to a distance scale L of each query (primitive size + distance of
// the ray origin + the coordinates' magnitude, since a float subtraction errs by eps times the
// larger operand): the reference asserts nothing within kRelTol * L of a decision boundary, and
// a hit's t must agree to kRelTol * L. kRelTol = 1e-4 is ~1700 float epsilons: loose enough for
// any correct float routine, tight enough that a wrong formula or a fixed epsilon shows.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "support/double_reference.h"
#include "common/geometry/geometry.h"
#include "common/geometry/primitives.h"
#include "support/random_scenes.h"
#include "common/geometry/scene.h"
#include "common/geometry/scene_desc.h"

namespace setmpi {
namespace {

using ref::ToFloat;
using ref::Verdict;

constexpr double kRelTol = 1e-4;       // of the distance scale L
constexpr double kGrazingCos = 1e-2;   // |cos| below which a crossing is grazing
constexpr double kFloatEps = std::numeric_limits<float>::epsilon();
constexpr int kRaysPerFrame = 20000;

using testutil::Basis;
using testutil::Rng;

std::string Hex(float x) {
    char b[48];
    std::snprintf(b, sizeof b, "%a", double(x));
    return b;
}
std::string Hex(const Vec3& v) { return "(" + Hex(v.x) + ", " + Hex(v.y) + ", " + Hex(v.z) + ")"; }
std::string Describe(const Ray& r) {
    return "ray origin " + Hex(r.origin) + " dir " + Hex(r.dir) + " t [" + Hex(r.t.min) + ", " +
           Hex(r.t.max) + "]";
}
std::string Describe(const Sphere& s) {
    return "sphere centre " + Hex(s.center) + " radius " + Hex(s.radius);
}
std::string Describe(const Triangle& t) {
    return "triangle " + Hex(t.v0) + " " + Hex(t.v1) + " " + Hex(t.v2);
}
std::string Describe(const Cone& c) {
    return "cone base " + Hex(c.base) + " axis " + Hex(c.axis) + " height " + Hex(c.height) +
           " radii " + Hex(c.baseRadius) + " " + Hex(c.apexRadius);
}
std::string Describe(const std::vector<Vec3>& v) {
    std::string s = "polygon";
    for (const Vec3& p : v) {
        s += ' ';  // not " " + Hex(p): g++ 12 warns falsely (-Wrestrict) on it
        s += Hex(p);
    }
    return s;
}

Ray MakeRay(const Vec3& o, const Vec3& d, float tMin = 0.0f, float tMax = kInf) {
    Ray r;
    r.origin = o;
    r.dir = d;
    r.t = Interval{tMin, tMax};
    return r;
}

ref::Tolerance Tol(double scale, double size) {
    return ref::Tolerance{kRelTol * scale, kGrazingCos, kRelTol * scale / size};
}

// Counts of one randomised comparison and its first failures.
struct Tally {
    explicit Tally(std::string n) : name(std::move(n)) {}
    std::string name;
    long rays = 0, refHits = 0, refMisses = 0, unsure = 0, failures = 0;
    double maxTErr = 0.0;  // max |t - t_ref| / L over asserted hits
    std::vector<std::string> examples;

    void Fail(const std::string& what) {
        ++failures;
        if (examples.size() < 6) examples.push_back(what);
    }
    void Print() const {
        std::printf("[ %-26s] %ld rays: %ld clear hits, %ld clear misses, %ld too close to call "
                    "(%.3f%%); max |t - t_ref| = %.2g L; %ld failures\n",
                    name.c_str(), rays, refHits, refMisses, unsure, 100.0 * unsure / rays,
                    maxTErr, failures);
        for (const std::string& e : examples) std::printf("    %s\n", e.c_str());
    }
};

// One float answer against the reference's verdict; `what()` describes the primitive.
template <class What>
void Judge(Tally& tally, const ref::Expected& e, bool hit, float t, const Ray& ray, double scale,
           What&& what) {
    ++tally.rays;
    char buf[160];
    if (hit && !(std::isfinite(t) && ray.t.Contains(t))) {
        std::snprintf(buf, sizeof buf, "t = %a is not finite or outside the interval; ", t);
        tally.Fail(buf + what() + " " + Describe(ray));
        return;
    }
    switch (e.verdict) {
        case Verdict::kHit: {
            ++tally.refHits;
            if (!hit) {
                std::snprintf(buf, sizeof buf, "missed; reference hits at t = %.9g; ", e.t);
                tally.Fail(buf + what() + " " + Describe(ray));
                break;
            }
            const double err = std::abs(double(t) - e.t) / scale;
            tally.maxTErr = std::max(tally.maxTErr, err);
            if (err > kRelTol) {
                std::snprintf(buf, sizeof buf, "t = %.9g, reference %.9g (%.2g L); ", t, e.t, err);
                tally.Fail(buf + what() + " " + Describe(ray));
            }
            break;
        }
        case Verdict::kMiss:
            ++tally.refMisses;
            if (hit) {
                std::snprintf(buf, sizeof buf, "hit at t = %.9g; reference misses; ", t);
                tally.Fail(buf + what() + " " + Describe(ray));
            }
            break;
        case Verdict::kUnsure:
            ++tally.unsure;
            break;
    }
}

// Where the random primitives are put: p -> scale * (offset + p), rounded to float.
struct Frame {
    const char* name;
    double scale;
    DVec3 offset;
};
const Frame kFrames[] = {
    {"unit", 1.0, DVec3(0.0)},
    {"scale 1e-3", 1e-3, DVec3(0.0)},
    {"scale 1e3", 1e3, DVec3(0.0)},
    {"offset 50", 1.0, DVec3(50.0, -30.0, 20.0)},
    {"scale 1e3 offset 5e4", 1e3, DVec3(-30.0, 40.0, 20.0)},
};
Vec3 Place(const Frame& f, const DVec3& p) { return ToFloat(f.scale * (f.offset + p)); }

// A random interval: mostly [0, inf), sometimes a window around where hits may be.
void RandomInterval(Rng& rng, Ray& ray, double reach) {
    if (rng.Chance(0.75)) return;
    const double a = rng.Uniform(0.0, 1.5) * reach, b = a + rng.Uniform(0.0, 1.5) * reach;
    ray.t = Interval{ToFloat(a), rng.Chance(0.2) ? kInf : ToFloat(b)};
}

// Cameras and test scenes produce rays with zero direction components (axis-aligned views):
// sometimes zero one or two components, keeping the largest.
DVec3 SometimesAxisAligned(Rng& rng, DVec3 d) {
    if (!rng.Chance(0.15)) return d;
    const DVec3 a = glm::abs(d);
    const int big = a.x >= a.y && a.x >= a.z ? 0 : (a.y >= a.z ? 1 : 2);
    if (rng.Chance(0.3)) {
        DVec3 e(0.0);
        e[big] = d[big];
        return e;
    }
    d[(big + rng.Int(1, 2)) % 3] = 0.0;
    return d;
}

const char* FlagName(uint8_t flags) {
    switch (flags) {
        case 0: return "opaque";
        case kTwoSided: return "two-sided";
        case kInsideVisible: return "inside-visible";
        default: return "flags?";
    }
}

// A Polygon record for float vertices (stored from index 0), filled as BuildScene does: unit
// normal oriented by the winding, the dominant axis dropped. The normal comes from the
// reference's own fan normal.
Polygon MakePolygon(const std::vector<Vec3>& v) {
    const std::vector<DVec3> dv(v.begin(), v.end());
    const DVec3 n = ref::FanNormal(dv);
    Polygon p;
    p.normal = ToFloat(n);
    const DVec3 an = glm::abs(n);
    p.dropAxis = (an.x >= an.y && an.x >= an.z) ? 0 : (an.y >= an.z ? 1 : 2);
    p.firstVertex = 0;
    p.nVertices = uint32_t(v.size());
    p.planeD = glm::dot(p.normal, v[0]);
    return p;
}

bool HitPolygon(const std::vector<Vec3>& v, uint8_t flags, const Ray& ray, float& t) {
    const Polygon p = MakePolygon(v);
    return IntersectPolygon(p, v.data(), flags, ray, t);
}

ref::Expected RefPolygon(const std::vector<Vec3>& v, uint8_t flags, const Ray& ray,
                         double scale, double size) {
    const std::vector<DVec3> dv(v.begin(), v.end());
    const ref::DRay dr = ref::ToDouble(ray);
    return ref::Classify(ref::PolygonCrossings(dv, dr), flags, dr, Tol(scale, size));
}

// ---------------------------------------------------------------------------------------------
// 1. Random primitives and rays against the reference.

TEST(SphereRandom, MatchesDoubleReference) {
    Rng rng(101);
    const uint8_t kFlags[] = {0, kTwoSided, kInsideVisible};
    for (const Frame& fr : kFrames) {
        Tally tally{std::string("sphere, ") + fr.name};
        for (int i = 0; i < kRaysPerFrame; ++i) {
            const DVec3 c = rng.InBall();
            const double r = rng.LogUniform(0.05, 1.0);
            const Sphere s{Place(fr, c), ToFloat(fr.scale * r)};
            DVec3 o = rng.Chance(0.25) ? c + 0.98 * r * rng.InBall()
                                       : c + r * rng.LogUniform(1.02, 50.0) * rng.UnitVector();
            const DVec3 d = rng.Chance(0.5) ? c + 1.3 * r * rng.InBall() - o : rng.UnitVector();
            Ray ray = MakeRay(Place(fr, o), ToFloat(glm::normalize(SometimesAxisAligned(rng, d))));
            RandomInterval(rng, ray, fr.scale * (glm::length(o - c) + r));
            const uint8_t flags = kFlags[rng.Int(0, 2)];
            float t = std::nanf("");
            const bool hit = IntersectSphere(s, flags, ray, t);

            const ref::DRay dr = ref::ToDouble(ray);
            const DVec3 cf(s.center);
            const double rf = s.radius;
            const double scale = rf + glm::length(dr.o - cf) + glm::length(cf);
            const ref::Expected e =
                ref::Classify(ref::SphereCrossings(cf, rf, dr), flags, dr, Tol(scale, rf));
            Judge(tally, e, hit, t, ray, scale,
                  [&] { return std::string(FlagName(flags)) + " " + Describe(s); });
        }
        tally.Print();
        EXPECT_EQ(tally.failures, 0) << tally.name;
        EXPECT_GT(tally.refHits, kRaysPerFrame / 10);
        EXPECT_GT(tally.refMisses, kRaysPerFrame / 10);
    }
}

TEST(TriangleRandom, MatchesDoubleReference) {
    Rng rng(202);
    for (const Frame& fr : kFrames) {
        Tally tally{std::string("triangle, ") + fr.name};
        for (int i = 0; i < kRaysPerFrame; ++i) {
            const DVec3 c = rng.InBall();
            const double size = rng.LogUniform(0.05, 1.0);
            DVec3 v[3];
            for (DVec3& p : v) p = c + size * rng.Uniform(0.2, 1.0) * rng.UnitVector();
            const Triangle tri{Place(fr, v[0]), Place(fr, v[1]), Place(fr, v[2])};
            const DVec3 o = c + size * rng.LogUniform(0.02, 50.0) * rng.UnitVector();
            DVec3 d;
            if (rng.Chance(0.8)) {
                const double a = rng.Uniform(-0.15, 1.15), b = rng.Uniform(-0.15, 1.15 - a);
                d = v[0] + a * (v[1] - v[0]) + b * (v[2] - v[0]) - o;
            } else {
                d = rng.UnitVector();
            }
            Ray ray = MakeRay(Place(fr, o), ToFloat(glm::normalize(SometimesAxisAligned(rng, d))));
            RandomInterval(rng, ray, fr.scale * (glm::length(o - c) + size));
            const uint8_t flags = rng.Chance(0.5) ? 0 : kTwoSided;
            float t = std::nanf("");
            const bool hit = IntersectTriangle(tri, flags, ray, t);

            const ref::DRay dr = ref::ToDouble(ray);
            const DVec3 a(tri.v0), b(tri.v1), cc(tri.v2);
            const DVec3 centre = (a + b + cc) / 3.0;
            const double fsize = std::max({glm::length(b - a), glm::length(cc - b),
                                           glm::length(a - cc)});
            const double scale = fsize + glm::length(dr.o - centre) + glm::length(centre);
            const ref::Expected e = ref::Classify(ref::TriangleCrossings(a, b, cc, dr), flags,
                                                  dr, Tol(scale, fsize));
            Judge(tally, e, hit, t, ray, scale,
                  [&] { return std::string(FlagName(flags)) + " " + Describe(tri); });
        }
        tally.Print();
        EXPECT_EQ(tally.failures, 0) << tally.name;
        EXPECT_GT(tally.refHits, kRaysPerFrame / 10);
        EXPECT_GT(tally.refMisses, kRaysPerFrame / 10);
    }
}

// A random star-shaped (so simple, often concave) polygon of n vertices, CCW about +z in 2-D.
std::vector<glm::dvec2> RandomStarPolygon(Rng& rng, int n) {
    std::vector<glm::dvec2> p;
    for (int i = 0; i < n; ++i) {
        const double a = 2.0 * M_PI * (i + rng.Uniform(0.1, 0.9)) / n;
        const double r = rng.Uniform(0.25, 1.0);
        p.emplace_back(r * std::cos(a), r * std::sin(a));
    }
    return p;
}

TEST(PolygonRandom, MatchesDoubleReference) {
    Rng rng(303);
    for (const Frame& fr : kFrames) {
        Tally tally{std::string("polygon, ") + fr.name};
        for (int i = 0; i < kRaysPerFrame; ++i) {
            const DVec3 c = rng.InBall();
            const double size = rng.LogUniform(0.05, 1.0);
            const DVec3 n = rng.UnitVector();
            DVec3 u, w;
            Basis(n, u, w);
            std::vector<Vec3> v;
            for (const glm::dvec2& q : RandomStarPolygon(rng, rng.Int(3, 12))) {
                v.push_back(Place(fr, c + size * (q.x * u + q.y * w)));
            }
            const DVec3 o = c + size * rng.LogUniform(0.02, 50.0) * rng.UnitVector();
            const DVec3 d = rng.Chance(0.8) ? c + size * (rng.Uniform(-0.8, 0.8) * u +
                                                          rng.Uniform(-0.8, 0.8) * w) - o
                                            : rng.UnitVector();
            Ray ray = MakeRay(Place(fr, o), ToFloat(glm::normalize(SometimesAxisAligned(rng, d))));
            RandomInterval(rng, ray, fr.scale * (glm::length(o - c) + size));
            const uint8_t flags = rng.Chance(0.5) ? 0 : kTwoSided;
            float t = std::nanf("");
            const bool hit = HitPolygon(v, flags, ray, t);

            DVec3 centre(0.0);
            double fsize = 0.0;
            for (const Vec3& p : v) centre += DVec3(p);
            centre /= double(v.size());
            for (const Vec3& p : v) fsize = std::max(fsize, glm::length(DVec3(p) - centre));
            const double scale = fsize + glm::length(DVec3(ray.origin) - centre) +
                                 glm::length(centre);
            Judge(tally, RefPolygon(v, flags, ray, scale, fsize), hit, t, ray, scale,
                  [&] { return std::string(FlagName(flags)) + " " + Describe(v); });
        }
        tally.Print();
        EXPECT_EQ(tally.failures, 0) << tally.name;
        EXPECT_GT(tally.refHits, kRaysPerFrame / 10);
        EXPECT_GT(tally.refMisses, kRaysPerFrame / 10);
    }
}

ref::Expected RefCone(const Cone& cone, uint8_t flags, const Ray& ray, double scale,
                      double size) {
    const ref::DRay dr = ref::ToDouble(ray);
    return ref::Classify(ref::ConeCrossings(DVec3(cone.base), DVec3(cone.axis), cone.height,
                                            cone.baseRadius, cone.apexRadius, dr),
                         flags, dr, Tol(scale, size));
}

double ConeSize(const Cone& c) {
    return std::max({double(c.height), double(c.baseRadius), double(c.apexRadius)});
}
DVec3 ConeCentre(const Cone& c) { return DVec3(c.base) + 0.5 * double(c.height) * DVec3(c.axis); }

TEST(ConeRandom, MatchesDoubleReference) {
    Rng rng(404);
    const uint8_t kFlags[] = {0, kTwoSided, kInsideVisible};
    for (const Frame& fr : kFrames) {
        Tally tally{std::string("cone, ") + fr.name};
        for (int i = 0; i < kRaysPerFrame; ++i) {
            const DVec3 base = rng.InBall();
            const DVec3 axis = rng.UnitVector();
            const double size = rng.LogUniform(0.05, 1.0);
            const double h = size * rng.Uniform(0.2, 2.0);
            double rb = size * rng.Uniform(0.05, 1.0), ra = size * rng.Uniform(0.0, 1.0);
            const int kind = rng.Int(0, 2);
            if (kind == 0) ra = rb;                  // cylinder
            if (kind == 1) (rng.Chance(0.5) ? ra : rb) = 0.0;  // a true cone, apex either end
            Cone cone;
            cone.base = Place(fr, base);
            cone.axis = ToFloat(axis);
            cone.height = ToFloat(fr.scale * h);
            cone.baseRadius = ToFloat(fr.scale * rb);
            cone.apexRadius = ToFloat(fr.scale * ra);
            DVec3 e1, e2;
            Basis(axis, e1, e2);
            DVec3 o;
            if (rng.Chance(0.25)) {  // inside the solid
                const double z = rng.Uniform(0.02, 0.98) * h;
                const double rad = rng.Uniform(0.0, 0.95) * (rb + (ra - rb) * z / h);
                const double phi = rng.Uniform(0.0, 2.0 * M_PI);
                o = base + z * axis + rad * (std::cos(phi) * e1 + std::sin(phi) * e2);
            } else {
                o = base + 0.5 * h * axis +
                    std::max(h, rb) * rng.LogUniform(0.5, 50.0) * rng.UnitVector();
            }
            DVec3 d;
            if (rng.Chance(0.5)) {
                const double rr = 1.2 * std::max(rb, ra);
                d = base + rng.Uniform(-0.1, 1.1) * h * axis + rr * rng.Uniform(-1, 1) * e1 +
                    rr * rng.Uniform(-1, 1) * e2 - o;
            } else {
                d = rng.UnitVector();
            }
            Ray ray = MakeRay(Place(fr, o), ToFloat(glm::normalize(SometimesAxisAligned(rng, d))));
            RandomInterval(rng, ray, fr.scale * (glm::length(o - base) + h + rb));
            const uint8_t flags = kFlags[rng.Int(0, 2)];
            float t = std::nanf("");
            const bool hit = IntersectCone(cone, flags, ray, t);

            const DVec3 centre = ConeCentre(cone);
            const double fsize = ConeSize(cone);
            const double scale =
                fsize + glm::length(DVec3(ray.origin) - centre) + glm::length(centre);
            Judge(tally, RefCone(cone, flags, ray, scale, fsize), hit, t, ray, scale,
                  [&] { return std::string(FlagName(flags)) + " " + Describe(cone); });
        }
        tally.Print();
        EXPECT_EQ(tally.failures, 0) << tally.name;
        EXPECT_GT(tally.refHits, kRaysPerFrame / 10);
        EXPECT_GT(tally.refMisses, kRaysPerFrame / 10);
    }
}

// ---------------------------------------------------------------------------------------------
// 2-4. Sidedness, intervals, grazing and edge-on rays, vertices, concave polygons.

struct Answer {
    bool hit;
    float t;
};
Answer Sph(const Sphere& s, uint8_t flags, const Ray& r) {
    float t = -1.0f;
    const bool hit = IntersectSphere(s, flags, r, t);
    return {hit, t};
}

TEST(SphereSides, OutsideInsideAndNegativeRadius) {
    const Sphere s{Vec3(0, 0, 10), 2.0f};  // from the origin along +z: roots 8 and 12
    const Ray fromOutside = MakeRay(Vec3(0), Vec3(0, 0, 1));
    EXPECT_TRUE(Sph(s, 0, fromOutside).hit);
    EXPECT_EQ(Sph(s, 0, fromOutside).t, 8.0f);
    EXPECT_EQ(Sph(s, kTwoSided, fromOutside).t, 8.0f);
    // Only the inside visible: the near root is the outside, the far one is seen from inside.
    EXPECT_TRUE(Sph(s, kInsideVisible, fromOutside).hit);
    EXPECT_EQ(Sph(s, kInsideVisible, fromOutside).t, 12.0f);

    for (const Vec3& dir : {Vec3(0, 0, 1), Vec3(0, 0, -1), Vec3(0.6f, 0.8f, 0)}) {
        const Ray fromInside = MakeRay(Vec3(0, 0, 9), dir);
        SCOPED_TRACE(Describe(fromInside));
        EXPECT_FALSE(Sph(s, 0, fromInside).hit) << "an opaque sphere is seen from inside";
        const Answer two = Sph(s, kTwoSided, fromInside);
        const Answer in = Sph(s, kInsideVisible, fromInside);
        EXPECT_TRUE(two.hit);
        EXPECT_TRUE(in.hit);
        const double expect = -glm::dot(Vec3(0, 0, -1), dir) +
                              std::sqrt(4.0 - 1.0 + std::pow(glm::dot(Vec3(0, 0, -1), dir), 2));
        EXPECT_NEAR(two.t, expect, 1e-6 * 10);
        EXPECT_EQ(two.t, in.t);
    }
    // A sphere behind the ray.
    const Ray away = MakeRay(Vec3(0, 0, 20), Vec3(0, 0, 1));
    for (uint8_t f : {uint8_t(0), uint8_t(kTwoSided), uint8_t(kInsideVisible)}) {
        EXPECT_FALSE(Sph(s, f, away).hit) << FlagName(f);
    }
}

TEST(SphereIntervals, RootsOutsideTheIntervalAreNotReported) {
    const Sphere s{Vec3(0, 0, 10), 2.0f};
    const Vec3 o(0), d(0, 0, 1);
    const uint8_t all[] = {0, kTwoSided, kInsideVisible};
    for (uint8_t f : all) {
        EXPECT_FALSE(Sph(s, f, MakeRay(o, d, 0.0f, 7.9f)).hit) << FlagName(f);
        EXPECT_FALSE(Sph(s, f, MakeRay(o, d, 12.5f, kInf)).hit) << FlagName(f);
    }
    // Near root before tmin: the far root counts only where its (inner) side is visible.
    EXPECT_FALSE(Sph(s, 0, MakeRay(o, d, 8.5f, kInf)).hit);
    EXPECT_EQ(Sph(s, kTwoSided, MakeRay(o, d, 8.5f, kInf)).t, 12.0f);
    EXPECT_EQ(Sph(s, kInsideVisible, MakeRay(o, d, 8.5f, kInf)).t, 12.0f);
    EXPECT_FALSE(Sph(s, kInsideVisible, MakeRay(o, d, 0.0f, 11.5f)).hit);
    // The interval is closed (the roots 8 and 12 are exact in float here).
    EXPECT_EQ(Sph(s, 0, MakeRay(o, d, 8.0f, 8.0f)).t, 8.0f);
    EXPECT_EQ(Sph(s, kTwoSided, MakeRay(o, d, 12.0f, 12.0f)).t, 12.0f);
    EXPECT_FALSE(Sph(s, 0, MakeRay(o, d, 0.0f, std::nextafter(8.0f, 0.0f))).hit);
}

// Rays tangent to a sphere within a few ulps: no NaN; a hit, if any, lies within the chord
// the exact line has (half-width r sqrt(tangency)) widened by what rounding the discriminant
// allows (sqrt of its error, ~ eps L r); where the reference is sure, it must agree.
TEST(SphereGrazing, TangentRaysWithinRounding) {
    Rng rng(505);
    Tally tally{"sphere tangent rays"};
    long hits = 0;
    for (int i = 0; i < 4000; ++i) {
        const double scale = std::pow(10.0, rng.Int(-3, 3));
        const DVec3 c = scale * 3.0 * rng.InBall();
        const double r = scale * rng.LogUniform(0.1, 1.0);
        const Sphere s{ToFloat(c), ToFloat(r)};
        const DVec3 d = rng.UnitVector();
        DVec3 u, w;
        Basis(d, u, w);
        const double dist = r * rng.LogUniform(1.0, 100.0);
        const double lateral = double(s.radius) * (1.0 + rng.Int(-16, 16) * kFloatEps);
        const Ray ray = MakeRay(ToFloat(DVec3(s.center) + lateral * u - dist * d), ToFloat(d));
        const uint8_t f = rng.Chance(0.5) ? 0 : (rng.Chance(0.5) ? kTwoSided : kInsideVisible);
        float t = std::nanf("");
        const bool hit = IntersectSphere(s, f, ray, t);
        const ref::DRay dr = ref::ToDouble(ray);
        const DVec3 cf(s.center);
        const double rf = s.radius;
        const double scaleL = rf + glm::length(dr.o - cf) + glm::length(cf);
        const ref::Crossings x = ref::SphereCrossings(cf, rf, dr);
        Judge(tally, ref::Classify(x, f, dr, Tol(scaleL, rf)), hit, t, ray, scaleL,
              [&] { return std::string(FlagName(f)) + " " + Describe(s); });
        if (hit) {
            ++hits;
            ASSERT_TRUE(std::isfinite(t)) << Describe(s) << " " << Describe(ray);
            const double tClosest = glm::dot(cf - dr.o, dr.d) / glm::dot(dr.d, dr.d);
            const double halfChord = rf * std::sqrt(std::max(x.tangency, 0.0));
            const double bound =
                halfChord + std::sqrt(16.0 * kFloatEps * scaleL * rf) + kRelTol * scaleL;
            EXPECT_NEAR(t, tClosest, bound) << Describe(s) << " " << Describe(ray);
        }
    }
    tally.Print();
    EXPECT_EQ(tally.failures, 0);
    std::printf("[ sphere grazing ] %ld tangent rays within 16 ulps of r, %ld hit\n",
                tally.rays, hits);
}

// Triangles facing the ray for each dominant axis and sign of the direction (the six
// permutations of the watertight test): front counts, back does not, two-sided both.
TEST(TriangleSides, FrontBackAndTwoSidedForEveryDominantAxis) {
    for (int k = 0; k < 3; ++k) {
        for (double sign : {1.0, -1.0}) {
            DVec3 dd(0.0);
            dd[k] = sign;
            dd[(k + 1) % 3] = 0.3;
            dd[(k + 2) % 3] = -0.2;
            const DVec3 d = glm::normalize(dd);
            DVec3 a, b;
            Basis(-d, a, b);  // a x b = -d: CCW about -d, i.e. facing a ray along d
            const DVec3 p = 5.0 * d;
            const Vec3 v0 = ToFloat(p + a), v1 = ToFloat(p - 0.5 * a + 0.8 * b),
                       v2 = ToFloat(p - 0.5 * a - 0.8 * b);
            const Triangle front{v0, v1, v2}, back{v0, v2, v1};
            const Ray ray = MakeRay(Vec3(0), ToFloat(d));
            const Ray reverse = MakeRay(Vec3(10.0 * d), Vec3(-d));
            SCOPED_TRACE(Describe(ray));
            float t = -1;
            EXPECT_TRUE(IntersectTriangle(front, 0, ray, t));
            EXPECT_NEAR(t, 5.0, 5.0 * 8 * kFloatEps);
            EXPECT_FALSE(IntersectTriangle(back, 0, ray, t));
            EXPECT_FALSE(IntersectTriangle(front, 0, reverse, t));
            EXPECT_TRUE(IntersectTriangle(back, 0, reverse, t));
            for (const Triangle& tri : {front, back}) {
                for (const Ray& r : {ray, reverse}) {
                    t = -1;
                    EXPECT_TRUE(IntersectTriangle(tri, kTwoSided, r, t));
                    EXPECT_NEAR(t, 5.0, 5.0 * 8 * kFloatEps);
                }
            }
        }
    }
}

TEST(TriangleIntervals, HitOutsideTheIntervalIsNotReported) {
    const Triangle tri{Vec3(-1, -1, 4), Vec3(0, 1, 4), Vec3(1, -1, 4)};  // faces -z: a ray along +z
    const Vec3 o(0), d(0, 0, 1);
    float t = -1;
    EXPECT_TRUE(IntersectTriangle(tri, 0, MakeRay(o, d), t));
    EXPECT_EQ(t, 4.0f);
    EXPECT_TRUE(IntersectTriangle(tri, 0, MakeRay(o, d, 4.0f, 4.0f), t));  // closed
    EXPECT_FALSE(IntersectTriangle(tri, 0, MakeRay(o, d, 0.0f, 3.99f), t));
    EXPECT_FALSE(IntersectTriangle(tri, 0, MakeRay(o, d, 4.01f, kInf), t));
    EXPECT_FALSE(IntersectTriangle(tri, kTwoSided, MakeRay(Vec3(0, 0, 8), d), t));  // behind
}

// Rays lying in the triangle's plane (along an edge, through a vertex, across it): edge-on
// triangles have no area to hit; no NaN may make one count.
TEST(TriangleEdgeOn, RaysInThePlaneMiss) {
    const Triangle tri{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
    const Ray rays[] = {
        MakeRay(Vec3(-1, 0, 0), Vec3(1, 0, 0)),                        // along edge v0 v1
        MakeRay(Vec3(0, -1, 0), Vec3(0, 1, 0)),                        // along edge v0 v2
        MakeRay(Vec3(-1, 0.25f, 0), Vec3(1, 0, 0)),                    // across the inside
        MakeRay(Vec3(-1, -1, 0), glm::normalize(Vec3(1, 1, 0))),       // through v0 and inside
        MakeRay(Vec3(2, -1, 0), glm::normalize(Vec3(-1, 1, 0))),       // along edge v1 v2
        MakeRay(Vec3(0.25f, 0.25f, 0), Vec3(1, 0, 0)),                 // from inside, in plane
    };
    for (const Ray& r : rays) {
        for (uint8_t f : {uint8_t(0), uint8_t(kTwoSided)}) {
            float t = 123.0f;
            EXPECT_FALSE(IntersectTriangle(tri, f, r, t)) << Describe(r) << " t " << t;
            EXPECT_EQ(t, 123.0f);
        }
    }
}

// A planar fan of six triangles about a shared vertex, in tilted planes, near the origin and
// at 1e5 without rebasing: rays from the front aimed at the shared vertex and along the
// spokes must hit some triangle, at the right t. (At 1e5 the origin and the vertices lie in
// one binade, so vertex - origin is exact (Sterbenz) and t keeps its local accuracy.)
TEST(TriangleVertices, FanAboutASharedVertexHasNoHole) {
    Rng rng(606);
    long rays = 0, holes = 0;
    for (int trial = 0; trial < 200; ++trial) {
        const DVec3 offset = trial % 2 ? DVec3(1e5, -1e5, 1e5) : DVec3(0.0);
        const DVec3 n = rng.UnitVector();
        DVec3 u, w;
        Basis(n, u, w);
        const DVec3 centre = offset + rng.InBall();
        std::vector<Vec3> ring;
        for (int i = 0; i < 6; ++i) {
            const double a = 2 * M_PI * (i + rng.Uniform(-0.2, 0.2)) / 6;
            ring.push_back(ToFloat(centre + (std::cos(a) * u + std::sin(a) * w)));
        }
        const Vec3 c = ToFloat(centre);
        std::vector<Triangle> fan;
        for (int i = 0; i < 6; ++i) fan.push_back(Triangle{c, ring[i], ring[(i + 1) % 6]});
        for (int k = 0; k < 40; ++k) {
            // The shared vertex, or a point along a spoke.
            const int spoke = rng.Int(0, 5);
            const double along = k % 4 == 0 ? 0.0 : rng.Uniform(0.05, 0.9);
            const DVec3 target = DVec3(c) + along * (DVec3(ring[spoke]) - DVec3(c));
            DVec3 d = rng.UnitVector();
            if (glm::dot(d, n) > -0.2) continue;  // from the front, not grazing
            const Vec3 o = ToFloat(target - rng.LogUniform(0.5, 100.0) * d);
            const Ray ray = MakeRay(o, ToFloat(glm::normalize(target - DVec3(o))));
            ++rays;
            bool hit = false;
            for (const Triangle& tri : fan) {
                float t;
                if (IntersectTriangle(tri, 0, ray, t)) {
                    hit = true;
                    const double expect = glm::length(target - DVec3(o));
                    EXPECT_NEAR(t, expect, kRelTol * (expect + 1.0)) << Describe(ray);
                }
            }
            if (!hit) {
                ++holes;
                ADD_FAILURE() << "hole at a shared vertex/edge: " << Describe(ray) << " fan "
                              << Describe(fan[spoke]);
            }
        }
    }
    std::printf("[ triangle fan ] %ld rays at shared vertices and spokes, %ld holes\n", rays,
                holes);
}

TEST(PolygonSides, FrontBackAndTwoSidedForEveryDominantAxis) {
    for (int k = 0; k < 3; ++k) {
        for (double sign : {1.0, -1.0}) {
            DVec3 dd(0.0);
            dd[k] = sign;
            dd[(k + 1) % 3] = -0.25;
            dd[(k + 2) % 3] = 0.35;
            const DVec3 d = glm::normalize(dd);
            DVec3 a, b;
            Basis(-d, a, b);  // CCW in (a, b) faces a ray along d
            const DVec3 p = 5.0 * d;
            // An L, so the test covers a concave outline too; (0.3, 0.3) is inside.
            const double xy[6][2] = {{-1, -1}, {1, -1}, {1, 0}, {0, 0}, {0, 1}, {-1, 1}};
            std::vector<Vec3> front, back;
            for (const auto& q : xy) {
                front.push_back(ToFloat(p + (q[0] + 0.3) * a + (q[1] + 0.3) * b));
            }
            back.assign(front.rbegin(), front.rend());
            const Ray ray = MakeRay(Vec3(0), ToFloat(d));
            const Ray reverse = MakeRay(Vec3(10.0 * d), Vec3(-d));
            SCOPED_TRACE(Describe(ray));
            EXPECT_GT(glm::dot(DVec3(MakePolygon(front).normal), -d), 0.99);
            float t = -1;
            EXPECT_TRUE(HitPolygon(front, 0, ray, t));
            EXPECT_NEAR(t, 5.0, 5.0 * 8 * kFloatEps);
            EXPECT_FALSE(HitPolygon(back, 0, ray, t));
            EXPECT_FALSE(HitPolygon(front, 0, reverse, t));
            EXPECT_TRUE(HitPolygon(back, 0, reverse, t));
            for (const auto* v : {&front, &back}) {
                for (const Ray& r : {ray, reverse}) {
                    t = -1;
                    EXPECT_TRUE(HitPolygon(*v, kTwoSided, r, t));
                    EXPECT_NEAR(t, 5.0, 5.0 * 8 * kFloatEps);
                }
            }
        }
    }
}

TEST(PolygonIntervals, HitOutsideTheIntervalIsNotReported) {
    const std::vector<Vec3> sq = {Vec3(-1, -1, 4), Vec3(-1, 1, 4), Vec3(1, 1, 4), Vec3(1, -1, 4)};
    const Vec3 o(0), d(0, 0, 1);  // the square is CW about +z: it faces -z, the ray
    float t = -1;
    EXPECT_TRUE(HitPolygon(sq, 0, MakeRay(o, d), t));
    EXPECT_EQ(t, 4.0f);
    EXPECT_TRUE(HitPolygon(sq, 0, MakeRay(o, d, 4.0f, 4.0f), t));
    EXPECT_FALSE(HitPolygon(sq, 0, MakeRay(o, d, 0.0f, 3.99f), t));
    EXPECT_FALSE(HitPolygon(sq, 0, MakeRay(o, d, 4.01f, kInf), t));
    EXPECT_FALSE(HitPolygon(sq, kTwoSided, MakeRay(Vec3(0, 0, 8), d), t));
}

// Rays in the plane of a polygon: an axis-aligned one must miss (no area is hit, no NaN);
// a tilted one's plane is not exact in float, so there only finiteness is asserted.
TEST(PolygonEdgeOn, RaysInThePlaneMiss) {
    const std::vector<Vec3> sq = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0)};
    const Ray rays[] = {
        MakeRay(Vec3(-1, 0, 0), Vec3(1, 0, 0)),
        MakeRay(Vec3(-1, 1, 0), Vec3(1, 0, 0)),
        MakeRay(Vec3(-1, 0.5f, 0), Vec3(1, 0, 0)),
        MakeRay(Vec3(-1, -1, 0), glm::normalize(Vec3(1, 1, 0))),
        MakeRay(Vec3(0.5f, 0.5f, 0), Vec3(0, 1, 0)),
    };
    for (const Ray& r : rays) {
        for (uint8_t f : {uint8_t(0), uint8_t(kTwoSided)}) {
            float t = 123.0f;
            EXPECT_FALSE(HitPolygon(sq, f, r, t)) << Describe(r);
            EXPECT_EQ(t, 123.0f);
        }
    }
    Rng rng(707);
    long hits = 0;
    for (int i = 0; i < 2000; ++i) {
        const DVec3 n = rng.UnitVector();
        DVec3 u, w;
        Basis(n, u, w);
        const DVec3 c = rng.InBall();
        std::vector<Vec3> v;
        for (int k = 0; k < 4; ++k) {
            const double a = M_PI / 2 * k;
            v.push_back(ToFloat(c + std::cos(a) * u + std::sin(a) * w));
        }
        const DVec3 along = DVec3(v[1]) - DVec3(v[0]);
        const Ray r = MakeRay(ToFloat(DVec3(v[0]) - along), ToFloat(glm::normalize(along)));
        float t = 123.0f;
        if (HitPolygon(v, kTwoSided, r, t)) {
            ++hits;
            EXPECT_TRUE(std::isfinite(t) && r.t.Contains(t)) << Describe(r) << " " << t;
        }
    }
    std::printf("[ polygon edge-on ] tilted in-plane rays along an edge: %ld of 2000 hit "
                "(undecidable in float, asserted finite)\n",
                hits);
}

// Concave outlines in several planes: an L, a five-pointed star and a gear of 36 teeth (144
// vertices, as in the SPD gears). Named points in the notches must miss and on the teeth must
// hit; a grid of perpendicular and oblique rays must agree with the reference's winding number.
struct Outline {
    const char* name;
    std::vector<glm::dvec2> v;       // CCW
    std::vector<glm::dvec2> in, out;  // points that must hit / miss
};

std::vector<Outline> ConcaveOutlines() {
    std::vector<Outline> all;
    all.push_back({"L", {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}},
                   {{0.5, 0.5}, {1.5, 0.5}, {0.5, 1.5}, {0.95, 0.95}},
                   {{1.5, 1.5}, {1.05, 1.05}, {1.9, 1.9}, {-0.1, 1.0}}});
    Outline star{"star", {}, {{0, 0}}, {}};
    for (int i = 0; i < 10; ++i) {
        const double a = M_PI / 2 + 2 * M_PI * i / 10, r = i % 2 ? 0.4 : 1.0;
        star.v.emplace_back(r * std::cos(a), r * std::sin(a));
        if (i % 2 == 0) star.in.emplace_back(0.8 * std::cos(a), 0.8 * std::sin(a));
        else star.out.emplace_back(0.7 * std::cos(a), 0.7 * std::sin(a));
    }
    all.push_back(star);
    Outline gear{"gear", {}, {{0, 0}}, {}};
    const double rIn = 0.8, rOut = 1.0, period = 2 * M_PI / 36;
    auto At = [](double r, double a) { return glm::dvec2(r * std::cos(a), r * std::sin(a)); };
    for (int i = 0; i < 36; ++i) {
        const double a0 = i * period;
        gear.v.push_back(At(rIn, a0));
        gear.v.push_back(At(rOut, a0 + 0.1 * period));
        gear.v.push_back(At(rOut, a0 + 0.5 * period));
        gear.v.push_back(At(rIn, a0 + 0.6 * period));
        gear.in.push_back(At(0.9, a0 + 0.3 * period));
        gear.out.push_back(At(0.9, a0 + 0.8 * period));
        gear.out.push_back(At(0.99, a0 + 0.05 * period));
    }
    all.push_back(gear);
    return all;
}

TEST(PolygonConcave, NotchesMissTeethHit) {
    Rng rng(808);
    const DVec3 normals[] = {DVec3(0, 0, 1), DVec3(1, 0, 0), DVec3(0, -1, 0),
                             glm::normalize(DVec3(1, 2, -3)), glm::normalize(DVec3(-0.3, 1, 0.9))};
    for (const Outline& shape : ConcaveOutlines()) {
        Tally tally{std::string("concave ") + shape.name};
        for (const DVec3& n : normals) {
            for (double offset : {0.0, 1e3}) {
                DVec3 u, w;
                Basis(n, u, w);
                const DVec3 c = DVec3(offset, -0.5 * offset, 0.25 * offset) + 0.3 * rng.InBall();
                auto To3 = [&](const glm::dvec2& q) { return c + q.x * u + q.y * w; };
                std::vector<Vec3> v;
                for (const glm::dvec2& q : shape.v) v.push_back(ToFloat(To3(q)));
                const std::vector<Vec3> reversed(v.rbegin(), v.rend());
                auto Shoot = [&](const DVec3& target, const DVec3& dir) {
                    const Vec3 o = ToFloat(target - 3.0 * dir);
                    return MakeRay(o, ToFloat(glm::normalize(target - DVec3(o))));
                };
                for (int k = 0; k < 4; ++k) {
                    // Perpendicular, then oblique directions from the front.
                    DVec3 dir = -n;
                    if (k > 0) dir = glm::normalize(-n + rng.Uniform(0.2, 1.7) * rng.UnitVector());
                    if (glm::dot(dir, n) > -0.3) dir = -n;
                    for (const glm::dvec2& q : shape.in) {
                        const Ray r = Shoot(To3(q), dir);
                        float t;
                        EXPECT_TRUE(HitPolygon(v, 0, r, t)) << shape.name << " " << Describe(r);
                        EXPECT_FALSE(HitPolygon(reversed, 0, r, t)) << shape.name << " back";
                        EXPECT_TRUE(HitPolygon(reversed, kTwoSided, r, t)) << shape.name;
                    }
                    for (const glm::dvec2& q : shape.out) {
                        const Ray r = Shoot(To3(q), dir);
                        float t;
                        EXPECT_FALSE(HitPolygon(v, 0, r, t)) << shape.name << " " << Describe(r);
                        EXPECT_FALSE(HitPolygon(reversed, kTwoSided, r, t)) << shape.name;
                    }
                    // A grid over the bounding square against the reference.
                    for (int gy = 0; gy <= 30; ++gy) {
                        for (int gx = 0; gx <= 30; ++gx) {
                            const glm::dvec2 q(-1.1 + 3.2 * gx / 30, -1.1 + 3.2 * gy / 30);
                            const Ray r = Shoot(To3(q), dir);
                            float t = std::nanf("");
                            const bool hit = HitPolygon(v, 0, r, t);
                            const double scale = 3.0 + 2.0 + glm::length(c);
                            Judge(tally, RefPolygon(v, 0, r, scale, 1.0), hit, t, r, scale,
                                  [&] { return std::string(shape.name); });
                        }
                    }
                }
            }
        }
        tally.Print();
        EXPECT_EQ(tally.failures, 0);
    }
}

// Shallow rays (cosine down to 1e-6) hitting deep inside a square and a triangle in the plane
// z = 0 from an origin just above it: the hit is decidable (the origin's tiny height and the
// direction are exact in float), so no angle threshold may reject it, and t is accurate.
TEST(PolygonGrazing, ShallowRaysHitDeepInside) {
    const std::vector<Vec3> square = {Vec3(-1, -1, 0), Vec3(1, -1, 0), Vec3(1, 1, 0),
                                      Vec3(-1, 1, 0)};
    const Triangle tri{Vec3(-1, -1, 0), Vec3(2, -1, 0), Vec3(-1, 2, 0)};
    Rng rng(1111);
    for (double slope : {1e-2, 1e-3, 1e-4, 1e-5, 1e-6}) {
        for (int k = 0; k < 50; ++k) {
            const double phi = rng.Uniform(0, 2 * M_PI);
            const DVec3 d = glm::normalize(DVec3(std::cos(phi), std::sin(phi), -slope));
            const DVec3 target(rng.Uniform(-0.3, 0.3), rng.Uniform(-0.3, 0.3), 0.0);
            const Ray ray = MakeRay(ToFloat(target - 0.5 * d), ToFloat(d));
            const ref::DRay dr = ref::ToDouble(ray);
            const double tExact = -dr.o.z / dr.d.z;  // to the plane z = 0
            const DVec3 hitExact = dr.o + tExact * dr.d;
            ASSERT_LT(glm::length(hitExact - target), 0.01);
            float t = -1;
            EXPECT_TRUE(HitPolygon(square, 0, ray, t)) << slope << " " << Describe(ray);
            EXPECT_NEAR(t, tExact, kRelTol * 2.0) << slope << " " << Describe(ray);
            t = -1;
            EXPECT_TRUE(IntersectTriangle(tri, 0, ray, t)) << slope << " " << Describe(ray);
            EXPECT_NEAR(t, tExact, kRelTol * 2.0) << slope << " " << Describe(ray);
            // From below, one-sided: the back face.
            const DVec3 up(d.x, d.y, -d.z);
            const Ray below = MakeRay(ToFloat(target - 0.5 * up), ToFloat(up));
            EXPECT_FALSE(HitPolygon(square, 0, below, t)) << slope << " " << Describe(below);
            EXPECT_FALSE(IntersectTriangle(tri, 0, below, t)) << slope << " " << Describe(below);
        }
    }
}

// Axis-aligned outlines with points exactly on the scan lines and columns through vertices
// (local extrema and plain corners), shot perpendicularly so that the hit point is exact: the
// crossing test's half-open rule must count each vertex once. Also translated by exactly
// representable offsets, where the float arithmetic stays exact.
TEST(PolygonConcave, ScanLinesThroughVertices) {
    struct Case {
        const char* name;
        std::vector<glm::dvec2> v;  // CCW about +z
        std::vector<glm::dvec2> in, out;
    };
    const Case cases[] = {
        {"crown",
         {{0, 0}, {4, 0}, {4, 2}, {3, 1}, {2, 2}, {1, 1}, {0, 2}},
         {{0.5, 1}, {1.5, 1}, {2, 1}, {2.5, 1}, {3.5, 1}, {2, 1.5}, {2, 0.5}, {4 - 1.0 / 64, 1}},
         {{-0.5, 1}, {4.5, 1}, {0.5, 2}, {1, 2}, {1.5, 2}, {2.5, 2}, {3.5, 2}, {-1, 2}, {5, 2},
          {1, 1.5}, {3, 1.5}, {-1, 0}, {5, 0}}},
        {"staircase",
         {{0, 0}, {3, 0}, {3, 1}, {2, 1}, {2, 2}, {1, 2}, {1, 3}, {0, 3}},
         {{0.5, 1}, {1.5, 1}, {0.5, 2}, {1, 0.5}, {2, 0.5}, {1, 1.5}, {0.5, 2.5}},
         {{3.5, 1}, {2.5, 2}, {1.5, 3}, {-0.5, 2}, {2, 2.5}, {3, 1.5}, {1, 3.5}, {-0.5, 3}}},
        {"square with collinear vertices",
         {{0, 0}, {1, 0}, {2, 0}, {2, 1}, {2, 2}, {1, 2}, {0, 2}, {0, 1}},
         {{1, 1}, {0.5, 1}, {1.5, 1}, {1, 0.5}, {1, 1.5}, {0.25, 1.75}},
         {{-0.5, 1}, {2.5, 1}, {1, -0.5}, {1, 2.5}, {-1, 0}, {3, 2}}},
    };
    for (const Case& c : cases) {
        for (const DVec3 offset : {DVec3(0.0), DVec3(1024, -2048, 512), DVec3(-65536, 4096, 0)}) {
            std::vector<Vec3> v;
            for (const glm::dvec2& q : c.v) v.push_back(ToFloat(offset + DVec3(q.x, q.y, 0)));
            const std::vector<Vec3> reversed(v.rbegin(), v.rend());
            auto Down = [&](const glm::dvec2& q) {
                return MakeRay(ToFloat(offset + DVec3(q.x, q.y, 5)), Vec3(0, 0, -1));
            };
            for (const glm::dvec2& q : c.in) {
                float t = -1;
                EXPECT_TRUE(HitPolygon(v, 0, Down(q), t)) << c.name << " " << q.x << ", " << q.y;
                EXPECT_EQ(t, 5.0f);
                EXPECT_TRUE(HitPolygon(reversed, kTwoSided, Down(q), t)) << c.name;
            }
            for (const glm::dvec2& q : c.out) {
                float t = -1;
                EXPECT_FALSE(HitPolygon(v, 0, Down(q), t)) << c.name << " " << q.x << ", " << q.y;
                EXPECT_FALSE(HitPolygon(reversed, kTwoSided, Down(q), t)) << c.name;
            }
        }
    }
}

// Rays through the vertices of single polygons and triangles are on the boundary, so either
// answer is right; what is asserted is that a hit has the right t and nothing is NaN.
TEST(PolygonVertices, RaysThroughVerticesAreFinite) {
    Rng rng(909);
    long rays = 0, hits = 0;
    for (int i = 0; i < 500; ++i) {
        const DVec3 n = rng.UnitVector();
        DVec3 u, w;
        Basis(n, u, w);
        const DVec3 c = rng.InBall();
        std::vector<Vec3> v;
        for (const glm::dvec2& q : RandomStarPolygon(rng, rng.Int(3, 9))) {
            v.push_back(ToFloat(c + q.x * u + q.y * w));
        }
        const Triangle tri{v[0], v[1], v[2]};
        for (const Vec3& target : v) {
            DVec3 d = glm::normalize(-n + 0.8 * rng.UnitVector());
            if (glm::dot(d, n) > -0.2) d = -n;
            const Vec3 o = ToFloat(DVec3(target) - 4.0 * d);
            const Ray r = MakeRay(o, ToFloat(glm::normalize(DVec3(target) - DVec3(o))));
            const double expect = glm::length(DVec3(target) - DVec3(o));
            float t = std::nanf("");
            ++rays;
            if (HitPolygon(v, 0, r, t)) {
                ++hits;
                EXPECT_NEAR(t, expect, kRelTol * 6.0) << Describe(v) << " " << Describe(r);
            }
            t = std::nanf("");
            if (IntersectTriangle(tri, 0, r, t)) {
                EXPECT_NEAR(t, expect, kRelTol * 6.0) << Describe(tri) << " " << Describe(r);
            }
        }
    }
    std::printf("[ polygon vertices ] %ld rays through polygon vertices, %ld hit\n", rays, hits);
}

Answer Cn(const Cone& c, uint8_t flags, const Ray& r) {
    float t = -1.0f;
    const bool hit = IntersectCone(c, flags, r, t);
    return {hit, t};
}

Cone MakeCone(const Vec3& base, const Vec3& axis, float h, float rb, float ra) {
    Cone c;
    c.base = base;
    c.axis = axis;
    c.height = h;
    c.baseRadius = rb;
    c.apexRadius = ra;
    return c;
}

TEST(ConeSides, OpenCylinderFromOutsideInsideAndThroughTheEnds) {
    const Cone cyl = MakeCone(Vec3(0), Vec3(0, 0, 1), 2.0f, 1.0f, 1.0f);
    const float eps = 8 * float(kFloatEps);
    // From outside: the outer wall at x = -1, then the inner side of the far wall at x = +1.
    const Ray outside = MakeRay(Vec3(-5, 0, 1), Vec3(1, 0, 0));
    EXPECT_NEAR(Cn(cyl, 0, outside).t, 4.0f, 4 * eps);
    EXPECT_NEAR(Cn(cyl, kTwoSided, outside).t, 4.0f, 4 * eps);
    EXPECT_NEAR(Cn(cyl, kInsideVisible, outside).t, 6.0f, 6 * eps);
    EXPECT_TRUE(Cn(cyl, kInsideVisible, outside).hit);
    // From inside: the wall is seen from inside.
    const Ray inside = MakeRay(Vec3(0, 0, 1), Vec3(1, 0, 0));
    EXPECT_FALSE(Cn(cyl, 0, inside).hit) << "opaque cylinder seen from inside";
    EXPECT_NEAR(Cn(cyl, kTwoSided, inside).t, 1.0f, eps);
    EXPECT_NEAR(Cn(cyl, kInsideVisible, inside).t, 1.0f, eps);
    // Entering through the open top and meeting the inner wall at z = 1.
    const Vec3 d = glm::normalize(Vec3(0.5f, 0, -1));
    const Ray throughEnd = MakeRay(Vec3(0, 0, 3), d);
    const float tWall = std::sqrt(5.0f);  // (0,0,3) + t d reaches x = 1 at t = 2 * |(0.5, 0, -1)|
    EXPECT_FALSE(Cn(cyl, 0, throughEnd).hit);
    EXPECT_NEAR(Cn(cyl, kTwoSided, throughEnd).t, tWall, 4 * eps);
    EXPECT_NEAR(Cn(cyl, kInsideVisible, throughEnd).t, tWall, 4 * eps);
    // Passing above the top rim, down through the opening and out of the bottom: both
    // crossings of the infinite cylinder are off the patch.
    const Ray over = MakeRay(Vec3(-1.5f, 0, 4), glm::normalize(Vec3(2, 0, -5)));
    // Along the axis, and along a generator line on the wall: no area crossed, no NaN.
    for (uint8_t f : {uint8_t(0), uint8_t(kTwoSided), uint8_t(kInsideVisible)}) {
        EXPECT_FALSE(Cn(cyl, f, MakeRay(Vec3(0, 0, -1), Vec3(0, 0, 1))).hit) << FlagName(f);
        EXPECT_FALSE(Cn(cyl, f, MakeRay(Vec3(1, 0, -1), Vec3(0, 0, 1))).hit) << FlagName(f);
        EXPECT_FALSE(Cn(cyl, f, MakeRay(Vec3(-5, 0, 2.5f), Vec3(1, 0, 0))).hit) << FlagName(f);
        EXPECT_FALSE(Cn(cyl, f, over).hit) << FlagName(f);
    }
}

TEST(ConeSides, TrueConeAndFrustum) {
    // Base radius 1 at z = 0, apex radius 0 at z = 2: the wall's outward normal is (2, 0, 1)/sqrt5.
    const Cone cone = MakeCone(Vec3(0), Vec3(0, 0, 1), 2.0f, 1.0f, 0.0f);
    const Ray side = MakeRay(Vec3(-5, 0, 1), Vec3(1, 0, 0));  // radius 0.5 at z = 1
    EXPECT_NEAR(Cn(cone, 0, side).t, 4.5f, 1e-5f);
    EXPECT_NEAR(Cn(cone, kInsideVisible, side).t, 5.5f, 1e-5f);
    // Up the inside from the open base: meets the wall from inside.
    const Ray up = MakeRay(Vec3(0.2f, 0, -1), Vec3(0, 0, 1));  // radius 0.2 at z = 1.6
    EXPECT_FALSE(Cn(cone, 0, up).hit);
    EXPECT_NEAR(Cn(cone, kTwoSided, up).t, 2.6f, 1e-5f);
    // Down onto the outside from above the apex.
    const Ray down = MakeRay(Vec3(0.2f, 0, 5), Vec3(0, 0, -1));
    EXPECT_NEAR(Cn(cone, 0, down).t, 3.4f, 1e-5f);
    // A frustum reversed (apex radius larger than the base's).
    const Cone cup = MakeCone(Vec3(0), Vec3(0, 0, 1), 1.0f, 0.5f, 1.0f);
    const Ray intoCup = MakeRay(Vec3(0, 0, 3), Vec3(0, 0, -1));  // along the axis: no wall
    EXPECT_FALSE(Cn(cup, kTwoSided, intoCup).hit);
    const Ray slant = MakeRay(Vec3(0.7f, 0, 3), Vec3(0, 0, -1));  // radius 0.7 at z = 0.4
    EXPECT_FALSE(Cn(cup, 0, slant).hit);  // the inside of a cup, from above
    EXPECT_NEAR(Cn(cup, kTwoSided, slant).t, 2.6f, 1e-5f);
}

// Rays parallel to a generator line (the quadratic's leading coefficient vanishes) and rays
// tangent to a cylinder: compared with the reference where it is sure, never NaN.
TEST(ConeGrazing, AlongGeneratorsAndTangentRays) {
    Rng rng(1001);
    Tally tally{"cone generators/tangents"};
    const uint8_t kFlags[] = {0, kTwoSided, kInsideVisible};
    for (int i = 0; i < 4000; ++i) {
        const DVec3 axis = rng.UnitVector();
        DVec3 e1, e2;
        Basis(axis, e1, e2);
        const DVec3 base = rng.InBall();
        const double h = rng.Uniform(0.5, 2.0), rb = rng.Uniform(0.2, 1.0);
        const double ra = i % 2 ? rb : rng.Uniform(0.0, 1.0);
        const Cone cone =
            MakeCone(ToFloat(base), ToFloat(axis), ToFloat(h), ToFloat(rb), ToFloat(ra));
        const double phi = rng.Uniform(0, 2 * M_PI);
        const DVec3 radial = std::cos(phi) * e1 + std::sin(phi) * e2;
        DVec3 o, d;
        if (i % 2 == 0) {
            // Parallel to the generator at phi, shifted sideways or radially.
            const DVec3 g = glm::normalize((ra - rb) * radial + h * axis);
            const DVec3 shift = rng.Uniform(-1.5, 1.5) * radial +
                                rng.Uniform(-0.5, 0.5) * glm::cross(axis, radial);
            o = base + rb * radial + shift - rng.Uniform(0.5, 3.0) * g;
            d = g;
        } else {
            // Tangent to the cylinder at phi, within a few ulps.
            d = glm::cross(axis, radial);
            o = base + rng.Uniform(0.0, h) * axis +
                rb * (1 + rng.Int(-8, 8) * kFloatEps) * radial - rng.Uniform(1.0, 5.0) * d;
        }
        const Ray ray = MakeRay(ToFloat(o), ToFloat(glm::normalize(d)));
        const uint8_t flags = kFlags[rng.Int(0, 2)];
        float t = std::nanf("");
        const bool hit = IntersectCone(cone, flags, ray, t);
        const double scale =
            ConeSize(cone) + glm::length(DVec3(ray.origin) - ConeCentre(cone)) + 2.0;
        Judge(tally, RefCone(cone, flags, ray, scale, ConeSize(cone)), hit, t, ray, scale,
              [&] { return std::string(FlagName(flags)) + " " + Describe(cone); });
    }
    tally.Print();
    EXPECT_EQ(tally.failures, 0);
}

TEST(ConeIntervals, NearRootBeforeTminThenTheFarWallsSide) {
    const Cone cyl = MakeCone(Vec3(0), Vec3(0, 0, 1), 2.0f, 1.0f, 1.0f);
    const Ray base = MakeRay(Vec3(-5, 0, 1), Vec3(1, 0, 0));  // walls at t = 4 and 6
    auto With = [&](float lo, float hi) { return MakeRay(base.origin, base.dir, lo, hi); };
    for (uint8_t f : {uint8_t(0), uint8_t(kTwoSided), uint8_t(kInsideVisible)}) {
        EXPECT_FALSE(Cn(cyl, f, With(0.0f, 3.9f)).hit) << FlagName(f);
        EXPECT_FALSE(Cn(cyl, f, With(6.1f, kInf)).hit) << FlagName(f);
    }
    EXPECT_FALSE(Cn(cyl, 0, With(4.5f, kInf)).hit);
    EXPECT_NEAR(Cn(cyl, kTwoSided, With(4.5f, kInf)).t, 6.0f, 1e-5f);
    EXPECT_NEAR(Cn(cyl, kInsideVisible, With(4.5f, kInf)).t, 6.0f, 1e-5f);
    EXPECT_FALSE(Cn(cyl, kInsideVisible, With(0.0f, 5.5f)).hit);
}

// ---------------------------------------------------------------------------------------------
// 5. Watertightness of a closed tessellated sphere.

struct Mesh {
    std::vector<DVec3> v;               // on the unit sphere
    std::vector<std::array<int, 3>> f;  // CCW seen from outside
};

Mesh Icosphere(int levels) {
    const double p = (1.0 + std::sqrt(5.0)) / 2.0;
    Mesh m;
    m.v = {{-1, p, 0}, {1, p, 0}, {-1, -p, 0}, {1, -p, 0}, {0, -1, p}, {0, 1, p},
           {0, -1, -p}, {0, 1, -p}, {p, 0, -1}, {p, 0, 1}, {-p, 0, -1}, {-p, 0, 1}};
    for (DVec3& x : m.v) x = glm::normalize(x);
    m.f = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
           {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
           {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
    for (int l = 0; l < levels; ++l) {
        std::map<std::pair<int, int>, int> mid;
        auto Mid = [&](int a, int b) {
            const std::pair<int, int> key = std::minmax(a, b);
            auto it = mid.find(key);
            if (it != mid.end()) return it->second;
            m.v.push_back(glm::normalize(m.v[a] + m.v[b]));
            return mid[key] = int(m.v.size()) - 1;
        };
        std::vector<std::array<int, 3>> f;
        for (const auto& t : m.f) {
            const int ab = Mid(t[0], t[1]), bc = Mid(t[1], t[2]), ca = Mid(t[2], t[0]);
            f.push_back({t[0], ab, ca});
            f.push_back({t[1], bc, ab});
            f.push_back({t[2], ca, bc});
            f.push_back({ab, bc, ca});
        }
        m.f = f;
    }
    return m;
}

// Latitude-longitude: fans of thin triangles at the poles, quads split in two elsewhere.
Mesh LatLongSphere(int nLon, int nLat) {
    Mesh m;
    m.v.push_back(DVec3(0, 0, 1));
    for (int i = 1; i < nLat; ++i) {
        const double th = M_PI * i / nLat;
        for (int j = 0; j < nLon; ++j) {
            const double ph = 2 * M_PI * j / nLon;
            m.v.push_back(DVec3(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph),
                                std::cos(th)));
        }
    }
    m.v.push_back(DVec3(0, 0, -1));
    const int south = int(m.v.size()) - 1;
    auto R = [&](int i, int j) { return 1 + (i - 1) * nLon + (j % nLon); };  // ring i = 1..nLat-1
    for (int j = 0; j < nLon; ++j) {
        m.f.push_back({0, R(1, j), R(1, j + 1)});
        m.f.push_back({south, R(nLat - 1, j + 1), R(nLat - 1, j)});
        for (int i = 1; i + 1 < nLat; ++i) {
            m.f.push_back({R(i, j), R(i + 1, j), R(i + 1, j + 1)});
            m.f.push_back({R(i, j), R(i + 1, j + 1), R(i, j + 1)});
        }
    }
    return m;
}

struct Topology {
    std::map<std::pair<int, int>, std::vector<int>> edgeFaces;
    std::vector<std::vector<int>> vertexFaces;
};

Topology Analyse(const Mesh& m) {
    Topology topo;
    topo.vertexFaces.resize(m.v.size());
    for (int f = 0; f < int(m.f.size()); ++f) {
        for (int k = 0; k < 3; ++k) {
            topo.edgeFaces[std::minmax(m.f[f][k], m.f[f][(k + 1) % 3])].push_back(f);
            topo.vertexFaces[m.f[f][k]].push_back(f);
        }
    }
    return topo;
}

TEST(WatertightMesh, TestMeshesAreClosedAndOutward) {
    for (const Mesh& m : {Icosphere(2), LatLongSphere(16, 9)}) {
        const Topology topo = Analyse(m);
        for (const auto& [edge, faces] : topo.edgeFaces) {
            EXPECT_EQ(faces.size(), 2u) << edge.first << "-" << edge.second;
        }
        for (const auto& t : m.f) {
            const DVec3 n = glm::cross(m.v[t[1]] - m.v[t[0]], m.v[t[2]] - m.v[t[0]]);
            EXPECT_GT(glm::dot(n, m.v[t[0]] + m.v[t[1]] + m.v[t[2]]), 0.0);
        }
    }
}

struct SeamResult {
    long rays = 0, holes = 0, wrongT = 0, insideHits = 0;
    std::vector<std::string> examples;
    void Note(const std::string& s) {
        if (examples.size() < 6) examples.push_back(s);
    }
};

// Shoots at the seams of a closed mesh whose float vertices are `fv` (one per mesh vertex, so
// shared exactly): from outside at every edge's midpoint and two random points along it and at
// every vertex, from nDirs directions entering the mesh there; and from the centre outward at
// the same points. `intersect(face, twoSided, ray, t)` tests one face. The origin is rounded
// first and the direction aimed from it, so each ray passes within |dir| rounding of its seam
// point; the nearest hit must be there (to kRelTol of the distance scale).
template <class Intersect>
SeamResult ShootAtSeams(const Mesh& mesh, const std::vector<Vec3>& fv, Intersect&& intersect,
                        double distance, int nDirs, Rng& rng) {
    const Topology topo = Analyse(mesh);
    std::vector<DVec3> normal;
    for (const auto& t : mesh.f) {
        normal.push_back(glm::normalize(glm::cross(DVec3(fv[t[1]]) - DVec3(fv[t[0]]),
                                                   DVec3(fv[t[2]]) - DVec3(fv[t[0]]))));
    }
    DVec3 centre(0.0);
    for (const Vec3& p : fv) centre += DVec3(p);
    centre /= double(fv.size());
    double radius = 0.0;
    for (const Vec3& p : fv) radius = std::max(radius, glm::length(DVec3(p) - centre));

    struct Target {
        DVec3 p;
        const std::vector<int>* faces;
    };
    std::vector<Target> targets;
    for (const auto& [edge, faces] : topo.edgeFaces) {
        const DVec3 a(fv[edge.first]), b(fv[edge.second]);
        for (double u : {0.5, rng.Uniform(0.0, 1.0), rng.Uniform(0.0, 1.0)}) {
            targets.push_back({a + u * (b - a), &faces});
        }
    }
    for (size_t v = 0; v < fv.size(); ++v) targets.push_back({DVec3(fv[v]), &topo.vertexFaces[v]});

    SeamResult res;
    auto Nearest = [&](const Ray& ray, bool twoSided, float& tBest) {
        bool any = false;
        for (int f = 0; f < int(mesh.f.size()); ++f) {
            float t;
            if (intersect(f, twoSided, ray, t) && (!any || t < tBest)) {
                tBest = t;
                any = true;
            }
        }
        return any;
    };
    for (const Target& target : targets) {
        for (int k = 0; k < nDirs; ++k) {
            // A direction entering the mesh through every face at the target, not grazing.
            DVec3 d;
            bool ok = false;
            for (int tries = 0; tries < 1000 && !ok; ++tries) {
                d = rng.UnitVector();
                ok = true;
                for (int f : *target.faces) ok = ok && glm::dot(d, normal[f]) < -0.2;
            }
            if (!ok) continue;
            const Vec3 o = ToFloat(target.p - distance * d);
            const Ray ray = MakeRay(o, ToFloat(glm::normalize(target.p - DVec3(o))));
            ++res.rays;
            float t = 0;
            if (!Nearest(ray, false, t)) {
                ++res.holes;
                res.Note("hole: " + Describe(ray));
            } else {
                const double expect = glm::length(target.p - DVec3(o));
                if (std::abs(t - expect) > kRelTol * (distance + radius)) {
                    ++res.wrongT;
                    res.Note("t " + std::to_string(t) + " vs " + std::to_string(expect) + ": " +
                             Describe(ray));
                }
            }
        }
        // From the centre out: two-sided faces are hit, one-sided ones are all back faces.
        const Vec3 o = ToFloat(centre);
        const Ray ray = MakeRay(o, ToFloat(glm::normalize(target.p - DVec3(o))));
        ++res.rays;
        float t = 0;
        if (!Nearest(ray, true, t)) {
            ++res.holes;
            res.Note("hole from inside (two-sided): " + Describe(ray));
        } else if (std::abs(t - glm::length(target.p - DVec3(o))) > kRelTol * 2 * radius) {
            ++res.wrongT;
            res.Note("t from inside " + std::to_string(t) + ": " + Describe(ray));
        }
        if (Nearest(ray, false, t)) {
            ++res.insideHits;
            res.Note("one-sided mesh hit from inside: " + Describe(ray));
        }
    }
    return res;
}

void ExpectSealed(const std::string& name, const SeamResult& r) {
    std::printf("[ %-44s] %ld rays at edges and vertices: %ld holes, %ld wrong t, %ld back "
                "faces hit\n",
                name.c_str(), r.rays, r.holes, r.wrongT, r.insideHits);
    for (const std::string& e : r.examples) std::printf("    %s\n", e.c_str());
    EXPECT_GT(r.rays, 1000);
    EXPECT_EQ(r.holes, 0) << name;
    EXPECT_EQ(r.wrongT, 0) << name;
    EXPECT_EQ(r.insideHits, 0) << name;
}

// Raw IntersectTriangle on float vertices: at the origin, scaled, and at 1e5 without any
// rebasing (the vertices then sit on a grid of 1/128; the seams must still be sealed, since
// watertightness is a matter of consistency between neighbours, not of accuracy).
TEST(WatertightSphere, RawTrianglesNearAndFarFromTheOrigin) {
    Rng rng(1101);
    struct Case {
        const char* name;
        DVec3 centre;
        double radius, distance;
    };
    const Case cases[] = {
        {"origin, r 1", DVec3(0.0), 1.0, 3.0},
        {"origin, r 1e-3", DVec3(0.0), 1e-3, 3e-3},
        {"origin, r 1e3, far", DVec3(0.0), 1e3, 1e6},
        {"at 1e5 unrebased, r 1", DVec3(1e5, -1e5, 1e5), 1.0, 3.0},
        {"at 1e5 unrebased, r 1, far", DVec3(1e5, -1e5, 1e5), 1.0, 1000.0},
        {"at 1e5 unrebased, r 30", DVec3(1e5, 1e5, -1e5), 30.0, 100.0},
    };
    const Mesh meshes[] = {Icosphere(2), LatLongSphere(16, 9)};
    const char* meshNames[] = {"icosphere", "lat-long"};
    for (int mi = 0; mi < 2; ++mi) {
        const Mesh& mesh = meshes[mi];
        for (const Case& c : cases) {
            std::vector<Vec3> fv;
            for (const DVec3& p : mesh.v) fv.push_back(ToFloat(c.centre + c.radius * p));
            std::vector<Triangle> tris;
            for (const auto& t : mesh.f) tris.push_back(Triangle{fv[t[0]], fv[t[1]], fv[t[2]]});
            auto intersect = [&](int f, bool twoSided, const Ray& ray, float& t) {
                return IntersectTriangle(tris[f], twoSided ? kTwoSided : 0, ray, t);
            };
            ExpectSealed(std::string(meshNames[mi]) + ", " + c.name,
                         ShootAtSeams(mesh, fv, intersect, c.distance, 3, rng));
        }
    }
}

// The same through BuildScene and IntersectPrimitive, the mesh at 1e5 and 1e6 in world
// coordinates: rebased, the local vertices keep the precision they have at the origin.
TEST(WatertightSphere, ThroughBuildSceneAtLargeCoordinates) {
    Rng rng(1202);
    const Mesh mesh = Icosphere(2);
    for (double at : {1e5, 1e6}) {
        SceneDesc desc;
        const DVec3 centre(at, -0.5 * at, 0.25 * at);
        for (const auto& t : mesh.f) {
            PolygonDesc p;
            for (int k : t) p.vertices.push_back(centre + 2.0 * mesh.v[k]);
            PrimDesc pd;
            pd.kind = PrimKind::kTriangle;
            pd.index = uint32_t(desc.polygons.size());
            desc.polygons.push_back(p);
            desc.prims.push_back(pd);
        }
        const Scene oneSided = BuildScene(desc, BuildOptions{TwoSided::kNone});
        const Scene twoSided = BuildScene(desc, BuildOptions{TwoSided::kAll});
        ASSERT_EQ(oneSided.triangles.size(), mesh.f.size());
        // The local float vertex of each mesh vertex, as BuildScene stored it.
        std::vector<Vec3> fv(mesh.v.size());
        for (size_t f = 0; f < mesh.f.size(); ++f) {
            const Triangle& tr = oneSided.triangles[oneSided.prims[f].index];
            const Vec3 v[3] = {tr.v0, tr.v1, tr.v2};
            for (int k = 0; k < 3; ++k) fv[mesh.f[f][k]] = v[k];
        }
        auto intersect = [&](int f, bool two, const Ray& ray, float& t) {
            return IntersectPrimitive(two ? twoSided : oneSided, uint32_t(f), ray, t);
        };
        ExpectSealed("BuildScene icosphere at " + std::to_string(int(at)),
                     ShootAtSeams(mesh, fv, intersect, 6.0, 3, rng));
    }
}

// ---------------------------------------------------------------------------------------------
// 6. The same scene translated and scaled in world coordinates, built by BuildScene (which
// rebases in double): the nearest hits agree.

SceneDesc RandomScene(Rng& rng) {
    SceneDesc desc;
    Material opaque, glass;
    glass.transmittance = 0.5f;
    desc.materials = {opaque, glass};
    auto Add = [&](PrimKind kind, uint32_t index) {
        PrimDesc pd;
        pd.kind = kind;
        pd.index = index;
        pd.material = rng.Chance(0.2) ? 1 : 0;
        desc.prims.push_back(pd);
    };
    for (int i = 0; i < 200; ++i) {
        const int kind = rng.Int(0, 3);
        const DVec3 c = rng.InBall();
        const double size = rng.LogUniform(0.03, 0.4);
        if (kind == 0) {
            desc.spheres.push_back(SphereDesc{c, (rng.Chance(0.15) ? -1 : 1) * size});
            Add(PrimKind::kSphere, uint32_t(desc.spheres.size() - 1));
        } else if (kind == 1) {
            PolygonDesc p;
            for (int k = 0; k < 3; ++k) p.vertices.push_back(c + size * rng.UnitVector());
            desc.polygons.push_back(p);
            Add(PrimKind::kTriangle, uint32_t(desc.polygons.size() - 1));
        } else if (kind == 2) {
            DVec3 u, w;
            Basis(rng.UnitVector(), u, w);
            PolygonDesc p;
            for (const glm::dvec2& q : RandomStarPolygon(rng, rng.Int(4, 10))) {
                p.vertices.push_back(c + size * (q.x * u + q.y * w));
            }
            desc.polygons.push_back(p);
            Add(PrimKind::kPolygon, uint32_t(desc.polygons.size() - 1));
        } else {
            ConeDesc cd;
            cd.base = c;
            cd.apex = c + size * rng.Uniform(0.5, 2.0) * rng.UnitVector();
            cd.baseRadius = size * rng.Uniform(0.1, 0.6);
            cd.apexRadius = rng.Chance(0.3) ? cd.baseRadius : size * rng.Uniform(0.0, 0.6);
            if (rng.Chance(0.15)) {
                cd.baseRadius = -cd.baseRadius;
                cd.apexRadius = -cd.apexRadius;
            }
            desc.cones.push_back(cd);
            Add(PrimKind::kCone, uint32_t(desc.cones.size() - 1));
        }
    }
    return desc;
}

SceneDesc Transformed(const SceneDesc& in, double s, const DVec3& T) {
    SceneDesc d = in;
    for (SphereDesc& x : d.spheres) {
        x.center = s * x.center + T;
        x.radius *= s;
    }
    for (ConeDesc& x : d.cones) {
        x.base = s * x.base + T;
        x.apex = s * x.apex + T;
        x.baseRadius *= s;
        x.apexRadius *= s;
    }
    for (PolygonDesc& p : d.polygons) {
        for (DVec3& v : p.vertices) v = s * v + T;
    }
    return d;
}

Hit NearestBruteForce(const Scene& scene, const Ray& ray) {
    Hit best;
    for (uint32_t id = 0; id < scene.NumPrims(); ++id) {
        float t;
        if (IntersectPrimitive(scene, id, ray, t) && Closer(t, int32_t(id), best)) {
            best.t = t;
            best.primId = int32_t(id);
        }
    }
    return best;
}

TEST(RobustScene, TranslatedAndScaledScenesAgree) {
    Rng rng(1303);
    const SceneDesc desc = RandomScene(rng);
    const Scene base = BuildScene(desc, BuildOptions{});
    struct WorldRay {
        DVec3 o, d;
    };
    std::vector<WorldRay> rays;
    for (int i = 0; i < 10000; ++i) {
        const DVec3 o = 2.0 * rng.InBall();
        DVec3 d = rng.UnitVector();
        if (rng.Chance(0.7)) {  // aimed near a random primitive's box
            const Aabb& b = base.primBounds[rng.Int(0, int(desc.prims.size()) - 1)];
            d = base.origin + DVec3(b.Center()) + 0.6 * DVec3(b.Extent()) * rng.InBall() - o;
        }
        rays.push_back({o, glm::normalize(d)});
    }
    auto Trace = [&](const Scene& scene, const WorldRay& w, double s, const DVec3& T) {
        const Ray ray = MakeRay(ToFloat(s * w.o + T - scene.origin), ToFloat(w.d));
        return NearestBruteForce(scene, ray);
    };
    std::vector<Hit> ref;
    long nHits = 0;
    for (const WorldRay& w : rays) {
        ref.push_back(Trace(base, w, 1.0, DVec3(0.0)));
        nHits += ref.back().Valid();
    }
    EXPECT_GT(nHits, 3000);
    struct Variant {
        const char* name;
        double s;
        DVec3 T;
    };
    const Variant variants[] = {
        {"translated 1e5", 1.0, DVec3(1e5, -1e5, 1e5)},
        {"translated 1e6", 1.0, DVec3(-1e6, 1e6, 3e6)},
        {"scaled 1e-3", 1e-3, DVec3(0.0)},
        {"scaled 1e3", 1e3, DVec3(0.0)},
        {"scaled 1e-3, translated 1e2", 1e-3, DVec3(1e2, 0.0, -1e2)},
    };
    for (const Variant& v : variants) {
        const Scene scene = BuildScene(Transformed(desc, v.s, v.T), BuildOptions{});
        EXPECT_NEAR(glm::length(scene.origin - (v.s * base.origin + v.T)),
                    0.0, 1e-12 * (glm::length(v.T) + v.s));
        long idDiffer = 0, tDiffer = 0;
        std::vector<std::string> examples;
        for (size_t i = 0; i < rays.size(); ++i) {
            const Hit h = Trace(scene, rays[i], v.s, v.T);
            const double scaleL = glm::length(rays[i].o - base.origin) + 2.0;
            if (h.primId != ref[i].primId) {
                ++idDiffer;
                if (examples.size() < 4) {
                    examples.push_back("ray " + std::to_string(i) + ": id " +
                                       std::to_string(h.primId) + " vs " +
                                       std::to_string(ref[i].primId));
                }
            } else if (h.Valid() && std::abs(h.t / v.s - ref[i].t) > kRelTol * scaleL) {
                ++tDiffer;
                if (examples.size() < 4) {
                    examples.push_back("ray " + std::to_string(i) + ": t/s " +
                                       std::to_string(h.t / v.s) + " vs " +
                                       std::to_string(ref[i].t));
                }
            }
        }
        std::printf("[ robust %-28s] %zu rays (%ld hit): %ld primitive ids differ, %ld t "
                    "differ by > %.0e L\n",
                    v.name, rays.size(), nHits, idDiffer, tDiffer, kRelTol);
        for (const std::string& e : examples) std::printf("    %s\n", e.c_str());
        EXPECT_LE(idDiffer, long(rays.size() / 1000)) << v.name;
        EXPECT_LE(tDiffer, long(rays.size() / 1000)) << v.name;
    }
}

}  // namespace
}  // namespace setmpi
