// SET inside an octree (set/set_octree.h, dissertation 8.4) against brute force: the same
// primitive and bit-identical t for every ray's nearest hit, the same answer for Occluded, with
// cubical extents and with every marking, on spread and clustered scenes, with buckets small
// enough for deep trees and objects large enough to be tested once per ray (Spread).
#include <gtest/gtest.h>

#include "common/geometry/primitives.h"
#include "common/set/set_octree.h"
#include "support/random_scenes.h"
#include "support/set_test_rays.h"

namespace setmpi {
namespace {

using testutil::Layout;
using testutil::RandomSceneOptions;

struct Case {
    size_t nPrims;
    Layout layout;
    double maxSize;
    int bucket;
};

TEST(SetOctreeExact, MatchesBruteForceWithEveryMarking) {
    const Case cases[] = {
        {300, Layout::kSpread, 0.05, 4},     {300, Layout::kClustered, 0.03, 8},
        {2000, Layout::kSpread, 0.02, 64},   {2000, Layout::kClustered, 0.03, 32},
        {200, Layout::kSpread, 0.6, 4},  // large objects: some in more than 16 leaves
    };
    uint64_t seed = 70;
    size_t spread = 0, deep = 0;
    for (const Case& c : cases) {
        RandomSceneOptions so;
        so.nPrims = c.nPrims;
        so.seed = ++seed;
        so.layout = c.layout;
        so.maxSize = c.maxSize;
        so.degenerateFraction = 0.03;
        const Scene scene = testutil::RandomScene(so);
        const std::vector<Ray> rays = testutil::MixedRays(scene, 3000, seed);
        const testutil::BruteAnswers brute = testutil::BruteForceAnswers(scene, rays);
        const std::vector<Hit>& want = brute.nearest;
        const std::vector<char>& wantOccluded = brute.occluded;
        for (const uint8_t marking : {uint8_t(0), kMarkAll}) {
            SetOptions set;
            set.marking = marking;
            OctreeOptions tree;
            tree.maxHeight = 6;
            tree.bucketSize = c.bucket;
            const SetOctree both(scene, set, tree);
            spread += both.Spread().size();
            deep += both.Levels().size() > 2;
            TraceContext ctx(scene.NumPrims());
            const std::string what = "n=" + std::to_string(c.nPrims) + " seed=" +
                                     std::to_string(seed) + " marking " + MarkingName(marking);
            EXPECT_EQ(testutil::CompareHits(rays, want, testutil::TraceNearest(both, rays, ctx)), "")
                << what;
            EXPECT_EQ(testutil::TraceOccluded(both, rays, ctx), wantOccluded) << what;
            // One ray counted per query, whatever the leaves' SETs count.
            EXPECT_EQ(ctx.counters.rays, 2 * rays.size()) << what;
        }
    }
    EXPECT_GT(spread, 0u);  // the once-per-ray path was taken
    EXPECT_GT(deep, 0u);    // and trees of several levels
}

TEST(SetOctree, SubSceneKeepsEveryPrimitivesTest) {
    RandomSceneOptions so;
    so.nPrims = 400;
    so.seed = 9;
    const Scene scene = testutil::RandomScene(so);
    std::vector<uint32_t> ids;
    for (uint32_t id = 1; id < scene.NumPrims(); id += 3) ids.push_back(id);
    const Scene sub = SubScene(scene, ids.data(), ids.size());
    ASSERT_EQ(sub.NumPrims(), ids.size());
    const std::vector<Ray> rays = testutil::MixedRays(scene, 2000, 3);
    size_t hits = 0;
    for (const Ray& ray : rays) {
        for (size_t k = 0; k < ids.size(); ++k) {
            float t0 = 0, t1 = 0;
            const bool h0 = IntersectPrimitive(scene, ids[k], ray, t0);
            const bool h1 = IntersectPrimitive(sub, uint32_t(k), ray, t1);
            ASSERT_EQ(h0, h1);
            if (h0) {
                ASSERT_EQ(t0, t1);
                ++hits;
            }
        }
    }
    EXPECT_GT(hits, 100u);
}

}  // namespace
}  // namespace setmpi
