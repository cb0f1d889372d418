// Ray_Tracer_SET (src/common/set/tracer.cpp) against the brute-force tracer, the reference of
// interface.md: for every SetOptions combination (kCount at 1x1, 3x5, 8x8 and 32x32 cells,
// kFixed, kVarying; blank-volume bypass and column skip on and off) the same primitive id and
// the bit-identical t for Intersect, and the same answer for Occluded. The rays start inside
// and outside the box, inside extents, on slice planes, at extent corners and on the box
// faces, 1e3 scene sizes away; they run parallel to the axes or carry -0 components, and have
// finite intervals, some of which end or begin exactly at the hit. Then the two sphere
// counterexamples of the SET issue (Lemmas 7 and 11), the SPD scenes' hit maps, Theorem 4
// (7.12) for doubled cell counts, iAtt / iAvd worked out by hand on a three-object scene, and
// tracing after incremental insertion (5.9.1).
//
// About 1.2e6 distinct random rays per run over the SetExact* tests (5.8e6 ray-configuration
// pairs, each by Intersect and Occluded), most of them on scenes of 1 to 60 primitives, where
// after the first 1000 (which every configuration traces) each ray is traced by 3 of the 20
// configurations in turn; larger scenes trace every ray with every configuration.
#include "common/set/tracer.h"

#include <gtest/gtest.h>

#include <memory>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "common/accel/classical.h"
#include "support/random_scenes.h"
#include "common/scene/loaders.h"
#include "support/set_test_rays.h"

