// The bricks of the brick walk (set/bricks.h), checked against an independent computation in
// double: every face is listed in every fine box that a point within half the margin of the
// face lies in, which is what the walk's correctness argument needs; and the lists are
// sorted along their axis, which its early stop needs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "support/random_scenes.h"
#include "common/set/tracer.h"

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

}  // namespace
}  // namespace setmpi
