// Incremental insertion (dissertation 5.9.1): primitives added to a built SET structure give
// the structure, and the hits, that building with all of them at once gives.
#include <gtest/gtest.h>

#include "common/accel/classical.h"
#include "support/random_scenes.h"
#include "common/set/tracer.h"

namespace setmpi {
namespace {

using testutil::RandomRayOptions;
using testutil::RandomRays;
using testutil::RandomScene;
using testutil::RandomSceneOptions;

void ExpectSameStructure(const SetStructure& a, const SetStructure& b) {
    for (int axis = 0; axis < 3; ++axis) {
        ASSERT_EQ(a.Positions(axis), b.Positions(axis)) << "axis " << axis;
        for (uint32_t k = 0; k < a.NumSlices(axis); ++k) {
            const Slice& sa = a.GetSlice(axis, k);
            const Slice& sb = b.GetSlice(axis, k);
            ASSERT_EQ(sa.cellStart, sb.cellStart) << "axis " << axis << " slice " << k;
            ASSERT_EQ(sa.ids, sb.ids) << "axis " << axis << " slice " << k;
        }
    }
    EXPECT_EQ(a.Stats().duplicatesRemoved, b.Stats().duplicatesRemoved);
    EXPECT_EQ(a.Stats().cells, b.Stats().cells);
    EXPECT_EQ(a.Stats().emptyCells, b.Stats().emptyCells);
    // Blank boxes may differ: Insert searches again only those the new extents reach into.
}

TEST(SetInsert, InsertThenTraceEqualsBuildThenTrace) {
    for (int variant = 0; variant < 4; ++variant) {
        // The brick walk, and the slice walk over each sizing.
        const CellSizing sizing = variant == 0 ? CellSizing::kVarying : CellSizing(variant - 1);
        RandomSceneOptions so;
        so.nPrims = 400;
        so.seed = 77 + uint64_t(variant);
        const Scene scene = RandomScene(so);
        SetOptions options;
        options.walk = variant == 0 ? SetWalk::kBricks : SetWalk::kSlices;
        options.sizing = sizing;

        // Half the primitives first (every other id), the rest in two later batches.
        std::vector<uint32_t> first, second, third;
        for (uint32_t id = 0; id < scene.NumPrims(); ++id) {
            (id % 2 == 0 ? first : (id % 3 == 0 ? second : third)).push_back(id);
        }
        SetTracer built(scene, options);
        SetTracer grown(scene, options, first);
        grown.Insert(second);
        grown.Insert(third);
        ExpectSameStructure(built.BuiltStructure(), grown.Structure());

        RandomRayOptions ro;
        ro.seed = 5;
        const auto rays = RandomRays(scene, 20000, ro);
        TraceContext c1(scene.NumPrims()), c2(scene.NumPrims()), c3(scene.NumPrims());
        const auto expected = testutil::TraceNearest(Classical(scene), rays, c1);
        EXPECT_EQ(testutil::CompareHits(rays, expected, testutil::TraceNearest(built, rays, c2)),
                  "");
        EXPECT_EQ(testutil::CompareHits(rays, expected, testutil::TraceNearest(grown, rays, c3)),
                  "");
    }
}

TEST(SetInsert, PartialStructureTracesOnlyWhatWasInserted) {
    RandomSceneOptions so;
    so.nPrims = 200;
    so.seed = 9;
    const Scene scene = RandomScene(so);
    std::vector<uint32_t> some;
    for (uint32_t id = 0; id < scene.NumPrims(); id += 4) some.push_back(id);
    SetTracer partial(scene, SetOptions{}, some);
    RandomRayOptions ro;
    ro.seed = 3;
    const auto rays = RandomRays(scene, 5000, ro);
    TraceContext ctx(scene.NumPrims());
    for (const Hit& h : testutil::TraceNearest(partial, rays, ctx)) {
        if (h.Valid()) {
            EXPECT_EQ(h.primId % 4, 0) << "a primitive that was never inserted";
        }
    }
}

}  // namespace
}  // namespace setmpi
