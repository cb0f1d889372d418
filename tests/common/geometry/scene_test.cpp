// Tests of BuildScene (src/common/geometry/scene.cpp): sidedness flags, degenerate primitives, the
// local frame and the bounds the accelerators rely on.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "support/double_reference.h"
#include "common/geometry/geometry.h"
#include "common/geometry/primitives.h"
#include "support/random_scenes.h"
#include "common/geometry/scene.h"
#include "common/geometry/scene_desc.h"

namespace setmpi {
namespace {

using testutil::Basis;
using testutil::Rng;

// Builds a SceneDesc primitive by primitive, in file order.
class DescBuilder {
public:
    DescBuilder() {
        Material glass;
        glass.transmittance = 0.4f;
        desc.materials = {Material{}, glass};
    }
    uint32_t Sphere(const DVec3& c, double r, uint32_t material = 0) {
        desc.spheres.push_back(SphereDesc{c, r});
        return Add(PrimKind::kSphere, desc.spheres.size() - 1, material);
    }
    uint32_t Cone(const DVec3& base, double rb, const DVec3& apex, double ra,
                  uint32_t material = 0) {
        desc.cones.push_back(ConeDesc{base, rb, apex, ra});
        return Add(PrimKind::kCone, desc.cones.size() - 1, material);
    }
    uint32_t Poly(std::vector<DVec3> v, uint32_t material = 0, std::vector<DVec3> normals = {}) {
        const PrimKind kind = v.size() == 3 ? PrimKind::kTriangle : PrimKind::kPolygon;
        desc.polygons.push_back(PolygonDesc{std::move(v), std::move(normals)});
        return Add(kind, desc.polygons.size() - 1, material);
    }
    SceneDesc desc;

private:
    uint32_t Add(PrimKind kind, size_t index, uint32_t material) {
        PrimDesc pd;
        pd.kind = kind;
        pd.index = uint32_t(index);
        pd.material = material;
        pd.line = int(desc.prims.size()) + 1;
        desc.prims.push_back(pd);
        return uint32_t(desc.prims.size() - 1);
    }
};

const std::vector<DVec3> kTri = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
const std::vector<DVec3> kQuad = {{0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};

TEST(BuildSceneFlags, TransmittersAreTwoSided) {
    DescBuilder b;
    const uint32_t s0 = b.Sphere({0, 0, 0}, 1), s1 = b.Sphere({3, 0, 0}, 1, 1);
    const uint32_t t0 = b.Poly(kTri), t1 = b.Poly(kTri, 1);
    const uint32_t p0 = b.Poly(kQuad), p1 = b.Poly(kQuad, 1);
    const uint32_t c0 = b.Cone({0, 0, 0}, 1, {0, 0, 1}, 1);
    const uint32_t c1 = b.Cone({0, 0, 0}, 1, {0, 0, 1}, 0.5, 1);
    const Scene scene = BuildScene(b.desc, BuildOptions{});
    for (uint32_t id : {s0, t0, p0, c0}) EXPECT_EQ(scene.prims[id].flags, 0) << id;
    for (uint32_t id : {s1, t1, p1, c1}) EXPECT_EQ(scene.prims[id].flags, kTwoSided) << id;
    EXPECT_EQ(scene.prims[s1].material, 1u);
    // An out-of-range material falls back to the first.
    b.desc.prims[p1].material = 99;
    EXPECT_EQ(BuildScene(b.desc, BuildOptions{}).prims[p1].material, 0u);
}

// --two-sided makes opaque back faces hits for eye and secondary rays only: a shadow ray
// passes through them (the SPD procedure), but a transmitter's back face stops it too.
TEST(BuildSceneFlags, ShadowRaysIgnoreOpaqueBackFacesEvenWhenTwoSided) {
    DescBuilder b;
    const uint32_t opaque = b.Poly(kTri), glass = b.Poly({{0, 0, 2}, {1, 0, 2}, {0, 1, 2}}, 1);
    const Scene scene = BuildScene(b.desc, BuildOptions{TwoSided::kAll});
    EXPECT_EQ(scene.prims[opaque].flags, kTwoSided | kOpaqueTwoSided);
    EXPECT_EQ(scene.prims[glass].flags, kTwoSided);
    // From below (z < 0 looking up), both triangles are seen from behind (their fronts face +z).
    // Points in the scene's local frame (rebased on the box centre).
    auto local = [&](double x, double y, double z) { return Vec3(DVec3(x, y, z) - scene.origin); };
    for (uint32_t id : {opaque, glass}) {
        const double z = id == opaque ? 0.0 : 2.0;
        Ray eye{local(0.2, 0.2, z - 1.0), Vec3(0, 0, 1), Interval{0.0f, kInf}};
        Ray shadow = eye;
        shadow.shadow = true;
        float t;
        EXPECT_TRUE(IntersectPrimitive(scene, id, eye, t)) << id;
        EXPECT_EQ(IntersectPrimitive(scene, id, shadow, t), id == glass) << id;
        // Front faces stop shadow rays as ever.
        Ray front{local(0.2, 0.2, z + 1.0), Vec3(0, 0, -1), Interval{0.0f, kInf}, true};
        EXPECT_TRUE(IntersectPrimitive(scene, id, front, t)) << id;
    }
}

TEST(BuildSceneFlags, NegativeRadiiMeanInsideVisible) {
    DescBuilder b;
    const uint32_t s = b.Sphere({0, 0, 0}, -2.5);
    const uint32_t both = b.Cone({0, 0, 0}, -1, {0, 0, 2}, -0.5);
    const uint32_t one = b.Cone({0, 0, 0}, -1, {0, 0, 2}, 0.5);
    const uint32_t glass = b.Sphere({5, 0, 0}, -1, 1);
    const Scene scene = BuildScene(b.desc, BuildOptions{});
    EXPECT_EQ(scene.prims[s].flags, kInsideVisible);
    EXPECT_EQ(scene.spheres[scene.prims[s].index].radius, 2.5f);
    EXPECT_EQ(scene.prims[both].flags, kInsideVisible);
    const Cone& cb = scene.cones[scene.prims[both].index];
    EXPECT_EQ(cb.baseRadius, 1.0f);
    EXPECT_EQ(cb.apexRadius, 0.5f);
    EXPECT_EQ(scene.prims[one].flags, 0) << "NFF.TXT: only both radii negative";
    EXPECT_EQ(scene.cones[scene.prims[one].index].baseRadius, 1.0f);
    EXPECT_EQ(scene.prims[glass].flags, kInsideVisible | kTwoSided);

    // As intersected: the inside-visible sphere is hit from inside, the opaque one is not.
    const Sphere& sp = scene.spheres[scene.prims[s].index];
    Ray ray;
    ray.origin = sp.center;
    ray.dir = Vec3(1, 0, 0);
    float t = 0;
    EXPECT_TRUE(IntersectPrimitive(scene, s, ray, t));
    EXPECT_NEAR(t, 2.5f, 1e-5f);
}

TEST(BuildSceneFlags, TwoSidedOption) {
    DescBuilder b;
    b.Sphere({0, 0, 0}, 1);
    const uint32_t tri = b.Poly(kTri);
    const uint32_t patchTri = b.Poly(kTri, 0, {{0, 0, 1}, {0, 0, 2}, {0, 0.1, 1}});
    b.Poly(kQuad);
    const uint32_t patchQuad = b.Poly(kQuad, 0, {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {0, 0, 1}});
    b.Cone({0, 0, 0}, 1, {0, 0, 1}, 0.5);
    const uint32_t glass = b.Poly(kQuad, 1);
    const Scene none = BuildScene(b.desc, BuildOptions{TwoSided::kNone});
    const Scene patches = BuildScene(b.desc, BuildOptions{TwoSided::kPatches});
    const Scene all = BuildScene(b.desc, BuildOptions{TwoSided::kAll});
    for (uint32_t id = 0; id < b.desc.prims.size(); ++id) {
        const bool isPatch = id == patchTri || id == patchQuad;
        EXPECT_EQ(bool(none.prims[id].flags & kTwoSided), id == glass) << id;
        EXPECT_EQ(bool(patches.prims[id].flags & kTwoSided), isPatch || id == glass) << id;
        EXPECT_TRUE(all.prims[id].flags & kTwoSided) << id;
    }
    // The patch normals are stored unit length, one per vertex.
    ASSERT_NE(none.normalOffset[patchTri], UINT32_MAX);
    EXPECT_EQ(none.normalOffset[tri], UINT32_MAX);
    const Vec3 n1 = none.vertexNormals[none.normalOffset[patchTri] + 1];
    EXPECT_NEAR(glm::length(n1), 1.0f, 1e-6f);
    EXPECT_NEAR(n1.z, 1.0f, 1e-6f);
    EXPECT_NEAR(glm::length(none.vertexNormals[none.normalOffset[patchTri] + 2]), 1.0f, 1e-6f);
}

// Zero-area and zero-size primitives: flagged, counted, left out of the bounds and the origin,
// and never hit however a ray is aimed at them.
TEST(BuildSceneDegenerate, FlaggedCountedAndNeverHit) {
    const DVec3 at(1e3, -2e3, 5e2);
    DescBuilder b;
    const uint32_t good = b.Sphere(at, 1);
    const uint32_t repeated =
        b.Poly({at + DVec3(0, 0, 3), at + DVec3(1, 0, 3), at + DVec3(1, 0, 3)});
    const uint32_t collinearTri = b.Poly({at, at + DVec3(1, 1, 1), at + DVec3(3, 3, 3)});
    const uint32_t collinear =
        b.Poly({at, at + DVec3(1, 2, 0), at + DVec3(2, 4, 0), at + DVec3(3, 6, 0)});
    const uint32_t flatCone = b.Cone(at + DVec3(0, 0, 5), 1, at + DVec3(0, 0, 5), 0.5);
    const uint32_t needle = b.Cone(at + DVec3(0, 0, 8), 0, at + DVec3(0, 0, 9), 0);
    const uint32_t point = b.Sphere(at + DVec3(0, 0, -4), 0);
    const uint32_t goodTri = b.Poly(kTri);
    const uint32_t degenerate[] = {repeated, collinearTri, collinear, flatCone, needle, point};
    for (TwoSided opt : {TwoSided::kNone, TwoSided::kAll}) {
        const Scene scene = BuildScene(b.desc, BuildOptions{opt});
        EXPECT_EQ(scene.nDegenerate, 6u);
        EXPECT_EQ(scene.NumPrims(), b.desc.prims.size());
        for (uint32_t id : degenerate) {
            EXPECT_TRUE(scene.prims[id].flags & kDegenerate) << id;
            EXPECT_TRUE(scene.primBounds[id].Empty()) << id;
        }
        EXPECT_FALSE(scene.prims[good].flags & kDegenerate);
        EXPECT_FALSE(scene.prims[goodTri].flags & kDegenerate);
        // The box is that of the two good primitives only.
        const DVec3 lo = glm::min(at - DVec3(1.0), DVec3(0.0));
        const DVec3 hi = glm::max(at + DVec3(1.0), DVec3(1, 1, 0));
        EXPECT_NEAR(glm::length(scene.origin - 0.5 * (lo + hi)), 0.0, 1e-9);

        // Rays through the points where each degenerate primitive is, from many directions.
        Rng rng(7);
        const std::vector<std::pair<uint32_t, DVec3>> aims = {
            {repeated, at + DVec3(0.5, 0, 3)}, {repeated, at + DVec3(0, 0, 3)},
            {collinearTri, at + DVec3(2, 2, 2)}, {collinear, at + DVec3(1.5, 3, 0)},
            {flatCone, at + DVec3(0.9, 0, 5)}, {flatCone, at + DVec3(0.3, 0.2, 5)},
            {needle, at + DVec3(0, 0, 8.5)}, {point, at + DVec3(0, 0, -4)}};
        for (const auto& [id, p] : aims) {
            int hits = 0;
            std::string example;
            for (int k = 0; k < 200; ++k) {
                const DVec3 d = rng.UnitVector();
                Ray ray;
                ray.origin = ref::ToFloat(p - 2.0 * d - scene.origin);
                ray.dir = ref::ToFloat(glm::normalize(p - scene.origin - DVec3(ray.origin)));
                float t = -1.0f;
                if (IntersectPrimitive(scene, id, ray, t) && hits++ == 0) {
                    char buf[200];
                    std::snprintf(buf, sizeof buf, "origin (%a, %a, %a) dir (%a, %a, %a) t %a",
                                  ray.origin.x, ray.origin.y, ray.origin.z, ray.dir.x,
                                  ray.dir.y, ray.dir.z, t);
                    example = buf;
                }
            }
            EXPECT_EQ(hits, 0) << "degenerate primitive " << id << " hit by " << hits
                               << " of 200 rays aimed at it, e.g. " << example;
        }
    }
}

// The degenerate zero-radius sphere on its own: a ray exactly through its centre is the one
// way IntersectSphere can "hit" it (disc = 0), so IntersectPrimitive must check the flag.
TEST(BuildSceneDegenerate, ZeroRadiusSphereThroughItsCentre) {
    DescBuilder b;
    b.Sphere({0, 0, 0}, 1);
    const uint32_t point = b.Sphere({0, 0, 5}, 0);
    const Scene scene = BuildScene(b.desc, BuildOptions{});
    ASSERT_TRUE(scene.prims[point].flags & kDegenerate);
    Ray ray;
    ray.origin = Vec3(DVec3(0, 0, 2) - scene.origin);
    ray.dir = Vec3(0, 0, 1);
    float t = -1.0f;
    EXPECT_FALSE(IntersectPrimitive(scene, point, ray, t)) << "hit at t = " << t;
}

// Sample points of a primitive's surface, in world coordinates.
std::vector<DVec3> SurfaceSamples(const SceneDesc& desc, const PrimDesc& pd, Rng& rng, int n) {
    std::vector<DVec3> pts;
    switch (pd.kind) {
        case PrimKind::kSphere: {
            const SphereDesc& s = desc.spheres[pd.index];
            for (int i = 0; i < n; ++i) {
                pts.push_back(s.center + std::abs(s.radius) * rng.UnitVector());
            }
            // The extreme points, where the box is tight.
            for (int a = 0; a < 3; ++a) {
                DVec3 e(0.0);
                e[a] = std::abs(s.radius);
                pts.push_back(s.center + e);
                pts.push_back(s.center - e);
            }
            break;
        }
        case PrimKind::kTriangle:
        case PrimKind::kPolygon: {
            const std::vector<DVec3>& v = desc.polygons[pd.index].vertices;
            for (const DVec3& p : v) pts.push_back(p);
            for (int i = 0; i < n; ++i) {
                // Points on the edges, and inside the fan triangles (star-shaped test polygons
                // about their centroid).
                const size_t k = size_t(rng.Uniform(0, double(v.size()) - 1e-9));
                const DVec3 a = v[k], bb = v[(k + 1) % v.size()];
                pts.push_back(a + rng.Uniform(0, 1) * (bb - a));
                if (v.size() == 3) {
                    double u = rng.Uniform(0, 1), w = rng.Uniform(0, 1);
                    if (u + w > 1) u = 1 - u, w = 1 - w;
                    pts.push_back(v[0] + u * (v[1] - v[0]) + w * (v[2] - v[0]));
                }
            }
            break;
        }
        case PrimKind::kCone: {
            const ConeDesc& c = desc.cones[pd.index];
            const DVec3 axis = c.apex - c.base;
            DVec3 u, w;
            Basis(glm::normalize(axis), u, w);
            for (int i = 0; i < n; ++i) {
                const double s = i < n / 4 ? 0.0 : (i < n / 2 ? 1.0 : rng.Uniform(0, 1));
                const double r = std::abs(c.baseRadius) +
                                 s * (std::abs(c.apexRadius) - std::abs(c.baseRadius));
                const double phi = rng.Uniform(0, 2 * M_PI);
                pts.push_back(c.base + s * axis + r * (std::cos(phi) * u + std::sin(phi) * w));
            }
            break;
        }
    }
    return pts;
}

SceneDesc RandomSceneDesc(Rng& rng, const DVec3& at, double scale) {
    DescBuilder b;
    auto P = [&](const DVec3& p) { return at + scale * p; };
    for (int i = 0; i < 120; ++i) {
        const DVec3 c(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1));
        const double size = rng.Uniform(0.02, 0.3);
        switch (i % 4) {
            case 0:
                b.Sphere(P(c), scale * size * (rng.Chance(0.2) ? -1 : 1));
                break;
            case 1:
                b.Poly({P(c + size * rng.UnitVector()), P(c + size * rng.UnitVector()),
                        P(c + size * rng.UnitVector())});
                break;
            case 2: {
                DVec3 u, w;
                Basis(rng.UnitVector(), u, w);
                std::vector<DVec3> v;
                const int n = 4 + i % 7;
                for (int k = 0; k < n; ++k) {
                    const double a = 2 * M_PI * (k + rng.Uniform(0.1, 0.9)) / n;
                    const double r = size * rng.Uniform(0.3, 1.0);
                    v.push_back(P(c + r * (std::cos(a) * u + std::sin(a) * w)));
                }
                b.Poly(v);
                break;
            }
            default: {
                const DVec3 apex = c + size * rng.Uniform(0.5, 2) * rng.UnitVector();
                const double rb = size * rng.Uniform(0.1, 0.8);
                const double ra = rng.Chance(0.3) ? rb : size * rng.Uniform(0, 0.8);
                b.Cone(P(c), scale * rb, P(apex), scale * ra);
            }
        }
    }
    return b.desc;
}

// Every sampled surface point, rounded to the local float frame, lies in its primitive's box,
// and every box in the scene's; so do the float hit points of rays starting near the
// primitive (the boxes are widened for that rounding).
TEST(BuildSceneBounds, PrimBoundsContainSurfacePointsAndHitPoints) {
    Rng rng(11);
    struct Case {
        DVec3 at;
        double scale;
    };
    const Case cases[] = {{DVec3(0.0), 1.0},     {DVec3(1e5, -1e5, 3e4), 1.0},
                          {DVec3(-1e6, 2e6, 1e6), 1.0}, {DVec3(0.0), 1e-3},
                          {DVec3(5.0, 0, 0), 1e3}};
    for (const Case& c : cases) {
        const SceneDesc desc = RandomSceneDesc(rng, c.at, c.scale);
        const Scene scene = BuildScene(desc, BuildOptions{});
        EXPECT_EQ(scene.nDegenerate, 0u);
        long samples = 0, outside = 0, hitPoints = 0, hitsOutside = 0;
        for (uint32_t id = 0; id < desc.prims.size(); ++id) {
            const Aabb& box = scene.primBounds[id];
            ASSERT_FALSE(box.Empty()) << id;
            EXPECT_TRUE(scene.bounds.Contains(box.lo) && scene.bounds.Contains(box.hi)) << id;
            EXPECT_TRUE(scene.primBounds[id].Contains(box.Center()));
            for (const DVec3& p : SurfaceSamples(desc, desc.prims[id], rng, 64)) {
                const Vec3 local = ref::ToFloat(p - scene.origin);
                ++samples;
                if (!box.Contains(local)) {
                    ++outside;
                    ADD_FAILURE() << "prim " << id << " sample outside its box";
                }
            }
            // Rays from near the primitive (within its own size) aimed at its samples.
            const Vec3 ext = box.Extent();
            const double size = std::max({ext.x, ext.y, ext.z});
            for (const DVec3& p : SurfaceSamples(desc, desc.prims[id], rng, 16)) {
                const DVec3 d = rng.UnitVector();
                for (double side : {1.0, -1.0}) {  // both sides, for one-sided primitives
                    Ray ray;
                    ray.origin = ref::ToFloat(p - scene.origin - side * size * d);
                    ray.dir = ref::ToFloat(glm::normalize(p - scene.origin - DVec3(ray.origin)));
                    float t;
                    if (!IntersectPrimitive(scene, id, ray, t)) continue;
                    ++hitPoints;
                    const Vec3 hp = ray.origin + t * ray.dir;
                    if (!box.Contains(hp)) ++hitsOutside;
                }
            }
        }
        std::printf("[ bounds at %.0e scale %.0e ] %ld surface samples, %ld outside; %ld float "
                    "hit points, %ld outside\n",
                    glm::length(c.at), c.scale, samples, outside, hitPoints, hitsOutside);
        EXPECT_EQ(outside, 0);
        EXPECT_GT(hitPoints, 1000);
        EXPECT_EQ(hitsOutside, 0);
    }
}

// The local origin is the centre of the world box of the (non-degenerate) primitives, in
// double; local coordinates are world minus origin, rounded once.
TEST(BuildSceneFrame, OriginIsTheBoxCentreAndCoordinatesAreRebased) {
    const DVec3 at(1e6 + 0.25, -3e6 + 0.5, 7e5);
    DescBuilder b;
    const uint32_t s = b.Sphere(at + DVec3(1, 2, 3), 0.5);
    const uint32_t t = b.Poly({at + DVec3(-4, 0, 0), at + DVec3(-3, 0, 0), at + DVec3(-4, 1, -2)});
    // An open cylinder along z: its box is the two rim discs'.
    const uint32_t c = b.Cone(at + DVec3(5, 5, -1), 2, at + DVec3(5, 5, 1), 2);
    b.desc.lights.push_back(LightDesc{at + DVec3(0, 0, 100), Vec3(1), false});
    const Scene scene = BuildScene(b.desc, BuildOptions{});
    const DVec3 lo = at + DVec3(-4, 0, -2), hi = at + DVec3(7, 7, 3.5);
    EXPECT_EQ(scene.origin, 0.5 * (lo + hi));
    const Sphere& sp = scene.spheres[scene.prims[s].index];
    EXPECT_EQ(sp.center, Vec3(at + DVec3(1, 2, 3) - scene.origin));
    const Triangle& tr = scene.triangles[scene.prims[t].index];
    EXPECT_EQ(tr.v2, Vec3(at + DVec3(-4, 1, -2) - scene.origin));
    const Cone& cn = scene.cones[scene.prims[c].index];
    EXPECT_EQ(cn.axis, Vec3(0, 0, 1));
    EXPECT_EQ(cn.height, 2.0f);
    ASSERT_EQ(scene.lights.size(), 1u);
    EXPECT_EQ(scene.lights[0].position, Vec3(at + DVec3(0, 0, 100) - scene.origin));
    // The boxes, widened a little, are tight to within that widening.
    const Aabb& cb = scene.primBounds[c];
    const Vec3 clo(at + DVec3(3, 3, -1) - scene.origin), chi(at + DVec3(7, 7, 1) - scene.origin);
    for (int a = 0; a < 3; ++a) {
        EXPECT_LE(cb.lo[a], clo[a]);
        EXPECT_GE(cb.hi[a], chi[a]);
        EXPECT_NEAR(cb.lo[a], clo[a], 1e-4);
        EXPECT_NEAR(cb.hi[a], chi[a], 1e-4);
    }
    EXPECT_EQ(scene.CountKind(PrimKind::kSphere), 1u);
    EXPECT_EQ(scene.CountKind(PrimKind::kTriangle), 1u);
    EXPECT_EQ(scene.CountKind(PrimKind::kCone), 1u);
    EXPECT_EQ(scene.CountKind(PrimKind::kPolygon), 0u);
}

// Polygon normals follow the winding (NFF.TXT: CCW seen from the front), for concave
// outlines too, whatever the angle at the first vertex; the dropped axis is the normal's
// largest; planeD puts the vertices on the plane.
TEST(BuildSceneFrame, PolygonNormalFromWinding) {
    DescBuilder b;
    const uint32_t ccw = b.Poly(kQuad);
    const uint32_t cw = b.Poly({kQuad[3], kQuad[2], kQuad[1], kQuad[0]});
    // An L whose first vertex is the reflex corner.
    const uint32_t lReflex =
        b.Poly({{1, 1, 0}, {1, 2, 0}, {0, 2, 0}, {0, 0, 0}, {2, 0, 0}, {2, 1, 0}});
    const uint32_t yz = b.Poly({{3, 0, 0}, {3, 1, 0}, {3, 1, 1}, {3, 0, 1}});
    const uint32_t tilted = b.Poly({{0, 0, 0}, {1, 0, 0.2}, {1, 1, 0.4}, {0, 1, 0.2}});
    const Scene scene = BuildScene(b.desc, BuildOptions{});
    auto Poly = [&](uint32_t id) { return scene.polygons[scene.prims[id].index]; };
    EXPECT_EQ(Poly(ccw).normal, Vec3(0, 0, 1));
    EXPECT_EQ(Poly(ccw).dropAxis, 2);
    EXPECT_EQ(Poly(cw).normal, Vec3(0, 0, -1));
    EXPECT_EQ(Poly(lReflex).normal, Vec3(0, 0, 1));
    EXPECT_EQ(Poly(yz).normal, Vec3(1, 0, 0));
    EXPECT_EQ(Poly(yz).dropAxis, 0);
    const Vec3 nt = Poly(tilted).normal;
    EXPECT_NEAR(glm::length(nt), 1.0f, 1e-6f);
    EXPECT_NEAR(nt.x, -0.2f / std::sqrt(1.08f), 1e-6f);
    for (uint32_t id : {ccw, cw, lReflex, yz, tilted}) {
        const Polygon& p = Poly(id);
        EXPECT_EQ(p.nVertices, b.desc.polygons[b.desc.prims[id].index].vertices.size());
        for (uint32_t k = 0; k < p.nVertices; ++k) {
            EXPECT_NEAR(glm::dot(p.normal, scene.polygonVertices[p.firstVertex + k]), p.planeD,
                        1e-5f)
                << id;
        }
    }
    // As intersected: seen from +z the CCW square is a hit, the CW one is not.
    Ray ray;
    ray.origin = Vec3(DVec3(0.5, 0.5, 5) - scene.origin);
    ray.dir = Vec3(0, 0, -1);
    float t;
    EXPECT_TRUE(IntersectPrimitive(scene, ccw, ray, t));
    EXPECT_FALSE(IntersectPrimitive(scene, cw, ray, t));
    ray.origin = Vec3(DVec3(0.5, 0.5, -5) - scene.origin);
    ray.dir = Vec3(0, 0, 1);
    EXPECT_TRUE(IntersectPrimitive(scene, cw, ray, t));
    EXPECT_FALSE(IntersectPrimitive(scene, ccw, ray, t));
}

}  // namespace
}  // namespace setmpi