namespace setmpi {
namespace {

using testutil::CompareHits;
using testutil::DescribeRay;
using testutil::KindWeights;
using testutil::Layout;
using testutil::RandomRayOptions;
using testutil::RandomSceneOptions;
using testutil::Rng;
using testutil::MixedRays;
using testutil::SlicePlanes;
using testutil::SpecialRays;
using namespace testutil;  // the SpecialKind flags

// ---------------------------------------------------------------------------------------
// Configurations

struct Config {
    std::string name;
    SetOptions options;
};

std::string Suffix(bool bypass, bool skip) {
    return std::string(bypass ? " bypass" : " no-bypass") + (skip ? " skip" : " no-skip");
}

Config Count(int u, int v, bool bypass, bool skip = false) {
    Config c;
    c.options.walk = SetWalk::kSlices;
    c.options.sizing = CellSizing::kCount;
    c.options.cellsU = u;
    c.options.cellsV = v;
    c.options.blankBypass = bypass;
    c.options.emptySkip = skip;
    c.name = "count " + std::to_string(u) + "x" + std::to_string(v) + Suffix(bypass, skip);
    return c;
}

Config Sized(CellSizing sizing, int maxCellsPerAxis, bool bypass, bool skip) {
    Config c;
    c.options.walk = SetWalk::kSlices;
    c.options.sizing = sizing;
    c.options.maxCellsPerAxis = maxCellsPerAxis;
    c.options.blankBypass = bypass;
    c.options.emptySkip = skip;
    c.name = std::string(sizing == CellSizing::kFixed ? "fixed" : "varying") + " max " +
             std::to_string(maxCellsPerAxis) + Suffix(bypass, skip);
    return c;
}

// The brick walk (the default) with and without the markings and with the fine grid forced,
// then the slice walk with every
// sizing and (bypass, skip) = (off, off), the plain walk of 5.4.3; (off, on); and (on, on);
// plus (on, off) for 8x8 and kVarying; one of them (varying, no bypass, skip) with the markings;
// then chapter 8's quadtree store and unmarking. 26 in all. kFixed and kVarying
// are bounded by `maxCellsPerAxis` (64 is the default; large scenes use less, since kFixed
// then gives every slice 64 x 64 cells).
std::vector<Config> AllConfigs(int maxCellsPerAxis = 64) {
    std::vector<Config> configs;
    configs.push_back(Config{"bricks", SetOptions{}});
    configs.push_back(Config{"bricks marking all", SetOptions{}});
    configs.back().options.marking = kMarkAll;
    configs.push_back(Config{"bricks fine grid", SetOptions{}});
    configs.back().options.brickGrid = BrickGrid::kFine;
    const std::pair<bool, bool> modes[3] = {{false, false}, {false, true}, {true, true}};
    for (const auto& [bypass, skip] : modes) {
        for (const auto& [u, v] : std::initializer_list<std::pair<int, int>>{
                 {1, 1}, {3, 5}, {8, 8}, {32, 32}}) {
            configs.push_back(Count(u, v, bypass, skip));
        }
        configs.push_back(Sized(CellSizing::kFixed, maxCellsPerAxis, bypass, skip));
        configs.push_back(Sized(CellSizing::kVarying, maxCellsPerAxis, bypass, skip));
    }
    configs.push_back(Count(8, 8, true, false));
    configs.push_back(Sized(CellSizing::kVarying, maxCellsPerAxis, true, false));
    configs[10].options.skipColumns = 5;  // count 3x5 no-bypass skip: a coarse column grid
    configs[10].name += " columns 5";
    // The slice walk with every marking it takes (the new marking needs the bricks).
    configs[14].options.marking = kMarkSphere | kMarkPlane;
    configs[14].name += " marking sphere,plane";
    // Chapter 8's slice-walk variants: the quadtree cell store (8.5) and unmarking (8.8),
    // cubical and with the markings.
    configs.push_back(Sized(CellSizing::kVarying, maxCellsPerAxis, true, true));
    configs.back().options.cellStore = CellStore::kQuadtree;
    configs.back().name += " quadtree";
    configs.push_back(Count(8, 8, true, true));
    configs.back().options.repeatCheck = RepeatCheck::kUnmark;
    configs.back().name += " unmark";
    configs.push_back(Sized(CellSizing::kVarying, maxCellsPerAxis, false, true));
    configs.back().options.cellStore = CellStore::kQuadtree;
    configs.back().options.repeatCheck = RepeatCheck::kUnmark;
    configs.back().options.marking = kMarkSphere | kMarkPlane;
    configs.back().name += " quadtree unmark marking sphere,plane";
    return configs;
}

SetOptions DefaultOptions() { return SetOptions{}; }

// ---------------------------------------------------------------------------------------
// Rays

// Rays whose interval ends or starts exactly at the brute-force hit, or one float before or
// after it: where the walk's end (tEnd plus slack) and the primitives' interval test meet.
std::vector<Ray> IntervalEdgeRays(const std::vector<Ray>& rays, const std::vector<Hit>& hits,
                                  size_t maxRays) {
    std::vector<Ray> out;
    size_t nHits = 0;
    for (const Hit& h : hits) nHits += h.Valid();
    const size_t stride = std::max<size_t>(1, 4 * nHits / std::max<size_t>(maxRays, 1));
    size_t k = 0;
    for (size_t i = 0; i < rays.size() && out.size() + 4 <= maxRays; ++i) {
        if (!hits[i].Valid() || k++ % stride != 0) continue;
        const float t = hits[i].t;
        Ray r = rays[i];
        r.t.max = t;
        out.push_back(r);
        r.t.max = std::nextafter(t, -kInf);
        if (r.t.max >= r.t.min) out.push_back(r);
        r = rays[i];
        r.t.min = t;
        out.push_back(r);
        r.t.min = std::nextafter(t, kInf);
        if (r.t.min <= r.t.max) out.push_back(r);
    }
    return out;
}

// ---------------------------------------------------------------------------------------
// The comparison

// Which rays a configuration traces: the first `common` all of them, each of the others
// `perRay` configurations in turn.
struct Coverage {
    size_t common = std::numeric_limits<size_t>::max();
    size_t perRay = std::numeric_limits<size_t>::max();
};

bool Traces(size_t ray, size_t config, size_t nConfigs, const Coverage& c) {
    if (ray < c.common || c.perRay >= nConfigs) return true;
    return (config + nConfigs - ray % nConfigs) % nConfigs < c.perRay;
}

// Traces `rays` with `set` and expects the brute force's nearest hits (id and bit-identical
// t) and any-hit answers, and consistent counters.
void ExpectTracerMatches(const SetTracer& set, const std::vector<Ray>& rays,
                         const std::vector<Hit>& expected, const std::vector<char>& occludedRef) {
    const size_t nPrims = set.Structure().GetScene().NumPrims();
    TraceContext ctx(nPrims), occCtx(nPrims);
    std::vector<Hit> hits(rays.size());
    size_t nBad = 0;
    for (size_t i = 0; i < rays.size(); ++i) {
        const TraceCounters before = ctx.counters;
        hits[i] = set.Intersect(rays[i], ctx);
        const uint64_t tests = ctx.counters.attempted - before.attempted;
        const uint64_t found = ctx.counters.testHits - before.testHits;
        if (((hits[i].Valid() && (tests == 0 || found == 0)) || found > tests) && nBad++ < 3) {
            ADD_FAILURE() << "counters: attempted " << tests << " testHits " << found << " for "
                          << DescribeRay(rays[i]);
        }
        const TraceCounters occBefore = occCtx.counters;
        const bool occluded = set.Occluded(rays[i], occCtx);
        if (occluded != bool(occludedRef[i]) && nBad++ < 3) {
            ADD_FAILURE() << "Occluded " << occluded << ", brute force " << int(occludedRef[i])
                          << " for " << DescribeRay(rays[i]);
        }
        // The any-hit walk stops at its first hit.
        if (occCtx.counters.testHits - occBefore.testHits > 1 && nBad++ < 3) {
            ADD_FAILURE() << "Occluded went on after a hit: " << DescribeRay(rays[i]);
        }
    }
    EXPECT_EQ(CompareHits(rays, expected, hits), "");
    EXPECT_EQ(ctx.counters.rays, rays.size());
    EXPECT_EQ(occCtx.counters.rays, rays.size());
    // The same rays given together, 16 at a time in list order (packets where the options
    // allow them: random rays make incoherent packets, pixel rows coherent ones).
    TraceContext manyCtx(nPrims);
    std::vector<Hit> many(rays.size());
    set.IntersectMany(rays.data(), rays.size(), manyCtx, many.data());
    EXPECT_EQ(CompareHits(rays, expected, many), "") << "IntersectMany";
    EXPECT_EQ(manyCtx.counters.rays, rays.size());
    TraceContext occManyCtx(nPrims);
    std::unique_ptr<bool[]> occludedMany(new bool[rays.size()]);
    set.OccludedCoherent(rays.data(), rays.size(), occManyCtx, occludedMany.get());
    size_t nOccBad = 0;
    for (size_t i = 0; i < rays.size(); ++i) {
        if (occludedMany[i] != bool(occludedRef[i]) && nOccBad++ < 3) {
            ADD_FAILURE() << "OccludedCoherent " << occludedMany[i] << ", brute force "
                          << int(occludedRef[i]) << " for " << DescribeRay(rays[i]);
        }
    }
    EXPECT_EQ(occManyCtx.counters.rays, rays.size());
    // Each any-hit query stops at its first hit, in a packet too.
    EXPECT_LE(occManyCtx.counters.testHits, rays.size());
}

// The brute force's answers for `rays`, with interval-edge variants of the hits put first.
struct Reference {
    std::vector<Ray> rays;
    std::vector<Hit> nearest;
    std::vector<char> occluded;
    size_t nEdges = 0;
};

Reference BruteForce(const Scene& scene, std::vector<Ray> rays, size_t maxEdgeRays = 400) {
    const Classical reference(scene);
    TraceContext ctx(scene.NumPrims());
    Reference r;
    std::vector<Hit> hits = testutil::TraceNearest(reference, rays, ctx);
    std::vector<Ray> edges = IntervalEdgeRays(rays, hits, maxEdgeRays);
    const std::vector<Hit> edgeHits = testutil::TraceNearest(reference, edges, ctx);
    r.nEdges = edges.size();
    r.rays = std::move(edges);
    r.rays.insert(r.rays.end(), rays.begin(), rays.end());
    r.nearest = edgeHits;
    r.nearest.insert(r.nearest.end(), hits.begin(), hits.end());
    r.occluded = testutil::TraceOccluded(reference, r.rays, ctx);
    for (size_t i = 0; i < r.rays.size(); ++i) {
        EXPECT_EQ(bool(r.occluded[i]), r.nearest[i].Valid()) << DescribeRay(r.rays[i]);
    }
    return r;
}

// Traces `rays` (plus interval-edge variants) with the brute force and with SET in every
// configuration. Returns the number of distinct rays checked.
size_t ExpectMatchesBruteForce(const Scene& scene, std::vector<Ray> rays,
                               const std::vector<Config>& configs, const std::string& what,
                               Coverage coverage = {}) {
    SCOPED_TRACE(what);
    const Reference ref = BruteForce(scene, std::move(rays));
    if (coverage.common != std::numeric_limits<size_t>::max()) coverage.common += ref.nEdges;
    for (size_t c = 0; c < configs.size(); ++c) {
        SCOPED_TRACE(configs[c].name);
        const SetTracer set(scene, configs[c].options);
        std::vector<Ray> mine;
        std::vector<Hit> expected;
        std::vector<char> occluded;
        for (size_t i = 0; i < ref.rays.size(); ++i) {
            if (!Traces(i, c, configs.size(), coverage)) continue;
            mine.push_back(ref.rays[i]);
            expected.push_back(ref.nearest[i]);
            occluded.push_back(ref.occluded[i]);
        }
        ExpectTracerMatches(set, mine, expected, occluded);
        if (::testing::Test::HasFailure()) break;
    }
    return ref.rays.size();
}

// ---------------------------------------------------------------------------------------
// Random scenes

KindWeights Kinds(const std::string& name) {
    if (name == "spheres") return KindWeights::Only(PrimKind::kSphere);
    if (name == "triangles") return KindWeights::Only(PrimKind::kTriangle);
    if (name == "polygons") return KindWeights{0, 0, 1, 0, 0};
    if (name == "concave") return KindWeights{0, 0, 0, 1, 0};
    if (name == "cones") return KindWeights::Only(PrimKind::kCone);
    return KindWeights{};
}

// Scenes of one kind of primitive, spread and clustered, 1 to 3000 primitives.
void ExactOnRandomScenes(const std::string& kind, uint64_t seedBase) {
    const struct {
        size_t nPrims, nRays;
        Coverage coverage;
    } sizes[] = {
        {1, 16000, {1000, 3}},  {2, 16000, {1000, 3}},  {7, 16000, {1000, 3}},
        {20, 16000, {1000, 3}}, {60, 16000, {1000, 3}}, {500, 500, {}},
        {3000, 40, {}},
    };
    uint64_t seed = seedBase;
    size_t nRays = 0;
    for (Layout layout : {Layout::kSpread, Layout::kClustered}) {
        for (const auto& size : sizes) {
            RandomSceneOptions so;
            so.nPrims = size.nPrims;
            so.seed = ++seed;
            so.kinds = Kinds(kind);
            so.layout = layout;
            so.degenerateFraction = kind == "mixed" ? 0.05 : 0.0;
            if (layout == Layout::kClustered) so.maxSize = 0.03;
            if (size.nPrims <= 2) so.maxSize = 0.5;  // large enough to be met often
            const Scene scene = testutil::RandomScene(so);
            nRays += ExpectMatchesBruteForce(
                scene, MixedRays(scene, size.nRays, seed),
                AllConfigs(size.nPrims >= 3000 ? 16 : 64),
                kind + (layout == Layout::kSpread ? " spread" : " clustered") +
                    " n=" + std::to_string(size.nPrims) + " seed=" + std::to_string(seed),
                size.coverage);
            if (::testing::Test::HasFailure()) return;
        }
    }
    ::testing::Test::RecordProperty("rays", std::to_string(nRays));
}

TEST(SetExact, Spheres) { ExactOnRandomScenes("spheres", 1000); }
TEST(SetExact, Triangles) { ExactOnRandomScenes("triangles", 2000); }
TEST(SetExact, ConvexPolygons) { ExactOnRandomScenes("polygons", 3000); }
TEST(SetExact, ConcavePolygons) { ExactOnRandomScenes("concave", 4000); }
TEST(SetExact, Cones) { ExactOnRandomScenes("cones", 5000); }
TEST(SetExact, Mixed) { ExactOnRandomScenes("mixed", 6000); }

// Large scenes (20k primitives), few rays: every configuration on a clustered one, the
// default on a spread one.
TEST(SetExactLarge, TwentyThousandPrimitives) {
    for (Layout layout : {Layout::kClustered, Layout::kSpread}) {
        RandomSceneOptions so;
        so.nPrims = 20000;
        so.seed = 20000 + int(layout);
        so.layout = layout;
        so.maxSize = layout == Layout::kClustered ? 0.01 : 0.02;
        const Scene scene = testutil::RandomScene(so);
        const std::vector<Config> configs =
            layout == Layout::kClustered
                ? AllConfigs(8)
                : std::vector<Config>{{"default", DefaultOptions()}, Count(8, 8, false, true)};
        ExpectMatchesBruteForce(scene, MixedRays(scene, 30, so.seed), configs,
                                std::string("20k ") +
                                    (layout == Layout::kSpread ? "spread" : "clustered"));
    }
}

// Scenes at 1e5 and scaled by 1e-3, through BuildScene's rebasing.
TEST(SetExactFrames, TranslatedAndScaled) {
    const struct {
        DVec3 centre;
        double extent;
        const char* name;
    } frames[] = {{DVec3(1e5, -1e5, 5e4), 10.0, "at 1e5"},
                  {DVec3(0.0), 1e-2, "scaled 1e-3"},
                  {DVec3(-1e5, 3e4, 1e5), 1e-2, "at 1e5, scaled 1e-3"}};
    uint64_t seed = 7000;
    for (const auto& f : frames) {
        for (Layout layout : {Layout::kSpread, Layout::kClustered}) {
            RandomSceneOptions so;
            so.nPrims = 200;
            so.seed = ++seed;
            so.layout = layout;
            so.center = f.centre;
            so.extent = f.extent;
            so.degenerateFraction = 0.05;
            const Scene scene = testutil::RandomScene(so);
            ExpectMatchesBruteForce(scene, MixedRays(scene, 3000, seed), AllConfigs(),
                                    std::string(f.name) + " seed " + std::to_string(seed),
                                    Coverage{500, 5});
        }
    }
}

// Origins 1e3 scene sizes away, aimed at the primitives, axis-parallel ones among them, with
// intervals that end exactly at the hit: the structure's box is entered within a few ulps of
// the hit.
TEST(SetExactFar, OriginsFarAway) {
    uint64_t seed = 8000;
    for (const char* kind : {"mixed", "triangles", "spheres"}) {
        for (size_t n : {1, 7, 60, 400}) {
            RandomSceneOptions so;
            so.nPrims = n;
            so.seed = ++seed;
            so.kinds = Kinds(kind);
            const Scene scene = testutil::RandomScene(so);
            const SetStructure set(scene, DefaultOptions());
            ExpectMatchesBruteForce(scene, SpecialRays(scene, set, 3000, seed, kFarAway),
                                    AllConfigs(),
                                    std::string(kind) + " n=" + std::to_string(n), {500, 4});
        }
    }
}

// Origins 5 to 80 box diagonals away: the brick walk's use ends where three times the point
// tolerance passes its margin (about 60 scene sizes), so some of these rays take the bricks
// with the tolerance close to the margin and some fall back to the slice walk.
TEST(SetExactFar, OriginsAroundTheBrickLimit) {
    uint64_t seed = 8500;
    for (double diagonals : {5.0, 20.0, 40.0, 60.0, 80.0}) {
        RandomSceneOptions so;
        so.nPrims = 300;
        so.seed = ++seed;
        so.layout = Layout::kClustered;
        const Scene scene = testutil::RandomScene(so);
        RandomRayOptions ro;
        ro.seed = seed;
        ro.insideFraction = 0.0;
        ro.onPlaneFraction = 0.0;
        ro.outsideDiagonals = diagonals;
        ro.aimedFraction = 0.9;
        ExpectMatchesBruteForce(scene, RandomRays(scene, 4000, ro),
                                {Config{"bricks", DefaultOptions()}},
                                "diagonals " + std::to_string(diagonals));
    }
}

// Found by SetExact.ConvexPolygons (fixed since): a ray from 1.8e4 away whose interval ends
// at the hit t, which lies within an ulp of the structure's box, where IntersectBox rounds
// the entry to one ulp past the interval's end.
TEST(SetExactFar, IntervalEndingAtAHitOnTheBox) {
    RandomSceneOptions so;
    so.nPrims = 7;
    so.seed = 3003;
    so.kinds = KindWeights{0, 0, 1, 0, 0};
    const Scene scene = testutil::RandomScene(so);
    const Ray ray{Vec3(0x1.48b1eap+13, -0x1.437d54p+13, 0x1.4a3c76p+13),
                  Vec3(-0x1.2891b2p-1, 0x1.2433eep-1, -0x1.2a01d8p-1),
                  Interval{0x0p+0, 0x1.1b7c84p+14}};
    TraceContext ctx(scene.NumPrims());
    const Hit expected = Classical(scene).Intersect(ray, ctx);
    ASSERT_EQ(expected.primId, 3);
    ASSERT_EQ(expected.t, 0x1.1b7c84p+14f);
    for (const Config& c : AllConfigs()) {
        const SetTracer set(scene, c.options);
        const Hit h = set.Intersect(ray, ctx);
        EXPECT_EQ(h.primId, 3) << c.name;
        EXPECT_EQ(h.t, expected.t) << c.name;
        EXPECT_TRUE(set.Occluded(ray, ctx)) << c.name;
    }
}

// Every primitive-box face on a grid: many faces share slices and cells' edges, and rays run
// inside slice planes (zero direction component on that axis, origin on a slice).
TEST(SetExact, GridAlignedSlicePlanes) {
    RandomSceneOptions so;
    so.nPrims = 300;
    so.seed = 99;
    so.axisAlignedFraction = 1.0;
    so.kinds = KindWeights{0, 1, 1, 1, 1};
    const Scene scene = testutil::RandomScene(so);
    const SetStructure set(scene, DefaultOptions());
    const auto planes = SlicePlanes(set);
    // Axis-parallel rays (both zero signs) from points on pairs of slices, from inside the box
    // and from both sides outside it.
    std::vector<Ray> rays = testutil::AxisParallelRaysOnPlanes(set.Box(), planes, 7);
    RandomRayOptions ro;
    ro.seed = 3;
    ro.planes = planes;
    ro.onPlaneFraction = 0.8;
    ro.axisParallelFraction = 0.3;
    ro.zeroComponentFraction = 0.3;
    const std::vector<Ray> extra = testutil::RandomRays(scene, 8000, ro);
    rays.insert(rays.end(), extra.begin(), extra.end());
    const std::vector<Ray> special = SpecialRays(
        scene, set, 8000, 4, kOnExtentFaces | kOnSlicePlanes | kOnBoxFaces | kInsideExtent);
    rays.insert(rays.end(), special.begin(), special.end());
    ExpectMatchesBruteForce(scene, rays, AllConfigs(), "grid-aligned", {2000, 4});
}

// Exact repeats share every slice and cell: equal t everywhere, the lower id must win.
TEST(SetExact, TiesGoToTheLowerId) {
    for (const char* kind : {"mixed", "spheres", "triangles"}) {
        RandomSceneOptions so;
        so.nPrims = 200;
        so.seed = 123;
        so.kinds = Kinds(kind);
        so.duplicateFraction = 0.5;
        const Scene scene = testutil::RandomScene(so);
        RandomRayOptions ro;
        ro.seed = 9;
        ro.aimedFraction = 1.0;
        ExpectMatchesBruteForce(scene, testutil::RandomRays(scene, 3000, ro), AllConfigs(),
                                std::string("duplicates ") + kind, {500, 4});
    }
}

// Every surface two-sided: hits from behind and from inside.
TEST(SetExact, TwoSided) {
    for (const char* name : {"gears_1", "teapot_2", "rings_1", "balls_2"}) {
        const std::string path = std::string(SET_SOURCE_DIR) + "/tests/data/" + name + ".nff";
        const Scene scene = BuildScene(LoadNff(path), BuildOptions{TwoSided::kAll});
        ExpectMatchesBruteForce(scene, MixedRays(scene, 2000, 5), AllConfigs(), path, {500, 5});
    }
}

TEST(SetExact, EmptyAndDegenerateScenes) {
    const Scene empty = BuildScene(SceneDesc{}, BuildOptions{});
    for (const Config& c : AllConfigs()) {
        const SetTracer set(empty, c.options);
        TraceContext ctx;
        for (const Ray& r : {Ray{}, Ray{Vec3(0.5f), Vec3(-1, 0, 0), Interval{}},
                             Ray{Vec3(-5, 0, 0), Vec3(1, 0, 0), Interval{0, 10}}}) {
            EXPECT_FALSE(set.Intersect(r, ctx).Valid()) << c.name;
            EXPECT_FALSE(set.Occluded(r, ctx)) << c.name;
        }
        EXPECT_EQ(ctx.counters.rays, 6u);
        EXPECT_EQ(ctx.counters.attempted, 0u);
    }
    RandomSceneOptions so;
    so.nPrims = 40;
    so.seed = 3;
    so.degenerateFraction = 1.0;
    const Scene degenerate = testutil::RandomScene(so);
    ASSERT_EQ(degenerate.nDegenerate, degenerate.NumPrims());
    RandomRayOptions ro;
    const std::vector<Ray> rays = testutil::RandomRays(degenerate, 500, ro);
    for (const Config& c : AllConfigs()) {
        const SetTracer set(degenerate, c.options);
        TraceContext ctx(degenerate.NumPrims());
        for (const Ray& r : rays) {
            EXPECT_FALSE(set.Intersect(r, ctx).Valid());
            EXPECT_FALSE(set.Occluded(r, ctx));
        }
        EXPECT_EQ(ctx.counters.attempted, 0u) << c.name;
    }
    // Half degenerate: the degenerate ones are never hit, the others exactly as brute force.
    so.nPrims = 300;
    so.degenerateFraction = 0.5;
    const Scene half = testutil::RandomScene(so);
    ExpectMatchesBruteForce(half, MixedRays(half, 3000, 11), AllConfigs(), "half degenerate",
                            {500, 4});
}

// ---------------------------------------------------------------------------------------
// The sphere counterexamples of the SET issue. The implementation tests spheres through
// their cubical extents only (no Lemma 7 / 11 shortcuts), so these guard any later use of
// the sphere lemmas: the hits must be found.

// `into` += `from`, with `from`'s primitives after `into`'s.
void Append(SceneDesc& into, const SceneDesc& from) {
    const uint32_t nMaterials = uint32_t(into.materials.size());
    const uint32_t nSpheres = uint32_t(into.spheres.size());
    const uint32_t nCones = uint32_t(into.cones.size());
    const uint32_t nPolygons = uint32_t(into.polygons.size());
    into.materials.insert(into.materials.end(), from.materials.begin(), from.materials.end());
    into.spheres.insert(into.spheres.end(), from.spheres.begin(), from.spheres.end());
    into.cones.insert(into.cones.end(), from.cones.begin(), from.cones.end());
    into.polygons.insert(into.polygons.end(), from.polygons.begin(), from.polygons.end());
    for (PrimDesc p : from.prims) {
        p.material += nMaterials;
        p.index += p.kind == PrimKind::kSphere ? nSpheres
                   : p.kind == PrimKind::kCone ? nCones
                                               : nPolygons;
        p.line = int(into.prims.size()) + 1;
        into.prims.push_back(p);
    }
}

// The unit sphere at the origin (id 0), alone, or followed by `nOthers` random objects,
// around `othersCentre` within +-othersExtent.
Scene UnitSphereScene(size_t nOthers, const DVec3& othersCentre, double othersExtent,
                      uint64_t seed) {
    SceneDesc d;
    d.materials.push_back(Material{});
    d.spheres.push_back(SphereDesc{DVec3(0.0), 1.0});
    d.prims.push_back(PrimDesc{PrimKind::kSphere, 0, 0, 1});
    if (nOthers > 0) {
        RandomSceneOptions so;
        so.nPrims = nOthers;
        so.seed = seed;
        so.center = othersCentre;
        so.extent = othersExtent;
        Append(d, testutil::RandomSceneDesc(so));
    }
    return BuildScene(d, BuildOptions{});
}

// A world-space ray in the scene's local frame.
Ray LocalRay(const Scene& scene, const DVec3& origin, const DVec3& dir,
             Interval t = Interval{}) {
    return Ray{Vec3(origin - scene.origin), Vec3(glm::normalize(dir)), t};
}

// The distance from the origin to the line through p along unit d.
double LineDistance(const DVec3& p, const DVec3& d) {
    return glm::length(p - glm::dot(p, d) * d);
}

// Which of the nine slices of the unit sphere's cube (tangent x, y, z = +-1, central
// x, y, z = 0) the line p + s d crosses inside the cube's square (|other coords| <= 1), for
// s >= sMin. Names like "x=+1", "y=0".
std::vector<std::string> CrossedSlices(const DVec3& p, const DVec3& d, double sMin) {
    std::vector<std::string> out;
    for (int a = 0; a < 3; ++a) {
        for (double c : {-1.0, 0.0, 1.0}) {
            if (d[a] == 0.0) continue;
            const double s = (c - p[a]) / d[a];
            if (s < sMin) continue;
            const DVec3 q = p + s * d;
            bool inside = true;
            for (int b = 0; b < 3; ++b) {
                if (b != a && std::abs(q[b]) > 1.0) inside = false;
            }
            if (inside) {
                out.push_back(std::string(1, char('x' + a)) + "=" +
                              (c < 0 ? "-1" : c > 0 ? "+1" : "0"));
            }
        }
    }
    return out;
}

// The nearer root of |p + s d|^2 = 1 (unit d), or -1 when the line misses the sphere.
double SphereHit(const DVec3& p, const DVec3& d) {
    const double b = glm::dot(p, d), c = glm::dot(p, p) - 1.0;
    const double disc = b * b - c;
    if (disc < 0.0) return -1.0;
    return -b - std::sqrt(disc);
}

// Lemma 7 (and Lemma 12's case 2) says a ray that meets two tangent slices and no central
// slice misses the sphere. The ray from (1.2, 0.1, 0.3) along (-1, 1, 0) / sqrt(2) meets only
// the tangent slices x = 1 (at (1, 0.3, 0.3)) and y = 1 (at (0.3, 1, 0.3)); it crosses the
// plane x = 0 at y = 1.3 and the plane y = 0 (behind its origin) at x = 1.3, both outside the
// cube, and never z = 0 (it runs at z = 0.3). Yet its closest point is (0.65, 0.65, 0.3), at
// sqrt(0.935) = 0.967 from the centre: it hits the sphere.
const DVec3 kLemma7Origin(1.2, 0.1, 0.3);
const DVec3 kLemma7Dir = glm::normalize(DVec3(-1.0, 1.0, 0.0));

// Lemma 11 says a ray meeting slices 1, 2 and the central slice between them in NH cells
// (outside the circle of radius r, inside the square of side 2r, or inside the sqrt(2) r
// circle on the central slice) misses the sphere. The line through (0.909, 0.997, -1),
// (0.946, 0.354, 0), (0.984, -0.288, 1) is at 1.349, 1.010 and 1.025 from the z axis on
// z = -1, 0, 1 (outside r, inside the square / sqrt(2) r), yet passes 0.9977 r from the centre
// (the issue rounds it to 0.9975): it hits the sphere, near z = 0.136.
const DVec3 kLemma11P0(0.909, 0.997, -1.0), kLemma11P1(0.946, 0.354, 0.0),
    kLemma11P2(0.984, -0.288, 1.0);

TEST(SetSphereLemma7, CounterexampleGeometryInDouble) {
    const DVec3 p = kLemma7Origin, d = kLemma7Dir;
    const double dist = LineDistance(p, d);
    EXPECT_NEAR(dist, std::sqrt(0.935), 1e-12);
    EXPECT_NEAR(dist, 0.967, 5e-4);
    EXPECT_LT(dist, 1.0);
    const DVec3 closest = p - glm::dot(p, d) * d;
    EXPECT_NEAR(closest.x, 0.65, 1e-12);
    EXPECT_NEAR(closest.y, 0.65, 1e-12);
    EXPECT_NEAR(closest.z, 0.3, 1e-12);
    // The ray (s >= 0) meets exactly the tangent slices x = +1 and y = +1, in this order.
    EXPECT_EQ(CrossedSlices(p, d, 0.0), (std::vector<std::string>{"x=+1", "y=+1"}));
    // Even the whole line meets no central slice inside the cube.
    for (const std::string& s : CrossedSlices(p, d, -1e9)) {
        EXPECT_NE(s.substr(2), "0") << s;
    }
    EXPECT_NEAR((1.0 - p.x) / d.x, 0.2 * std::sqrt(2.0), 1e-12);  // x = 1 at s = 0.283
    EXPECT_NEAR((1.0 - p.y) / d.y, 0.9 * std::sqrt(2.0), 1e-12);  // y = 1 at s = 1.273
    // The ray enters the sphere between the two tangent crossings.
    const double s = SphereHit(p, d);
    EXPECT_GT(s, 0.2 * std::sqrt(2.0));
    EXPECT_LT(s, 0.9 * std::sqrt(2.0));
    EXPECT_NEAR(glm::length(p + s * d), 1.0, 1e-12);
}

TEST(SetSphereLemma11, CounterexampleGeometryInDouble) {
    const DVec3 d = glm::normalize(kLemma11P2 - kLemma11P0);
    // The three points lie on one line to the three decimals.
    const DVec3 off = (kLemma11P1 - kLemma11P0) - glm::dot(kLemma11P1 - kLemma11P0, d) * d;
    EXPECT_LT(glm::length(off), 1e-3);
    // On each slice the point is outside the circle of radius r ...
    auto radial = [](const DVec3& q) { return std::hypot(q.x, q.y); };
    EXPECT_NEAR(radial(kLemma11P0), 1.349, 5e-4);
    EXPECT_NEAR(radial(kLemma11P1), 1.010, 5e-4);
    EXPECT_NEAR(radial(kLemma11P2), 1.025, 5e-4);
    for (const DVec3& q : {kLemma11P0, kLemma11P1, kLemma11P2}) EXPECT_GT(radial(q), 1.0);
    // ... in an NH cell: inside the square of side 2r on the tangent slices z = +-1, inside
    // the sqrt(2) r circle on the central slice z = 0.
    for (const DVec3& q : {kLemma11P0, kLemma11P2}) {
        EXPECT_LE(std::abs(q.x), 1.0);
        EXPECT_LE(std::abs(q.y), 1.0);
    }
    EXPECT_LT(radial(kLemma11P1), std::sqrt(2.0));
    // Yet the line passes within r of the centre, whichever two points define it.
    const double dist = LineDistance(kLemma11P0, d);
    EXPECT_NEAR(dist, 0.9977, 1e-4);
    EXPECT_NEAR(LineDistance(kLemma11P0, glm::normalize(kLemma11P1 - kLemma11P0)), 0.9970,
                1e-4);
    EXPECT_NEAR(LineDistance(kLemma11P1, glm::normalize(kLemma11P2 - kLemma11P1)), 0.9972,
                1e-4);
    EXPECT_LT(dist, 1.0);  // so the line meets the sphere: Lemma 11 does not hold
    // It meets it between the slices z = -1 and z = 1.
    const DVec3 start = kLemma11P0 - 2.0 * d;
    const double s = SphereHit(start, d);
    ASSERT_GT(s, 0.0);
    const DVec3 q = start + s * d;
    EXPECT_GT(q.z, -1.0);
    EXPECT_LT(q.z, 1.0);
    const DVec3 closest = kLemma11P0 - glm::dot(kLemma11P0, d) * d;
    EXPECT_NEAR(closest.z, 0.136, 1e-3);
}

// The counterexample rays and their neighbours (small random perturbations of origin and
// direction, some with a zero z component, some starting on the tangent slices), against the
// unit sphere alone, among objects that never meet them (the sphere is the hit), and among
// objects anywhere around it.
std::vector<Ray> CounterexampleRays(const Scene& scene, const SetStructure& set,
                                    const DVec3& p, const DVec3& d, uint64_t seed) {
    std::vector<Ray> rays;
    // The ray itself from where the issue starts it, from farther back, and reversed from
    // beyond the sphere; then with its interval starting at each crossing.
    for (double back : {0.0, 0.5, 5.0, 1e3}) rays.push_back(LocalRay(scene, p - back * d, d));
    rays.push_back(LocalRay(scene, p + 4.0 * d, -d));
    Rng rng(seed);
    for (int i = 0; i < 3000; ++i) {
        const double spread = i < 1500 ? 0.02 : 0.1;
        const DVec3 q = p + spread * DVec3(rng.Uniform(-1, 1), rng.Uniform(-1, 1),
                                           rng.Uniform(-1, 1));
        DVec3 e = glm::normalize(d + spread * rng.UnitVector());
        Ray r = LocalRay(scene, q - rng.Uniform(0.0, 3.0) * e, e);
        if (rng.Chance(0.15)) r.dir.z = rng.Chance(0.5) ? 0.0f : -0.0f;
        if (rng.Chance(0.2)) {
            // Start on a slice of the sphere's extent: move along the ray to that plane.
            const int a = int(rng.Below(3));
            const std::vector<float>& pos = set.Positions(a);
            const float plane = pos[rng.Below(pos.size())];
            if (r.dir[a] != 0.0f) {
                const float s = (plane - r.origin[a]) / r.dir[a];
                r.origin = r.origin + s * r.dir;
                r.origin[a] = plane;
            }
        }
        if (rng.Chance(0.15)) r.t = Interval{float(rng.Uniform(0, 2)), float(rng.Uniform(2, 6))};
        rays.push_back(r);
    }
    return rays;
}

void ExpectCounterexampleFound(const DVec3& p, const DVec3& d, const std::string& what) {
    SCOPED_TRACE(what);
    struct Case {
        const char* name;
        Scene scene;
        bool sphereIsTheHit;
    };
    std::vector<Case> cases;
    cases.push_back({"alone", UnitSphereScene(0, DVec3(0.0), 1.0, 0), true});
    cases.push_back({"beside 300 objects out of the way",
                     UnitSphereScene(300, DVec3(0.0, 0.0, -12.0), 4.0, 31), true});
    cases.push_back({"among 300 objects", UnitSphereScene(300, DVec3(0.0), 3.0, 32), false});
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        const Scene& scene = c.scene;
        const Ray ray = LocalRay(scene, p, d);
        TraceContext ctx(scene.NumPrims());
        const Hit expected = Classical(scene).Intersect(ray, ctx);
        if (c.sphereIsTheHit) {
            ASSERT_EQ(expected.primId, 0) << "the brute force misses the sphere";
            // The hit point is on the unit sphere (in world coordinates).
            const DVec3 hit = scene.origin + DVec3(ray.origin) + double(expected.t) *
                                                                     DVec3(ray.dir);
            EXPECT_NEAR(glm::length(hit), 1.0, 1e-5);
        }
        for (const Config& config : AllConfigs()) {
            const SetTracer set(scene, config.options);
            const Hit h = set.Intersect(ray, ctx);
            EXPECT_EQ(h.primId, expected.primId) << config.name;
            EXPECT_EQ(h.t, expected.t) << config.name;
            EXPECT_TRUE(set.Occluded(ray, ctx)) << config.name;
        }
        const SetStructure set(scene, DefaultOptions());
        ExpectMatchesBruteForce(scene, CounterexampleRays(scene, set, p, d, 5), AllConfigs(),
                                "neighbours", {500, 4});
    }
}

TEST(SetSphereLemma7, SetFindsTheHit) {
    ExpectCounterexampleFound(kLemma7Origin, kLemma7Dir, "Lemma 7 ray");
}

TEST(SetSphereLemma11, SetFindsTheHit) {
    const DVec3 d = glm::normalize(kLemma11P2 - kLemma11P0);
    ExpectCounterexampleFound(kLemma11P0 - 2.0 * d, d, "Lemma 11 line");
}

// ---------------------------------------------------------------------------------------
// SPD scenes: hit maps at 64 x 64 pixel centres (interface.md), and any-hit answers.

// The default, the prototype's cells with the bypass, and cells without the bypass (with the
// column skip: the plain walk takes ~7 s on tree; the vendored scenes and the random scenes
// cover it).
std::vector<Config> SpdConfigs() {
    return {{"default", DefaultOptions()}, Count(32, 32, true, true), Count(8, 8, false, true)};
}

void ExpectSpdHitMap(const Scene& scene, const std::vector<Config>& configs,
                     const std::string& what) {
    SCOPED_TRACE(what);
    const std::vector<Ray> rays = testutil::PrimaryRays(scene, 64, 64);
    const Classical reference(scene);
    TraceContext ctx(scene.NumPrims());
    const std::vector<Hit> expected = testutil::TraceNearest(reference, rays, ctx);
    const std::vector<char> occluded = testutil::TraceOccluded(reference, rays, ctx);
    size_t nHits = 0;
    for (const Hit& h : expected) nHits += h.Valid();
    EXPECT_GT(nHits, 0u);
    for (const Config& c : configs) {
        SCOPED_TRACE(c.name);
        ExpectTracerMatches(SetTracer(scene, c.options), rays, expected, occluded);
    }
}

class SetSpdTest : public ::testing::TestWithParam<const char*> {};

TEST_P(SetSpdTest, HitMapEqualsBruteForce) {
    const std::filesystem::path path = std::filesystem::path(SET_SOURCE_DIR) / ".." /
                                       "shared" / "scenes" / "spd" /
                                       (std::string(GetParam()) + ".nff");
    if (!std::filesystem::exists(path)) {
        GTEST_SKIP() << "SPD scene not found at " << path
                     << " (the shared scenes live beside the project, in ../shared)";
    }
    const Scene scene = BuildScene(LoadNff(path.string()), BuildOptions{});
    ExpectSpdHitMap(scene, SpdConfigs(), path.string());
}

INSTANTIATE_TEST_SUITE_P(SetSpd, SetSpdTest,
                         ::testing::Values("balls", "gears", "lattice", "mount", "rings",
                                           "teapot", "tetra", "tree"),
                         [](const ::testing::TestParamInfo<const char*>& info) {
                             return std::string(info.param);
                         });

// The vendored small SPD scenes, always: hit maps with every configuration, plus random rays.
TEST(SetSpdVendored, HitMapsAndRandomRays) {
    for (const char* name : {"balls", "gears", "mount", "rings", "teapot", "tetra", "tree"}) {
        for (const char* size : {"_1", "_2"}) {
            const std::string path =
                std::string(SET_SOURCE_DIR) + "/tests/data/" + name + size + ".nff";
            const Scene scene = BuildScene(LoadNff(path), BuildOptions{});
            ExpectSpdHitMap(scene, AllConfigs(), path);
            ExpectMatchesBruteForce(scene, MixedRays(scene, 1500, 77), AllConfigs(), path,
                                    {300, 4});
        }
    }
}

// ---------------------------------------------------------------------------------------
// Theorem 4 (7.12, from Lemma 36): with a fixed number of cells per slice, doubling the cells
// along both axes of every slice never increases the number of objects encountered per ray.
// Measured with the blank bypass and the column skip off (both change the walk), kCount N x N
// against 2N x 2N, N = 1, 2, 4, 8, 16, per ray.
//
// What holds, and what does not, in this implementation:
// - The walk (the crossings visited) is the same for N and 2N: the slices do not depend on
//   the cells, and the walk stops at the first crossing past the nearest hit, which both
//   find. And a 2N cell is exactly a quarter of an N cell (du halves exactly, so the float
//   cell index of a point is floor(2y) where it was floor(y)), so the lists nest exactly
//   (SetStructureLemma36).
// - iAtt (attempted, distinct objects tested) per ray: never larger with 2N. Since the face
//   check (a listed object is tested only if the crossing point lies on its face, within
//   the tolerance) it is even equal for every N.
// - iAtt + iAvd per ray (objects encountered, as the statistics count them): never larger
//   with 2N either. The lookup takes every cell within the point tolerance e of the crossing
//   point, but a face listed in several of those cells is met only in the first of them (the
//   reference-cell rule), so the faces met at a crossing are those whose cells overlap the
//   tolerance window; the 2N cells overlapping it lie in N cells overlapping it, so the set
//   can only shrink, crossing by crossing. (Without the rule a crossing near a 2N boundary
//   met a face once per cell: up to four times with 2N, once with N.)
//   SetTheorem4.ObjectsEncounteredPerRayNeverIncrease checks it; StraddlesAFineBoundary
//   below remains for the looser check of the entries looked at.

// The point tolerance the tracer uses around a crossing point is kPointRel = 1e-6 of
// (|origin| + |t| + scale); the straddle check below takes four times that, to be safe.
constexpr float kStraddleRel = 4e-6f;

struct RayCounts {
    std::vector<uint64_t> tested, encountered, candidates;
};

RayCounts CountPerRay(const Scene& scene, const std::vector<Ray>& rays, int n, bool skip,
                      std::vector<Hit>* hits = nullptr) {
    const SetTracer set(scene, Count(n, n, false, skip).options);
    TraceContext ctx(scene.NumPrims());
    RayCounts c;
    if (hits) hits->clear();
    for (const Ray& r : rays) {
        const TraceCounters b = ctx.counters;
        const Hit h = set.Intersect(r, ctx);
        if (hits) hits->push_back(h);
        const uint64_t att = ctx.counters.attempted - b.attempted;
        const uint64_t avd = ctx.counters.avoided - b.avoided;
        const uint64_t rej = ctx.counters.rejectedByFace - b.rejectedByFace;
        c.tested.push_back(att);
        c.encountered.push_back(att + avd);
        c.candidates.push_back(att + avd + rej);
    }
    return c;
}

// Whether the ray crosses a slice, before `tStop`, within the tolerance of a boundary of the
// 2N x 2N cells that is not a boundary of the N x N cells (an odd 2N boundary).
bool StraddlesAFineBoundary(const SetStructure& fine, const Ray& r, float tStop) {
    const Vec3 inv = 1.0f / r.dir;
    const float oMag = std::max({std::abs(r.origin.x), std::abs(r.origin.y),
                                 std::abs(r.origin.z)});
    for (int a = 0; a < 3; ++a) {
        if (r.dir[a] == 0.0f) continue;
        const int u = (a + 1) % 3, v = (a + 2) % 3;
        for (uint32_t k = 0; k < fine.NumSlices(a); ++k) {
            const float t = (fine.Positions(a)[k] - r.origin[a]) * inv[a];
            const float e = kStraddleRel * (oMag + std::abs(t) + fine.Scale());
            if (t < r.t.min - e || t > tStop + e) continue;
            const CellGrid& g = fine.GetSlice(a, k).grid;
            for (int w = 0; w < 2; ++w) {
                const int axis = w == 0 ? u : v;
                const float p = r.origin[axis] + t * r.dir[axis];
                const float origin = w == 0 ? g.u0 : g.v0, inverse = w == 0 ? g.invDu : g.invDv;
                const uint32_t cells = w == 0 ? g.nu : g.nv;
                const float i0 = std::floor((p - e - origin) * inverse);
                const float i1 = std::floor((p + e - origin) * inverse);
                for (float i = std::max(i0 + 1.0f, 1.0f); i <= i1 && i < float(cells); ++i) {
                    if (std::fmod(i, 2.0f) == 1.0f) return true;  // an odd boundary
                }
            }
        }
    }
    return false;
}

struct Theorem4Scene {
    std::string name;
    Scene scene;
};

std::vector<Theorem4Scene> Theorem4Scenes() {
    std::vector<Theorem4Scene> scenes;
    for (int k = 0; k < 4; ++k) {
        RandomSceneOptions so;
        so.nPrims = k < 2 ? 200 : 600;
        so.seed = 77 + k;
        so.layout = k % 2 ? Layout::kClustered : Layout::kSpread;
        scenes.push_back({"random " + std::to_string(so.nPrims) +
                              (k % 2 ? " clustered" : " spread"),
                          testutil::RandomScene(so)});
    }
    for (const char* f : {"teapot_2", "gears_1", "balls_2", "rings_1"}) {
        const std::string path = std::string(SET_SOURCE_DIR) + "/tests/data/" + f + ".nff";
        scenes.push_back({f, BuildScene(LoadNff(path), BuildOptions{})});
    }
    return scenes;
}

std::vector<Ray> Theorem4Rays(const Scene& scene) {
    std::vector<Ray> rays = MixedRays(scene, 3000, 5);
    const std::vector<Ray> primary = testutil::PrimaryRays(scene, 32, 32);
    rays.insert(rays.end(), primary.begin(), primary.end());
    return rays;
}

// The unit sphere alone and the ray along +x through its centre line: the crossing of the
// slice x = -1 - d lies at (y, z) = (0, 0), the centre of the 1 x 1 cell and the corner of
// four 2 x 2 cells.
Ray Theorem4MinimalRay() { return Ray{Vec3(-5, 0, 0), Vec3(1, 0, 0), Interval{}}; }

TEST(SetTheorem4, ObjectsTestedPerRayNeverIncreaseWhenCellsDouble) {
    for (const Theorem4Scene& s : Theorem4Scenes()) {
        SCOPED_TRACE(s.name);
        const std::vector<Ray> rays = Theorem4Rays(s.scene);
        for (bool skip : {false, true}) {
            std::vector<RayCounts> counts;
            std::vector<std::vector<Hit>> hits(6);
            for (int k = 0; k < 6; ++k) {
                counts.push_back(CountPerRay(s.scene, rays, 1 << k, skip, &hits[k]));
            }
            for (int k = 0; k + 1 < 6; ++k) {
                SCOPED_TRACE("N = " + std::to_string(1 << k) + (skip ? " skip" : " no-skip"));
                const RayCounts &coarse = counts[k], &fine = counts[k + 1];
                const SetStructure fineSet(s.scene, Count(2 << k, 2 << k, false, skip).options);
                uint64_t coarseCandidates = 0, fineCandidates = 0;
                size_t nBad = 0, nUnexplained = 0, nEncounteredMore = 0;
                for (size_t i = 0; i < rays.size(); ++i) {
                    if (fine.tested[i] > coarse.tested[i] && nBad++ < 3) {
                        ADD_FAILURE() << "tests " << coarse.tested[i] << " -> " << fine.tested[i]
                                      << " for " << DescribeRay(rays[i]);
                    }
                    coarseCandidates += coarse.candidates[i];
                    fineCandidates += fine.candidates[i];
                    const bool more = fine.encountered[i] > coarse.encountered[i] ||
                                      fine.candidates[i] > coarse.candidates[i];
                    nEncounteredMore += fine.encountered[i] > coarse.encountered[i];
                    // Where more entries are met, a crossing straddles a new cell boundary.
                    const float tStop = hits[k][i].Valid() ? hits[k][i].t : rays[i].t.max;
                    if (more && !StraddlesAFineBoundary(fineSet, rays[i], tStop) &&
                        nUnexplained++ < 3) {
                        ADD_FAILURE() << "entries met " << coarse.candidates[i] << " -> "
                                      << fine.candidates[i] << ", encountered "
                                      << coarse.encountered[i] << " -> "
                                      << fine.encountered[i]
                                      << " without a crossing near a new cell boundary: "
                                      << DescribeRay(rays[i]);
                    }
                }
                EXPECT_LE(fineCandidates, coarseCandidates);
                RecordProperty(s.name + " N=" + std::to_string(1 << k) +
                                   (skip ? " skip" : "") + " rays encountering more",
                               std::to_string(nEncounteredMore));
            }
        }
    }
    // The minimal case: tested once with 1 x 1 and with 2 x 2 cells, met more often with 2 x 2.
    const Scene sphere = UnitSphereScene(0, DVec3(0.0), 1.0, 0);
    const std::vector<Ray> ray = {Theorem4MinimalRay()};
    const RayCounts one = CountPerRay(sphere, ray, 1, false), two = CountPerRay(sphere, ray, 2, false);
    EXPECT_EQ(one.tested[0], 1u);
    EXPECT_EQ(two.tested[0], 1u);
    EXPECT_TRUE(StraddlesAFineBoundary(SetStructure(sphere, Count(2, 2, false).options), ray[0],
                                       4.0f));
}

// Theorem 4 as the statistics count "objects encountered": iAtt + iAvd per ray. Fails: see
// the comment above. The minimal case: the unit sphere and the ray from (-5, 0, 0) along +x
// (a hit at t = 4) meet the sphere twice with 1 x 1 cells (the Initial_List, since the ray
// enters the box within the tolerance of the sphere's face, then the slice x = -1 - d) and
// five times with 2 x 2 (the crossing (0, 0) is the corner of four cells, each listing it).
TEST(SetTheorem4, ObjectsEncounteredPerRayNeverIncrease) {
    const Scene sphere = UnitSphereScene(0, DVec3(0.0), 1.0, 0);
    const std::vector<Ray> ray = {Theorem4MinimalRay()};
    EXPECT_LE(CountPerRay(sphere, ray, 2, false).encountered[0],
              CountPerRay(sphere, ray, 1, false).encountered[0])
        << DescribeRay(ray[0]);
    for (const Theorem4Scene& s : Theorem4Scenes()) {
        SCOPED_TRACE(s.name);
        const std::vector<Ray> rays = Theorem4Rays(s.scene);
        RayCounts coarse = CountPerRay(s.scene, rays, 1, false);
        for (int n = 2; n <= 32; n *= 2) {
            const RayCounts fine = CountPerRay(s.scene, rays, n, false);
            size_t nBad = 0;
            uint64_t sumCoarse = 0, sumFine = 0;
            for (size_t i = 0; i < rays.size(); ++i) {
                sumCoarse += coarse.encountered[i];
                sumFine += fine.encountered[i];
                if (fine.encountered[i] > coarse.encountered[i] && nBad++ < 3) {
                    ADD_FAILURE() << "N = " << n / 2 << ": " << coarse.encountered[i] << " -> "
                                  << fine.encountered[i] << " for " << DescribeRay(rays[i]);
                }
            }
            EXPECT_LE(sumFine, sumCoarse) << "N = " << n / 2;
            coarse = fine;
        }
    }
}

// ---------------------------------------------------------------------------------------
// iAtt and iAvd by hand, on the scene of set_structure_test.cpp: A, a unit sphere at
// (-2, 0, 0) (id 0); B, a unit sphere at (2, 0, 0) (id 1); C, the triangle (-1, 0, -1),
// (1, 0, -1), (0, 0, 1) in the plane y = 0 (id 2). Slices along x: A.lo -3-d, C.lo -1-d,
// A.hi -1+d, B.lo 1-d, C.hi 1+d, B.hi 3+d (d ~ 1.4e-5 near 1, 1.8e-5 near 3). Bypass and
// column skip off, so the walk visits every crossing (5.4.3).

using testutil::HandScene;

struct HandCount {
    Hit hit;
    uint64_t attempted, avoided, rejected;
};

HandCount TraceCounted(const Scene& scene, const SetOptions& o, const Ray& r, bool anyHit) {
    const SetTracer set(scene, o);
    TraceContext ctx(scene.NumPrims());
    HandCount c;
    if (anyHit) {
        c.hit.primId = set.Occluded(r, ctx) ? 0 : -1;
    } else {
        c.hit = set.Intersect(r, ctx);
    }
    c.attempted = ctx.counters.attempted;
    c.avoided = ctx.counters.avoided;
    c.rejected = ctx.counters.rejectedByFace;
    return c;
}

TEST(SetHandCounted, AttemptedAndAvoided) {
    const Scene scene = HandScene();
    ASSERT_EQ(scene.origin, DVec3(0.0));
    const Classical reference(scene);
    TraceContext refCtx(scene.NumPrims());
    const SetOptions grid4x2 = Count(4, 2, false, false).options;
    const SetOptions grid8x8 = Count(8, 8, false, false).options;

    // Ray 1: from (0, 0.3, 0.3) along +x, inside the box and in no extent (C's extent has
    // |y| <= 1.2e-5), so the Initial_List is empty. Crossings:
    //  x = 1 - d (B.lo), t ~ 1: the point (y, z) = (0.3, 0.3) is in cell (u 2, v 1) of 4 x 2
    //    (u = y in cells of 0.5 from -1, v = z in cells of 1), which lists B; B's face holds
    //    the point: test B, a hit at t = 2 - sqrt(1 - 0.18) = 1.0945 (attempted 1).
    //  x = 1 + d (C.hi), t ~ 1.00001 <= 1.0945: cell (2, 1) lists C (C's face, y across 0,
    //    marks u = 1, 2), but the point y = 0.3 is not on C's face: rejected by the face
    //    check, no test (rejected 1).
    //  x = 3 + d (B.hi), t ~ 3 > 1.0945: the walk stops.
    // So iAtt 1, iAvd 0, with one list entry rejected. With 8 x 8 cells y = 0.3 lies in u = 5
    // while C marks u = 3, 4 only: iAtt 1, iAvd 0, nothing rejected.
    {
        const Ray r{Vec3(0.0f, 0.3f, 0.3f), Vec3(1, 0, 0), Interval{}};
        const Hit expected = reference.Intersect(r, refCtx);
        ASSERT_EQ(expected.primId, 1);
        EXPECT_NEAR(expected.t, 2.0 - std::sqrt(0.82), 1e-5);
        const HandCount c = TraceCounted(scene, grid4x2, r, false);
        EXPECT_EQ(c.hit.primId, 1);
        EXPECT_EQ(c.hit.t, expected.t);
        EXPECT_EQ(c.attempted, 1u);
        EXPECT_EQ(c.avoided, 0u);
        EXPECT_EQ(c.rejected, 1u);
        const HandCount f = TraceCounted(scene, grid8x8, r, false);
        EXPECT_EQ(f.attempted, 1u);
        EXPECT_EQ(f.avoided, 0u);
        EXPECT_EQ(f.rejected, 0u);
        // Occluded stops at B's hit, the first test: iAtt 1.
        const HandCount o = TraceCounted(scene, grid4x2, r, true);
        EXPECT_EQ(o.hit.primId, 0);
        EXPECT_EQ(o.attempted, 1u);
        EXPECT_EQ(o.avoided, 0u);
    }
    // Ray 2: from (0, 0.95, 0.95) along -x: in no extent. Crossings, going down in x:
    //  x = -1 + d (A.hi), t ~ 1: (0.95, 0.95) in cell (3, 1), listing A; on A's face: test A,
    //    a miss (the line is sqrt(0.95^2 + 0.95^2) = 1.34 from A's centre) (attempted 1).
    //  x = -1 - d (C.lo): cell (3, 1) is empty on C's slices (C marks u = 1, 2).
    //  x = -3 - d (A.lo), t ~ 3: cell (3, 1) lists A again: the mailbox avoids it
    //    (avoided 1). No slice is left.
    // iAtt 1, iAvd 1, a miss; the same with 8 x 8 (A fills every cell of its slices).
    {
        const Ray r{Vec3(0.0f, 0.95f, 0.95f), Vec3(-1, 0, 0), Interval{}};
        EXPECT_FALSE(reference.Intersect(r, refCtx).Valid());
        for (const SetOptions& o : {grid4x2, grid8x8}) {
            const HandCount c = TraceCounted(scene, o, r, false);
            EXPECT_FALSE(c.hit.Valid());
            EXPECT_EQ(c.attempted, 1u);
            EXPECT_EQ(c.avoided, 1u);
            EXPECT_EQ(c.rejected, 0u);
        }
    }
    // Ray 3: from (-2, 0.5, 0.3) (inside A) along +z. The Initial_List holds A (its extent
    // contains the origin; C's extent has x >= -1 - d): test A, no hit (a ray from inside an
    // opaque sphere meets its back face only) (attempted 1). Crossings:
    //  z = 1 + d (the hi faces of A, B, C), t ~ 0.7: (x, y) = (-2, 0.5) is in cell (u 0, v 1)
    //    of 4 x 2 (u = x in cells of 1.5 from -3, v = y in cells of 1 from -1), which lists
    //    A only: avoided 1. No slice is left.
    // iAtt 1, iAvd 1, a miss.
    // The same ray from (-2, 0.5, 0) gives the same counts although the Initial_List's
    // locator has 4 x 2 x 2 bins (about one per object: a bin side of cbrt(24 / 3) = 2, and
    // ceil(6.00004 / 2) = 4 along x), so a bin boundary lies at z = 0 and the tolerance box
    // around the origin spans both bins: the locator reports A from the first of them only.
    // iAtt 1, iAvd 1.
    for (const float z : {0.3f, 0.0f}) {
        const Ray r{Vec3(-2.0f, 0.5f, z), Vec3(0, 0, 1), Interval{}};
        EXPECT_FALSE(reference.Intersect(r, refCtx).Valid());
        const HandCount c = TraceCounted(scene, grid4x2, r, false);
        EXPECT_FALSE(c.hit.Valid());
        EXPECT_EQ(c.attempted, 1u) << "z " << z;
        EXPECT_EQ(c.avoided, 1u) << "z " << z;
        EXPECT_EQ(c.rejected, 0u) << "z " << z;
    }
    // With the column skip, the same tests are made (it skips only crossings with nothing
    // in the ray's column); at most fewer entries are rejected.
    for (const Ray& r : {Ray{Vec3(0.0f, 0.3f, 0.3f), Vec3(1, 0, 0), Interval{}},
                         Ray{Vec3(0.0f, 0.95f, 0.95f), Vec3(-1, 0, 0), Interval{}}}) {
        const HandCount plain = TraceCounted(scene, grid4x2, r, false);
        const HandCount skip = TraceCounted(scene, Count(4, 2, false, true).options, r, false);
        EXPECT_EQ(skip.attempted, plain.attempted);
        EXPECT_EQ(skip.avoided, plain.avoided);
        EXPECT_LE(skip.rejected, plain.rejected);
    }
}

// ---------------------------------------------------------------------------------------
// Incremental insertion (5.9.1): a tracer built over some primitives and given the rest by
// Insert, in batches, traces exactly as one built over all of them (and as the brute force);
// in between, it traces exactly as the brute force over the primitives inserted so far.
TEST(SetInsertTrace, InsertThenTraceEqualsBuildThenTrace) {
    RandomSceneOptions so;
    so.nPrims = 400;
    so.seed = 61;
    so.degenerateFraction = 0.05;
    const Scene scene = testutil::RandomScene(so);
    std::vector<uint32_t> order(scene.NumPrims());
    for (uint32_t id = 0; id < order.size(); ++id) order[id] = id;
    Rng rng(61);
    for (size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng.Below(i)]);
    const std::vector<uint32_t> first(order.begin(), order.begin() + 150);
    const std::vector<uint32_t> second(order.begin() + 150, order.begin() + 300);
    const std::vector<uint32_t> third(order.begin() + 300, order.end());

