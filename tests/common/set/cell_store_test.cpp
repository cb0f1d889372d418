// The quadtree cell store (--cell-store quadtree, dissertation 8.5) against the array: every
// cell of every slice gets the same object list through the quadtree, under every cell sizing;
// it takes less room where most cells are empty; and the slice walk over it gives brute force's
// hits, cubical and with the markings the slice walk takes.
#include <gtest/gtest.h>

#include <vector>

#include "common/set/tracer.h"
#include "support/random_scenes.h"
#include "support/set_test_rays.h"

namespace setmpi {
namespace {

using testutil::Layout;
using testutil::RandomSceneOptions;

std::vector<uint32_t> List(const Slice& s, uint32_t i, uint32_t j, uint64_t& levels) {
    uint32_t begin, end;
    s.CellRange(i, j, begin, end, levels);
    return std::vector<uint32_t>(s.ids.begin() + begin, s.ids.begin() + end);
}

SetOptions Options(CellSizing sizing, CellStore store) {
    SetOptions o;
    o.walk = SetWalk::kSlices;
    o.sizing = sizing;
    o.cellStore = store;
    return o;
}

TEST(CellStoreQuadtree, EveryCellListsWhatTheArrayLists) {
    size_t cells = 0, emptyCells = 0, quadBytes = 0, arrayBytes = 0;
    uint64_t levels = 0;
    for (const Layout layout : {Layout::kSpread, Layout::kClustered}) {
        RandomSceneOptions so;
        so.nPrims = 600;
        so.seed = layout == Layout::kSpread ? 3 : 4;
        so.layout = layout;
        const Scene scene = testutil::RandomScene(so);
        for (const CellSizing sizing : {CellSizing::kCount, CellSizing::kFixed, CellSizing::kVarying}) {
            const SetStructure array(scene, Options(sizing, CellStore::kArray));
            const SetStructure quad(scene, Options(sizing, CellStore::kQuadtree));
            ASSERT_EQ(array.Stats().emptyCells, quad.Stats().emptyCells);
            for (int a = 0; a < 3; ++a) {
                ASSERT_EQ(array.NumSlices(a), quad.NumSlices(a));
                for (uint32_t k = 0; k < array.NumSlices(a); ++k) {
                    const Slice& sa = array.GetSlice(a, k);
                    const Slice& sq = quad.GetSlice(a, k);
                    ASSERT_TRUE(sa.quad.empty());
                    ASSERT_FALSE(sq.quad.empty());
                    for (uint32_t j = 0; j < sa.grid.nv; ++j) {
                        for (uint32_t i = 0; i < sa.grid.nu; ++i) {
                            uint64_t none = 0;
                            const std::vector<uint32_t> want = List(sa, i, j, none);
                            ASSERT_EQ(none, 0u);
                            ASSERT_EQ(List(sq, i, j, levels), want)
                                << "axis " << a << " slice " << k << " cell " << i << "," << j;
                            ++cells;
                            emptyCells += want.empty();
                        }
                    }
                    quadBytes += sq.Bytes();
                    arrayBytes += sa.Bytes();
                }
            }
        }
    }
    EXPECT_GT(levels, cells);            // most lookups descend more than one level
    EXPECT_GT(emptyCells * 2, cells);    // these scenes leave most cells empty, so
    EXPECT_LT(quadBytes, arrayBytes);    // the quadtree takes less room
}

TEST(CellStoreQuadtree, SliceWalkMatchesBruteForce) {
    for (const testutil::LayoutCase& c : testutil::SpreadAndClustered(800, 11, 3000)) {
        const Scene& scene = c.scene;
        const std::vector<Ray>& rays = c.rays;
        const std::vector<Hit>& want = c.brute.nearest;
        const std::vector<char>& wantOccluded = c.brute.occluded;
        for (const uint8_t marking : {uint8_t(0), uint8_t(kMarkSphere | kMarkPlane)}) {
            SetOptions o = Options(CellSizing::kVarying, CellStore::kQuadtree);
            o.marking = marking;
            const SetTracer set(scene, o);
            TraceContext ctx(scene.NumPrims());
            EXPECT_EQ(testutil::CompareHits(rays, want, testutil::TraceNearest(set, rays, ctx)), "")
                << "marking " << MarkingName(marking);
            EXPECT_EQ(testutil::TraceOccluded(set, rays, ctx), wantOccluded)
                << "marking " << MarkingName(marking);
            EXPECT_GT(ctx.counters.cellLevels, 0u);
        }
    }
}

}  // namespace
}  // namespace setmpi
