// The bricks of the brick walk (set/bricks.h), checked against an independent computation in
// double: every face is listed in every fine box that a point within half the margin of the
// face lies in, which is what the walk's correctness argument needs; and the lists are
// sorted along their axis, which its early stop needs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "support/random_scenes.h"
#include "common/accel/classical.h"
#include "common/set/tracer.h"
#include "support/set_test_rays.h"

namespace setmpi {
namespace {

using testutil::Layout;
using testutil::RandomScene;
using testutil::RandomSceneOptions;
using testutil::Rng;

// The box of a grid along one axis holding coordinate x, in double, clamped like the walk.
uint32_t BoxAlong(const BoxGrid& g, int a, double x) {
    const double k = std::floor((x - double(g.lo[a])) / double(g.size[a]));
    return uint32_t(std::clamp(k, 0.0, double(g.n[a] - 1)));
}

// Whether the fine box holding p lists face `kind` of `id`.
bool Listed(const BrickIndex& b, const double p[3], int kind, uint32_t id) {
    uint32_t c[3], f[3];
    for (int a = 0; a < 3; ++a) c[a] = BoxAlong(b.coarse, a, p[a]);
    const BrickIndex::Fine& fine = b.fine[b.coarse.Index(c)];
    for (int a = 0; a < 3; ++a) f[a] = BoxAlong(fine.grid, a, p[a]);
    const size_t slot = kFaceKinds * (fine.firstBox + fine.grid.Index(f)) + size_t(kind);
    for (const FaceRecord& r : b.List(slot)) {
        if (r.primId == id) return true;
    }
    return false;
}

void ExpectEveryFaceListedNearItself(const Scene& scene, const std::string& what,
                                     BrickGrid grid) {
    SCOPED_TRACE(what);
    SetOptions options;
    options.brickGrid = grid;
    const SetTracer tracer(scene, options);
    const BrickIndex& b = tracer.Bricks();
    const SetStructure& set = tracer.Structure();
    ASSERT_FALSE(b.start.empty());
    const double delta = 0.5 * double(b.margin);
    Rng rng(7);
    size_t missing = 0, checked = 0;
    for (uint32_t id : set.InsertedIds()) {
        const Aabb& x = set.Extents()[id];
        for (int a = 0; a < 3; ++a) {
            const int u = AxisU(a), v = AxisV(a);
            for (int side = 0; side < 2; ++side) {
                const int kind = 2 * a + side;
                // The corners, the middle and random points of the face.
                std::vector<std::pair<double, double>> uv = {
                    {x.lo[u], x.lo[v]}, {x.lo[u], x.hi[v]}, {x.hi[u], x.lo[v]},
                    {x.hi[u], x.hi[v]}, {0.5 * (x.lo[u] + x.hi[u]), 0.5 * (x.lo[v] + x.hi[v])}};
                for (int r = 0; r < 3; ++r) {
                    uv.emplace_back(rng.Uniform(x.lo[u], x.hi[u]), rng.Uniform(x.lo[v], x.hi[v]));
                }
                for (const auto& [pu, pv] : uv) {
                    for (int m = 0; m < 27; ++m) {
                        const int off[3] = {m % 3 - 1, (m / 3) % 3 - 1, m / 9 - 1};
                        double p[3];
                        p[a] = double(side ? x.hi[a] : x.lo[a]) + off[0] * delta;
                        p[u] = pu + off[1] * delta;
                        p[v] = pv + off[2] * delta;
                        ++checked;
                        if (!Listed(b, p, kind, id)) ++missing;
                    }
                }
            }
        }
    }
    EXPECT_EQ(missing, 0u) << "of " << checked << " points near faces";
    // Sorted in the order their readers cross them: lower faces ascending, upper faces
    // descending along the axis; ties by id.
    for (size_t k = 0; k + 1 < b.start.size(); ++k) {
        const bool upper = (k % kFaceKinds) % 2 == 1;
        // Four records a block: padding only at the end of a list's last block.
        for (uint32_t i = b.start[k]; i < b.start[k + 1]; ++i) {
            const bool last = i + 1 == b.start[k + 1];
            ASSERT_TRUE(b.blocks[i].Real(0)) << "list " << k;
            for (int l = 1; l < kBlockLanes; ++l) {
                if (!last || b.blocks[i].Real(l)) {
                    ASSERT_TRUE(b.blocks[i].Real(l) && b.blocks[i].Real(l - 1)) << "list " << k;
                }
            }
        }
        const std::vector<FaceRecord> list = b.List(k);
        for (size_t i = 1; i < list.size(); ++i) {
            const FaceRecord& p = list[i - 1];
            const FaceRecord& q = list[i];
            const bool before = upper ? p.pos > q.pos : p.pos < q.pos;
            ASSERT_TRUE(before || (p.pos == q.pos && p.primId < q.primId)) << "list " << k;
        }
    }
}

TEST(SetBricks, EveryFaceListedNearItself) {
    uint64_t seed = 300;
    for (Layout layout : {Layout::kSpread, Layout::kClustered}) {
        for (size_t n : {1, 20, 500, 3000}) {
            RandomSceneOptions so;
            so.nPrims = n;
            so.seed = ++seed;
            so.layout = layout;
            so.axisAlignedFraction = 0.3;
            for (BrickGrid grid : {BrickGrid::kCoarse, BrickGrid::kFine}) {
                ExpectEveryFaceListedNearItself(RandomScene(so), "n=" + std::to_string(n), grid);
            }
        }
    }
}

// The box fills with the fine grids: every coarse box is covered by its fine grid, so a point
// located in a coarse box finds a fine box of its own, not a clamped neighbour.
TEST(SetBricks, FineGridsCoverTheirCoarseBoxes) {
    RandomSceneOptions so;
    so.nPrims = 2000;
    so.seed = 11;
    so.layout = Layout::kClustered;
    const SetTracer tracer(RandomScene(so), SetOptions{});
    const BrickIndex& b = tracer.Bricks();
    uint32_t c[3];
    for (c[2] = 0; c[2] < b.coarse.n[2]; ++c[2]) {
        for (c[1] = 0; c[1] < b.coarse.n[1]; ++c[1]) {
            for (c[0] = 0; c[0] < b.coarse.n[0]; ++c[0]) {
                const BoxGrid& g = b.fine[b.coarse.Index(c)].grid;
                for (int a = 0; a < 3; ++a) {
                    const double lo = double(b.coarse.lo[a]) + c[a] * double(b.coarse.size[a]);
                    const double hi = lo + double(b.coarse.size[a]);
                    EXPECT_NEAR(g.lo[a], lo, 1e-5 * (std::abs(lo) + 1));
                    EXPECT_NEAR(double(g.lo[a]) + g.n[a] * double(g.size[a]), hi,
                                1e-5 * (std::abs(hi) + 1));
                }
            }
        }
    }
}

// The same index for any number of threads, byte for byte (each thread's part of the faces
// lands in each list after the part before it, then every list is sorted).
TEST(SetBricks, ThreadsBuildTheSameIndex) {
    RandomSceneOptions so;
    so.nPrims = 6000;  // 36,000 faces: enough for three parts
    so.seed = 41;
    so.layout = Layout::kClustered;
    so.axisAlignedFraction = 0.3;
    const Scene scene = RandomScene(so);
    const SetStructure set(scene, SetOptions{}, SetStructure::DeferSlices{});
    const std::vector<ExtentPiece> pieces = ExtentPieces(set, false);
    const BrickIndex one = BuildBrickIndex(pieces, set.Box(), set.Scale(), kBrickSizingCoarse, 1);
    const BrickIndex listed = BuildBrickIndex(ExtentFaces(pieces), set.Box(), set.Scale(),
                                              kBrickSizingCoarse, 1);
    for (int threads : {2, 3}) {
        const BrickIndex many =
            BuildBrickIndex(pieces, set.Box(), set.Scale(), kBrickSizingCoarse, threads);
        ASSERT_EQ(many.start, one.start) << threads;
        ASSERT_EQ(many.blocks.size(), one.blocks.size()) << threads;
        EXPECT_EQ(std::memcmp(many.blocks.data(), one.blocks.data(),
                              one.blocks.size() * sizeof(FaceBlock)), 0) << threads;
        EXPECT_EQ(many.nRecords, one.nRecords);
    }
    // The faces made first (ExtentFaces) or read off the pieces: the same index.
    ASSERT_EQ(listed.start, one.start);
    EXPECT_EQ(std::memcmp(listed.blocks.data(), one.blocks.data(),
                          one.blocks.size() * sizeof(FaceBlock)), 0);
}

// A budget: the faces per fine box doubled until the index fits, each step lighter; the
// smallest index when none fits; and every index still lists each face near itself.
TEST(SetBricks, BudgetPicksTheFastestThatFits) {
    RandomSceneOptions so;
    so.nPrims = 3000;
    so.seed = 43;
    const Scene scene = RandomScene(so);
    const SetStructure set(scene, SetOptions{}, SetStructure::DeferSlices{});
    const std::vector<ExtentPiece> pieces = ExtentPieces(set, false);
    std::vector<size_t> bytes;
    for (double fpb = kBrickSizingCoarse.facesPerFineBox; fpb <= kMaxFacesPerFineBox; fpb *= 2) {
        BrickSizing s = kBrickSizingCoarse;
        s.facesPerFineBox = fpb;
        const BrickIndex b = BuildBrickIndex(pieces, set.Box(), set.Scale(), s);
        EXPECT_EQ(b.facesPerFineBox, float(fpb));
        bytes.push_back(b.Bytes());
    }
    ASSERT_GE(bytes.size(), 3u);
    for (size_t i = 1; i < bytes.size(); ++i) EXPECT_LT(bytes[i], bytes[i - 1]) << i;
    // Just room for the third: the first two are over, the third fits.
    const BrickIndex third = BuildBrickIndexWithin(pieces, set.Box(), set.Scale(),
                                                   kBrickSizingCoarse, bytes[2], 2);
    EXPECT_EQ(third.facesPerFineBox, float(4 * kBrickSizingCoarse.facesPerFineBox));
    EXPECT_EQ(third.Bytes(), bytes[2]);
    const BrickIndex none = BuildBrickIndexWithin(pieces, set.Box(), set.Scale(),
                                                  kBrickSizingCoarse, 1, 1);
    EXPECT_EQ(none.facesPerFineBox, float(kMaxFacesPerFineBox));
    const BrickIndex all = BuildBrickIndexWithin(pieces, set.Box(), set.Scale(),
                                                 kBrickSizingCoarse, bytes[0], 1);
    EXPECT_EQ(all.facesPerFineBox, float(kBrickSizingCoarse.facesPerFineBox));
}

// One rule for the one process and the AUs: auto quadruples the faces a fine box from
// kLargeScenePieces on; fast never does; a byte budget starts its search from the base.
TEST(SetBricks, SizingForFollowsTheBudget) {
    SetOptions o;
    const double base = kBrickSizingCoarse.facesPerFineBox;
    EXPECT_EQ(SizingFor(o, kLargeScenePieces - 1, BrickGrid::kCoarse).facesPerFineBox, base);
    EXPECT_EQ(SizingFor(o, kLargeScenePieces, BrickGrid::kCoarse).facesPerFineBox, 4 * base);
    EXPECT_EQ(SizingFor(o, kLargeScenePieces, BrickGrid::kFine).facesPerCoarseBox,
              kBrickSizingFine.facesPerCoarseBox);
    o.budget = SetBudget::kFast;
    EXPECT_EQ(SizingFor(o, 10 * kLargeScenePieces, BrickGrid::kCoarse).facesPerFineBox, base);
    o.budget = SetBudget::kBytes;
    EXPECT_EQ(SizingFor(o, 10 * kLargeScenePieces, BrickGrid::kCoarse).facesPerFineBox, base);
}

// From kLargeScenePieces on, auto keeps the whole structure within kAutoBytesPerPrim a
// primitive and says so; spheres (whose cubical extents reach the most boxes) need the larger
// boxes for it. Below, auto sets no bound.
TEST(SetBricks, AutoKeepsLargeScenesWithinTheirBytes) {
    RandomSceneOptions so;
    so.nPrims = kLargeScenePieces + 5000;
    so.seed = 53;
    so.kinds = testutil::KindWeights::Only(PrimKind::kSphere);
    so.minSize = 0.002;
    so.maxSize = 0.01;
    const Scene scene = RandomScene(so);
    const SetTracer tracer(scene, SetOptions{});
    EXPECT_EQ(tracer.BudgetBytes(), kAutoBytesPerPrim * scene.NumPrims());
    EXPECT_LE(tracer.Bytes(), tracer.BudgetBytes());
    SetOptions fast;
    fast.budget = SetBudget::kFast;
    const SetTracer unbounded(scene, fast);
    EXPECT_EQ(unbounded.BudgetBytes(), 0u);
    EXPECT_GT(unbounded.Bytes(), tracer.Bytes());
    so.nPrims = 2000;
    EXPECT_EQ(SetTracer(RandomScene(so), SetOptions{}).BudgetBytes(), 0u);
}

// Coarser bricks (a budget, or a large scene under auto) walk to brute force's hits.
TEST(SetBricks, EveryBudgetTracesExactly) {
    RandomSceneOptions so;
    so.nPrims = 1500;
    so.seed = 47;
    so.layout = Layout::kClustered;
    const Scene scene = RandomScene(so);
    const Classical brute(scene);
    for (uint64_t budget : {uint64_t(1), uint64_t(1) << 40}) {
        SetOptions o;
        o.budget = SetBudget::kBytes;
        o.budgetBytes = budget;
        const SetTracer tracer(scene, o);
        EXPECT_EQ(tracer.Bricks().facesPerFineBox,
                  float(budget == 1 ? kMaxFacesPerFineBox : kBrickSizingCoarse.facesPerFineBox));
        TraceContext a(scene.NumPrims()), b(scene.NumPrims());
        size_t differ = 0;
        for (const Ray& ray : testutil::MixedRays(scene, 4000, 5)) {
            const Hit h = tracer.Intersect(ray, a), r = brute.Intersect(ray, b);
            differ += h.primId != r.primId || h.t != r.t;
        }
        EXPECT_EQ(differ, 0u) << budget;
    }
}

}  // namespace
}  // namespace setmpi