    std::vector<Ray> rays = MixedRays(scene, 3000, 61);
    const std::vector<Ray> primary = testutil::PrimaryRays(scene, 48, 48);
    rays.insert(rays.end(), primary.begin(), primary.end());
    const Reference all = BruteForce(scene, rays);

    // The brute force over the first batch only: the others flagged degenerate.
    Scene firstOnly = scene;
    std::vector<char> inFirst(scene.NumPrims(), 0);
    for (uint32_t id : first) inFirst[id] = 1;
    for (uint32_t id = 0; id < scene.NumPrims(); ++id) {
        if (!inFirst[id]) firstOnly.prims[id].flags |= kDegenerate;
    }
    const Reference partial = BruteForce(firstOnly, rays, 0);

    for (const Config& c : {Count(8, 8, false, false), Count(3, 5, true, true),
                            Sized(CellSizing::kFixed, 16, false, true),
                            Sized(CellSizing::kVarying, 64, true, true)}) {
        SCOPED_TRACE(c.name);
        SetTracer grown(scene, c.options, first);
        {
            SCOPED_TRACE("first batch only");
            ExpectTracerMatches(grown, partial.rays, partial.nearest, partial.occluded);
        }
        grown.Insert(second);
        grown.Insert(third);
        const SetTracer built(scene, c.options);
        const SetStats &g = grown.Structure().Stats(), &b = built.Structure().Stats();
        for (int a = 0; a < 3; ++a) EXPECT_EQ(g.slices[a], b.slices[a]);
        EXPECT_EQ(g.duplicatesRemoved, b.duplicatesRemoved);
        EXPECT_EQ(g.cells, b.cells);
        EXPECT_EQ(g.emptyCells, b.emptyCells);
        EXPECT_EQ(g.references, b.references);
        // The blank boxes (and so the bytes and the steps) may differ: Insert searches again
        // only the boxes the new extents reach into.
        const bool sameBlanks = !c.options.blankBypass;
        if (sameBlanks) {
            EXPECT_EQ(grown.Bytes(), built.Bytes());
        }
        ExpectTracerMatches(grown, all.rays, all.nearest, all.occluded);
        // Hit maps and counters equal the one-build tracer's, ray by ray.
        TraceContext c1(scene.NumPrims()), c2(scene.NumPrims());
        EXPECT_EQ(CompareHits(all.rays, testutil::TraceNearest(built, all.rays, c1),
                              testutil::TraceNearest(grown, all.rays, c2)),
                  "");
        EXPECT_EQ(c1.counters.attempted, c2.counters.attempted);
        if (sameBlanks) {
            EXPECT_EQ(c1.counters.avoided, c2.counters.avoided);
            EXPECT_EQ(c1.counters.steps, c2.counters.steps);
        }
    }
}

}  // namespace
}  // namespace setmpi
