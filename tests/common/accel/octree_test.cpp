// The octree against the brute-force tracer: identical nearest hits (id and bit-identical t)
// and any-hit answers on random scenes of every primitive kind and on the small SPD scenes, for
// heights 0..12 and buckets 0..16, with rays that start inside the box, on split planes and
// primitive-box faces, run parallel to the axes or carry negative-zero components.
#include "common/accel/octree.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "common/accel/classical.h"
#include "common/util/errors.h"
#include "support/random_scenes.h"
#include "common/scene/loaders.h"

namespace setmpi {
namespace {

using testutil::CompareHits;
using testutil::DescribeRay;
using testutil::KindWeights;
using testutil::Layout;
using testutil::RandomRayOptions;
using testutil::RandomSceneOptions;

std::string Label(const OctreeOptions& o) {
    return "height " + std::to_string(o.maxHeight) + " bucket " + std::to_string(o.bucketSize);
}

// The octree's split values on one axis down to `levels` levels, by the build's arithmetic.
void SplitValues(float lo, float hi, int levels, std::vector<float>& out) {
    if (levels == 0) return;
    const float m = 0.5f * (lo + hi);
    out.push_back(m);
    SplitValues(lo, m, levels - 1, out);
    SplitValues(m, hi, levels - 1, out);
}

std::array<std::vector<float>, 3> OctreePlanes(const Scene& scene, int levels) {
    std::array<std::vector<float>, 3> planes;
    const Aabb root = OctreeRootBox(scene.bounds);
    if (root.Empty()) return planes;
    for (int a = 0; a < 3; ++a) {
        planes[a].push_back(root.lo[a]);
        planes[a].push_back(root.hi[a]);
        SplitValues(root.lo[a], root.hi[a], levels, planes[a]);
    }
    return planes;
}

void CheckStats(const Octree& octree, const Scene& scene, const OctreeOptions& o) {
    const OctreeStats& s = octree.Stats();
    const size_t nLive = scene.NumPrims() - scene.nDegenerate;
    if (nLive == 0) {
        EXPECT_EQ(s.nodes, 0u);
        return;
    }
    const size_t internal = s.nodes - s.leaves;
    EXPECT_EQ(s.nodes, 1 + 8 * internal);
    EXPECT_LE(s.maxDepth, o.maxHeight);
    EXPECT_GE(s.refs, nLive);  // every object lies in the root, so in some leaf
    EXPECT_LE(s.emptyLeaves, s.leaves);
    EXPECT_EQ(octree.Bytes(), s.nodes * 8 + s.refs * 4);
    // The closed form bounds the bytes; with a limit the answer is exact or over the limit.
    EXPECT_LE(octree.Bytes(), EstimateOctreeBytes(scene, o)) << Label(o);
    EXPECT_EQ(EstimateOctreeBytes(scene, o, octree.Bytes()), octree.Bytes());
    if (octree.Bytes() > 0) {
        EXPECT_GT(EstimateOctreeBytes(scene, o, octree.Bytes() - 1), octree.Bytes() - 1);
    }
    if (o.maxHeight == 0) {
        EXPECT_EQ(s.nodes, 1u);
        EXPECT_EQ(s.refs, nLive);
    }
}

// Traces `rays` with the brute force and with an octree per option set, and expects identical
// nearest hits and any-hit answers, consistent counters and a bounded memory estimate.
void ExpectMatchesBruteForce(const Scene& scene, const std::vector<Ray>& rays,
                             const std::vector<OctreeOptions>& configs, const std::string& what) {
    SCOPED_TRACE(what);
    const Classical reference(scene);
    TraceContext refCtx(scene.NumPrims());
    const std::vector<Hit> expected = testutil::TraceNearest(reference, rays, refCtx);
    const std::vector<char> expectedOccluded = testutil::TraceOccluded(reference, rays, refCtx);
    for (size_t i = 0; i < rays.size(); ++i) {
        ASSERT_EQ(bool(expectedOccluded[i]), expected[i].Valid()) << DescribeRay(rays[i]);
    }

    for (const OctreeOptions& o : configs) {
        SCOPED_TRACE(Label(o));
        const Octree octree(scene, o);
        CheckStats(octree, scene, o);
        const Aabb& root = octree.Root();

        TraceContext ctx(scene.NumPrims());
        std::vector<Hit> hits(rays.size());
        size_t nBadSteps = 0;
        for (size_t i = 0; i < rays.size(); ++i) {
            const Ray& r = rays[i];
            const TraceCounters before = ctx.counters;
            hits[i] = octree.Intersect(r, ctx);
            const uint64_t steps = ctx.counters.steps - before.steps;
            const uint64_t tests = ctx.counters.attempted - before.attempted;
            // + 0.0f turns -0 into +0: IntersectBox misses a ray lying in a box face when the
            // zero direction component is -0 ((lo - o) * -inf = NaN on the face, -inf beyond).
            float t0, t1;
            const bool boxHit = !root.Empty() && IntersectBox(root, r.origin,
                                                              1.0f / (r.dir + 0.0f), r.t, t0, t1);
            // A hit needs a leaf; a ray missing the (conservative) root box visits none;
            // a ray well inside the box visits at least one.
            const bool bad = (hits[i].Valid() && steps == 0) ||
                             (!boxHit && (steps != 0 || tests != 0)) ||
                             (boxHit && t1 - t0 > 1e-3f * (std::abs(t0) + 1.0f) && steps == 0) ||
                             (steps == 0 && tests != 0);
            if (bad && nBadSteps++ < 3) {
                ADD_FAILURE() << "steps " << steps << " tests " << tests << " for "
                              << DescribeRay(r);
            }
        }
        EXPECT_EQ(CompareHits(rays, expected, hits), "");
        EXPECT_EQ(ctx.counters.rays, rays.size());
        EXPECT_LE(ctx.counters.testHits, ctx.counters.attempted);
        if (o.maxHeight == 0) {
            EXPECT_EQ(ctx.counters.avoided, 0u);
        }

        TraceContext occCtx(scene.NumPrims());
        const std::vector<char> occluded = testutil::TraceOccluded(octree, rays, occCtx);
        size_t nBad = 0;
        for (size_t i = 0; i < rays.size(); ++i) {
            if (occluded[i] != expectedOccluded[i] && nBad++ < 3) {
                ADD_FAILURE() << "Occluded " << int(occluded[i]) << " for "
                              << DescribeRay(rays[i]);
            }
        }
        EXPECT_EQ(occCtx.counters.rays, rays.size());
        EXPECT_LE(occCtx.counters.testHits, rays.size());
    }
}

const std::vector<OctreeOptions>& Configs() {
    static const std::vector<OctreeOptions> configs = {
        {0, 8}, {1, 2}, {2, 0}, {3, 3}, {5, 5}, {8, 2}, {8, 8}, {9, 4}, {6, 16},
    };
    return configs;
}

struct KindCase {
    const char* name;
    KindWeights weights;
};

std::vector<KindCase> Kinds() {
    KindWeights concave{0, 0, 0, 1, 0};
    return {{"spheres", KindWeights::Only(PrimKind::kSphere)},
            {"triangles", KindWeights::Only(PrimKind::kTriangle)},
            {"polygons", KindWeights::Only(PrimKind::kPolygon)},
            {"concave", concave},
            {"cones", KindWeights::Only(PrimKind::kCone)},
            {"mixed", KindWeights{}}};
}

// About 190k rays over 60 scenes, each traced by the brute force and by 9 octrees.
TEST(OctreeTest, MatchesBruteForceOnRandomScenes) {
    const struct {
        size_t nPrims;
        size_t nRays;
    } sizes[] = {{1, 3000}, {7, 4000}, {60, 4000}, {500, 3000}, {3000, 1000}};
    uint64_t seed = 1000;
    for (const KindCase& kind : Kinds()) {
        for (Layout layout : {Layout::kSpread, Layout::kClustered}) {
            for (const auto& size : sizes) {
                RandomSceneOptions so;
                so.nPrims = size.nPrims;
                so.seed = ++seed;
                so.kinds = kind.weights;
                so.layout = layout;
                if (std::string(kind.name) == "mixed") {
                    so.center = DVec3(1e6, -2.5e5, 3e5);  // far from the origin: rebasing
                    so.degenerateFraction = 0.1;
                }
                if (layout == Layout::kClustered) so.maxSize = 0.03;
                const Scene scene = testutil::RandomScene(so);
                RandomRayOptions ro;
                ro.seed = seed;
                ro.planes = OctreePlanes(scene, 4);
                const std::vector<Ray> rays = testutil::RandomRays(scene, size.nRays, ro);
                ExpectMatchesBruteForce(scene, rays, Configs(),
                                        std::string(kind.name) +
                                            (layout == Layout::kSpread ? " spread" : " clustered") +
                                            " n=" + std::to_string(size.nPrims) +
                                            " seed=" + std::to_string(seed));
                if (HasFatalFailure()) return;
            }
        }
    }
}

// Primary rays (64 x 64 pixel centres) and random rays on the vendored small SPD scenes.
TEST(OctreeTest, MatchesBruteForceOnSmallSpdScenes) {
    for (const char* name : {"balls", "gears", "mount", "rings", "teapot", "tetra", "tree"}) {
        for (const char* size : {"_1", "_2"}) {
            const std::string path =
                std::string(SET_SOURCE_DIR) + "/tests/data/" + name + size + ".nff";
            const Scene scene = BuildScene(LoadNff(path), BuildOptions{});
            std::vector<Ray> rays = testutil::PrimaryRays(scene, 64, 64);
            RandomRayOptions ro;
            ro.seed = 77;
            ro.planes = OctreePlanes(scene, 4);
            const std::vector<Ray> extra = testutil::RandomRays(scene, 1000, ro);
            rays.insert(rays.end(), extra.begin(), extra.end());
            ExpectMatchesBruteForce(scene, rays, {{0, 8}, {3, 2}, {5, 3}, {8, 5}, {8, 8}},
                                    path);
        }
    }
}

// The same with every surface two-sided: many more hits from behind and from inside.
TEST(OctreeTest, MatchesBruteForceTwoSided) {
    for (const char* name : {"gears_1", "teapot_2", "rings_1"}) {
        const std::string path = std::string(SET_SOURCE_DIR) + "/tests/data/" + name + ".nff";
        const Scene scene = BuildScene(LoadNff(path), BuildOptions{TwoSided::kAll});
        RandomRayOptions ro;
        ro.seed = 5;
        ro.insideFraction = 0.6;
        ro.planes = OctreePlanes(scene, 5);
        ExpectMatchesBruteForce(scene, testutil::RandomRays(scene, 3000, ro),
                                {{2, 2}, {8, 8}}, path);
    }
}

// Grid-aligned scenes (every primitive box face on a grid shared with the octree's planes) and
// rays along the split planes with +-0 components: the cases where point location and the leaf
// exit meet exactly.
TEST(OctreeTest, RaysOnSplitPlanesAndAxisParallel) {
    RandomSceneOptions so;
    so.nPrims = 400;
    so.seed = 99;
    so.axisAlignedFraction = 1.0;
    so.kinds = KindWeights{0, 1, 1, 1, 1};
    const Scene scene = testutil::RandomScene(so);
    const auto planes = OctreePlanes(scene, 5);

    std::vector<Ray> rays =
        testutil::AxisParallelRaysOnPlanes(OctreeRootBox(scene.bounds), planes, 3);
    RandomRayOptions ro;
    ro.seed = 3;
    ro.planes = planes;
    ro.onPlaneFraction = 0.8;
    ro.axisParallelFraction = 0.3;
    ro.zeroComponentFraction = 0.3;
    const std::vector<Ray> extra = testutil::RandomRays(scene, 20000, ro);
    rays.insert(rays.end(), extra.begin(), extra.end());
    ExpectMatchesBruteForce(scene, rays, {{0, 0}, {1, 1}, {3, 2}, {6, 4}, {9, 1}},
                            "grid-aligned");
}

// Exact repeats share every leaf: equal t everywhere, and the lower id must win.
TEST(OctreeTest, TiesGoToTheLowerId) {
    RandomSceneOptions so;
    so.nPrims = 300;
    so.seed = 123;
    so.duplicateFraction = 0.5;
    const Scene scene = testutil::RandomScene(so);
    RandomRayOptions ro;
    ro.seed = 9;
    ro.aimedFraction = 1.0;
    ExpectMatchesBruteForce(scene, testutil::RandomRays(scene, 5000, ro), {{4, 1}, {8, 3}},
                            "duplicates");
}

TEST(OctreeTest, SphereTieOnAnExplicitScene) {
    SceneDesc d;
    d.materials.push_back(Material{});
    for (int k = 0; k < 3; ++k) {
        d.spheres.push_back(SphereDesc{DVec3(0.0), 1.0});
        d.prims.push_back(PrimDesc{PrimKind::kSphere, uint32_t(k), 0, k + 1});
    }
    d.spheres.push_back(SphereDesc{DVec3(5.0, 0.0, 0.0), 1.0});
    d.prims.push_back(PrimDesc{PrimKind::kSphere, 3, 0, 4});
    const Scene scene = BuildScene(d, BuildOptions{});
    const Octree octree(scene, OctreeOptions{3, 0});
    TraceContext ctx(scene.NumPrims());
    Ray r;
    r.origin = Vec3(float(-10.0 - scene.origin.x), float(-scene.origin.y),
                    float(-scene.origin.z));
    r.dir = Vec3(1, 0, 0);
    const Hit h = octree.Intersect(r, ctx);
    EXPECT_EQ(h.primId, 0);
    EXPECT_FLOAT_EQ(h.t, 9.0f);
    EXPECT_EQ(ctx.counters.attempted, 3u);  // the far sphere is never reached
    EXPECT_GE(ctx.counters.avoided, 0u);
    r.dir = Vec3(-1, 0, 0);
    EXPECT_FALSE(octree.Intersect(r, ctx).Valid());
    EXPECT_FALSE(octree.Occluded(r, ctx));
    r.dir = Vec3(1, 0, 0);
    EXPECT_TRUE(octree.Occluded(r, ctx));
}

TEST(OctreeTest, HeightZeroTestsEveryObjectOnce) {
    RandomSceneOptions so;
    so.nPrims = 200;
    so.seed = 4;
    so.degenerateFraction = 0.2;
    const Scene scene = testutil::RandomScene(so);
    const Octree octree(scene, OctreeOptions{0, 1});
    const Classical reference(scene);
    EXPECT_EQ(octree.Stats().nodes, 1u);
    EXPECT_EQ(octree.Stats().leaves, 1u);
    EXPECT_EQ(octree.Stats().refs, scene.NumPrims() - scene.nDegenerate);
    RandomRayOptions ro;
    ro.seed = 4;
    ro.insideFraction = 1.0;  // every ray starts in the box, so visits the one leaf
    ro.onPlaneFraction = 0.0;
    ro.segmentFraction = 0.0;
    for (const Ray& r : testutil::RandomRays(scene, 200, ro)) {
        TraceContext a(scene.NumPrims()), b(scene.NumPrims());
        EXPECT_EQ(octree.Intersect(r, a).primId, reference.Intersect(r, b).primId);
        EXPECT_EQ(a.counters.attempted, b.counters.attempted);
        EXPECT_EQ(a.counters.steps, 1u);
        EXPECT_EQ(a.counters.avoided, 0u);
    }
}

TEST(OctreeTest, MailboxAvoidsRepeatsAcrossLeaves) {
    // One long polygon crossing many leaves, with many small spheres around it to force splits.
    RandomSceneOptions so;
    so.nPrims = 400;
    so.seed = 8;
    so.kinds = KindWeights::Only(PrimKind::kSphere);
    SceneDesc d = testutil::RandomSceneDesc(so);
    PolygonDesc floor;
    floor.vertices = {DVec3(-20, -20, -0.5), DVec3(20, -20, -0.5), DVec3(20, 20, -0.5),
                      DVec3(-20, 20, -0.5)};
    d.polygons.push_back(floor);
    d.prims.push_back(PrimDesc{PrimKind::kPolygon, uint32_t(d.polygons.size() - 1), 0, 0});
    const Scene scene = BuildScene(d, BuildOptions{});
    const Octree octree(scene, OctreeOptions{6, 2});
    TraceContext ctx(scene.NumPrims());
    Ray r;
    r.origin = Vec3(float(-20 - scene.origin.x), float(1 - scene.origin.y),
                    float(-0.5 - scene.origin.z) + 1e-3f);
    r.dir = glm::normalize(Vec3(1.0f, 0.0f, -1e-5f));  // skims the floor from above
    octree.Intersect(r, ctx);
    EXPECT_GT(ctx.counters.steps, 4u);
    EXPECT_GT(ctx.counters.avoided, 0u);  // the floor, met again in every leaf after the first
}

TEST(OctreeTest, EmptyAndDegenerateScenes) {
    SceneDesc empty;
    const Scene s0 = BuildScene(empty, BuildOptions{});
    const Octree o0(s0);
    TraceContext ctx;
    Ray r;
    EXPECT_FALSE(o0.Intersect(r, ctx).Valid());
    EXPECT_FALSE(o0.Occluded(r, ctx));
    EXPECT_EQ(o0.Bytes(), 0u);
    EXPECT_EQ(ctx.counters.rays, 2u);
    EXPECT_EQ(ctx.counters.steps, 0u);

    RandomSceneOptions so;
    so.nPrims = 20;
    so.degenerateFraction = 1.0;
    const Scene s1 = testutil::RandomScene(so);
    ASSERT_EQ(s1.nDegenerate, s1.NumPrims());
    const Octree o1(s1);
    TraceContext ctx1(s1.NumPrims());
    EXPECT_EQ(o1.Stats().nodes, 0u);
    EXPECT_FALSE(o1.Intersect(r, ctx1).Valid());
}

TEST(OctreeTest, RejectsBadOptions) {
    const Scene scene = testutil::RandomScene(RandomSceneOptions{});
    EXPECT_THROW(Octree(scene, OctreeOptions{-1, 8}), UsageError);
    EXPECT_THROW(Octree(scene, OctreeOptions{kMaxOctreeHeight + 1, 8}), UsageError);
    EXPECT_THROW(Octree(scene, OctreeOptions{8, -1}), UsageError);
    EXPECT_THROW(Octree(scene, OctreeOptions{8, 8, -1.0f}), UsageError);
    EXPECT_NO_THROW(Octree(scene, OctreeOptions{kMaxOctreeHeight, 8, 0.0f}));
}

TEST(OctreeTest, MinimumVoxelStopsTheRecursion) {
    RandomSceneOptions so;
    so.nPrims = 2000;
    so.seed = 12;
    so.layout = Layout::kClustered;
    const Scene scene = testutil::RandomScene(so);
    // A minimum voxel of 1/10 of the root edge allows levels of edge 1/2, 1/4, 1/8 only.
    const Octree octree(scene, OctreeOptions{12, 1, 0.1f});
    EXPECT_LE(octree.Stats().maxDepth, 4);
    EXPECT_LE(octree.Bytes(), EstimateOctreeBytes(scene, OctreeOptions{12, 1, 0.1f}));
    const Octree again(scene, OctreeOptions{12, 1, 0.1f});
    EXPECT_EQ(again.Bytes(), octree.Bytes());  // deterministic
}

// The estimate is an upper bound and is exact when large objects fill every deepest cell.
TEST(OctreeTest, EstimateBoundsTheBytes) {
    SceneDesc d;
    d.materials.push_back(Material{});
    for (int k = 0; k < 3; ++k) {
        d.spheres.push_back(SphereDesc{DVec3(0.01 * k, 0.0, 0.0), 10.0});
        d.prims.push_back(PrimDesc{PrimKind::kSphere, uint32_t(k), 0, k + 1});
    }
    const Scene scene = BuildScene(d, BuildOptions{});
    const OctreeOptions o{3, 2};
    const Octree octree(scene, o);
    EXPECT_EQ(octree.Stats().refs, 3u * 512u);
    EXPECT_LE(octree.Bytes(), EstimateOctreeBytes(scene, o));
    EXPECT_LE(EstimateOctreeBytes(scene, o), 2 * octree.Bytes());
}

}  // namespace
}  // namespace setmpi
