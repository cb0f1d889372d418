// The markings of chapter 6 (set/marks.h) against independent computations: a mark that
// drops a sphere must face a line that passes farther than r from its centre (in double),
// and a mark that drops any primitive must face a ray the primitive's own test misses.
#include <gtest/gtest.h>

#include <cmath>

#include "common/geometry/primitives.h"
#include "support/random_scenes.h"
#include "common/set/extent_pieces.h"
#include "common/set/marks.h"
#include "common/set/tracer.h"

namespace setmpi {
namespace {

using testutil::RandomRayOptions;
using testutil::RandomRays;
using testutil::RandomScene;
using testutil::RandomSceneOptions;

double LineDistance(const glm::dvec3& o, const glm::dvec3& d, const glm::dvec3& c) {
    const glm::dvec3 u = glm::normalize(d);
    const glm::dvec3 w = c - o;
    return glm::length(w - glm::dot(w, u) * u);
}

// Every drop is justified: for each random ray and every primitive whose extent the ray
// enters, a drop by the marks implies the primitive's test misses, and for spheres that the
// line passes beyond r. Some drops must happen, or the test proves nothing.
TEST(SetMarks, DropsOnlyWhatTheTestMisses) {
    for (uint64_t seed : {1, 2, 3}) {
        RandomSceneOptions so;
        so.nPrims = 300;
        so.seed = seed;
        const Scene scene = RandomScene(so);
        const SetStructure set(scene, SetOptions{});
        const SetMarks marks(scene, kMarkSphere | kMarkPlane);
        RandomRayOptions ro;
        ro.seed = seed;
        const std::vector<Ray> rays = RandomRays(scene, 3000, ro);
        size_t drops = 0, sphereDrops = 0;
        for (const Ray& r : rays) {
            const Vec3 inv = 1.0f / r.dir;
            for (uint32_t id : set.InsertedIds()) {
                float t0, t1;
                if (!IntersectBox(set.Extents()[id], r.origin, inv, r.t, t0, t1)) continue;
                if (!marks.ProvesMiss(id, r.origin, r.dir, t0, set.Extents()[id], set.Scale())) {
                    continue;
                }
                ++drops;
                float t;
                ASSERT_FALSE(IntersectPrimitive(scene, id, r, t)) << "primitive " << id;
                const PrimRef& p = scene.prims[id];
                if (p.kind == PrimKind::kSphere) {
                    ++sphereDrops;
                    const Sphere& s = scene.spheres[p.index];
                    ASSERT_GT(LineDistance(glm::dvec3(r.origin), glm::dvec3(r.dir),
                                           glm::dvec3(s.center)),
                              double(s.radius));
                }
            }
        }
        EXPECT_GT(drops, 100u);
        EXPECT_GT(sphereDrops, 10u);
    }
}

// Lemma 11's counterexample: the line stays outside r on all three central slices, yet passes
// 0.9975 r from the centre. The corrected mark must not drop it.
TEST(SetMarks, Lemma11CounterexampleIsNotDropped) {
    Scene scene;
    scene.spheres.push_back(Sphere{Vec3(0.0f), 1.0f});
    scene.prims.push_back(PrimRef{PrimKind::kSphere, 0, 0, 0});  // kind, flags, index, material
    scene.primBounds.push_back(Aabb{Vec3(-1.0f), Vec3(1.0f)});
    scene.bounds = scene.primBounds[0];
    scene.materials.resize(1);
    const glm::dvec3 a(0.909, 0.997, -1.0), b(0.984, -0.288, 1.0);
    const Vec3 d = Vec3(glm::normalize(b - a));
    const Vec3 o = Vec3(a) - 2.0f * d;
    const SetMarks marks(scene, kMarkSphere);
    const Aabb extent{Vec3(-1.0001f), Vec3(1.0001f)};
    EXPECT_FALSE(marks.ProvesMiss(0, o, d, 2.0f, extent, 2.0f));
    Ray ray{o, d, Interval{0.0f, kInf}};
    float t;
    EXPECT_TRUE(IntersectPrimitive(scene, 0, ray, t));
}

// The new marking's pieces hold the whole primitive: points of every planar primitive (its
// vertices, edge points and interior points, in double) lie in one of its pieces, and the
// pieces lie in the extent. Slanted primitives must get fewer than all 27 boxes, or the
// marking would change nothing.
TEST(SetMarks, NewMarkingPiecesCoverThePrimitive) {
    RandomSceneOptions so;
    so.nPrims = 400;
    so.seed = 5;
    so.kinds = testutil::KindWeights{0, 1, 1, 0, 0};
    const Scene scene = RandomScene(so);
    const SetStructure set(scene, SetOptions{});
    const std::vector<ExtentPiece> pieces = ExtentPieces(set, true);
    std::vector<std::vector<Aabb>> byId(scene.NumPrims());
    for (const ExtentPiece& p : pieces) byId[p.id].push_back(p.box);
    testutil::Rng rng(9);
    size_t split = 0, uncovered = 0;
    for (uint32_t id : set.InsertedIds()) {
        const PrimRef& ref = scene.prims[id];
        std::vector<glm::dvec3> v;
        if (ref.kind == PrimKind::kTriangle) {
            const Triangle& t = scene.triangles[ref.index];
            v = {glm::dvec3(t.v0), glm::dvec3(t.v1), glm::dvec3(t.v2)};
        } else if (ref.kind == PrimKind::kPolygon) {
            const Polygon& poly = scene.polygons[ref.index];
            for (uint32_t i = 0; i < poly.nVertices; ++i) {
                v.emplace_back(scene.polygonVertices[poly.firstVertex + i]);
            }
        } else {
            EXPECT_EQ(byId[id].size(), 1u);
            continue;
        }
        if (byId[id].size() > 1) ++split;
        for (const Aabb& b : byId[id]) {
            const Aabb& x = set.Extents()[id];
            EXPECT_TRUE(b.lo.x >= x.lo.x && b.lo.y >= x.lo.y && b.lo.z >= x.lo.z &&
                        b.hi.x <= x.hi.x && b.hi.y <= x.hi.y && b.hi.z <= x.hi.z);
        }
        // Points of the fan triangles (v0, v_i, v_i+1): a convex polygon's own points.
        for (size_t i = 1; i + 1 < v.size(); ++i) {
            for (int s = 0; s < 40; ++s) {
                double a = rng.Uniform(), b = rng.Uniform();
                if (s == 0) a = b = 0.0;  // the vertices and edges too
                if (s == 1) { a = 1.0; b = 0.0; }
                if (s == 2) { a = 0.0; b = 1.0; }
                if (a + b > 1.0) { a = 1.0 - a; b = 1.0 - b; }
                const glm::dvec3 p = v[0] + a * (v[i] - v[0]) + b * (v[i + 1] - v[0]);
                bool inside = false;
                for (const Aabb& box : byId[id]) {
                    inside = inside || (p.x >= box.lo.x && p.x <= box.hi.x && p.y >= box.lo.y &&
                                        p.y <= box.hi.y && p.z >= box.lo.z && p.z <= box.hi.z);
                }
                if (!inside) ++uncovered;
            }
        }
    }
    EXPECT_EQ(uncovered, 0u);
    EXPECT_GT(split, 20u);
}

// With --marking sphere every sphere has its three central slices (6.2): an entry at its
// centre on each axis, marked central, with its cube's section; without it, none.
TEST(SetMarks, SpheresGetCentralSlices) {
    RandomSceneOptions so;
    so.nPrims = 60;
    so.seed = 8;
    const Scene scene = RandomScene(so);
    for (uint8_t marking : {uint8_t(0), uint8_t(kMarkSphere)}) {
        SetOptions o;
        o.walk = SetWalk::kSlices;
        o.marking = marking;
        const SetStructure set(scene, o);
        size_t central = 0, spheres = 0;
        for (uint32_t id : set.InsertedIds()) {
            if (scene.prims[id].kind != PrimKind::kSphere) continue;
            ++spheres;
            const Sphere& sp = scene.spheres[scene.prims[id].index];
            const Aabb x = set.ExtentOf(id);
            for (int a = 0; a < 3; ++a) {
                const auto& pos = set.Positions(a);
                const auto it = std::lower_bound(pos.begin(), pos.end(), sp.center[a]);
                bool found = false;
                if (it != pos.end() && *it == sp.center[a]) {
                    for (const SliceEntry& e : set.GetSlice(a, uint32_t(it - pos.begin())).entries) {
                        if (e.primId == id && (e.marks & kEntryCentral)) {
                            found = true;
                            EXPECT_EQ(e.u0, x.lo[AxisU(a)]);
                            EXPECT_EQ(e.v1, x.hi[AxisV(a)]);
                        }
                    }
                }
                central += found;
            }
        }
        ASSERT_GT(spheres, 5u);
        EXPECT_EQ(central, marking ? 3 * spheres : 0u);
    }
}

TEST(SetMarks, ParsesItsNames) {
    uint8_t m = 99;
    EXPECT_TRUE(ParseMarking("cubical", m));
    EXPECT_EQ(m, 0);
    EXPECT_TRUE(ParseMarking("plane,sphere", m));
    EXPECT_EQ(m, kMarkSphere | kMarkPlane);
    EXPECT_EQ(MarkingName(m), "sphere,plane");
    EXPECT_TRUE(ParseMarking("all", m));
    EXPECT_EQ(m, kMarkAll);
    EXPECT_TRUE(ParseMarking("new", m));
    EXPECT_EQ(m, kMarkNew);
    EXPECT_FALSE(ParseMarking("spheres", m));
    EXPECT_FALSE(ParseMarking("", m));
}

}  // namespace
}  // namespace setmpi
