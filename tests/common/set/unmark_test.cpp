// Unmarking (--repeat-check unmark, dissertation 8.8) against the mailbox: the slice walk
// gives brute force's hits with it, tests exactly the objects the mailbox lets it test (each
// once a ray, at the same crossing), counts the deleted entries it meets, and leaves every
// thread's scratch copy of the lists as the original after each ray.
#include <gtest/gtest.h>

#include <vector>

#include "common/set/tracer.h"
#include "support/random_scenes.h"
#include "support/set_test_rays.h"

namespace setmpi {
namespace {

using testutil::RandomSceneOptions;

SetOptions Options(RepeatCheck check, CellStore store, uint8_t marking) {
    SetOptions o;
    o.walk = SetWalk::kSlices;
    o.cellStore = store;
    o.marking = marking;
    o.repeatCheck = check;
    return o;
}

// The slices' object lists, slice after slice: what a fresh scratch copy holds.
std::vector<uint32_t> OriginalLists(const SetStructure& set) {
    std::vector<uint32_t> all;
    for (int a = 0; a < 3; ++a)
        for (uint32_t k = 0; k < set.NumSlices(a); ++k)
            all.insert(all.end(), set.GetSlice(a, k).ids.begin(), set.GetSlice(a, k).ids.end());
    return all;
}

TEST(RepeatCheckUnmark, SliceWalkMatchesBruteForceAndTheMailboxsTests) {
    for (const testutil::LayoutCase& c : testutil::SpreadAndClustered(700, 21, 3000)) {
        const Scene& scene = c.scene;
        const std::vector<Ray>& rays = c.rays;
        const std::vector<Hit>& want = c.brute.nearest;
        const std::vector<char>& wantOccluded = c.brute.occluded;
        for (const CellStore store : {CellStore::kArray, CellStore::kQuadtree}) {
            for (const uint8_t marking : {uint8_t(0), uint8_t(kMarkSphere | kMarkPlane)}) {
                const std::string what = std::string(store == CellStore::kArray ? "array" : "quadtree") +
                                         ", marking " + MarkingName(marking);
                const SetTracer mailbox(scene, Options(RepeatCheck::kMailbox, store, marking));
                const SetTracer unmark(scene, Options(RepeatCheck::kUnmark, store, marking));
                TraceContext mctx(scene.NumPrims()), uctx(scene.NumPrims());
                EXPECT_EQ(testutil::CompareHits(rays, want, testutil::TraceNearest(unmark, rays, uctx)), "")
                    << what;
                EXPECT_EQ(testutil::TraceOccluded(unmark, rays, uctx), wantOccluded) << what;
                testutil::TraceNearest(mailbox, rays, mctx);
                testutil::TraceOccluded(mailbox, rays, mctx);
                // Each object is tested at its first crossing that passes the face check, by
                // either means: the same tests, the same marks consulted.
                EXPECT_EQ(uctx.counters.attempted, mctx.counters.attempted) << what;
                EXPECT_EQ(uctx.counters.skippedByMarks, mctx.counters.skippedByMarks) << what;
                EXPECT_GT(uctx.counters.avoided, 0u) << what;
                // After every ray, nearest or any-hit, the scratch copy is the original again.
                EXPECT_EQ(uctx.unmarkLists, OriginalLists(unmark.Structure())) << what;
                EXPECT_TRUE(uctx.unmarkedIds.empty()) << what;
            }
        }
    }
}

TEST(RepeatCheckUnmark, AContextServesTwoStructuresInTurn) {
    RandomSceneOptions so;
    so.nPrims = 300;
    so.seed = 23;
    const Scene scene = testutil::RandomScene(so);
    const std::vector<Ray> rays = testutil::MixedRays(scene, 500, so.seed);
    const std::vector<Hit> want = testutil::BruteForceAnswers(scene, rays).nearest;
    // Different cells, so different lists: the context's copy must follow the structure.
    SetOptions coarse = Options(RepeatCheck::kUnmark, CellStore::kArray, 0);
    coarse.sizing = CellSizing::kCount;
    coarse.cellsU = coarse.cellsV = 2;
    const SetTracer a(scene, coarse);
    const SetTracer b(scene, Options(RepeatCheck::kUnmark, CellStore::kArray, 0));
    TraceContext ctx(scene.NumPrims());
    for (size_t i = 0; i < rays.size(); ++i) {
        const SetTracer& set = i % 2 ? a : b;
        const Hit got = set.Intersect(rays[i], ctx);
        ASSERT_EQ(got.primId, want[i].primId) << "ray " << i;
    }
}

}  // namespace
}  // namespace setmpi
