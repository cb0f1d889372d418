// The quantized rectangles of the brick walk's face blocks (set/face_block.h): rounded outward
// exactly as the walks evaluate them, held at the frame's sides, and tight; checked by brute
// force over the values, on frames near the origin, far from it and of no extent.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "common/set/bricks.h"
#include "common/set/tracer.h"
#include "support/random_scenes.h"

namespace setmpi {
namespace {

using testutil::RandomScene;
using testutil::RandomSceneOptions;
using testutil::Rng;

TEST(FaceBlockQuant, FrameReachesItsEnds) {
    for (auto [lo, hi] : std::vector<std::pair<float, float>>{
             {0.0f, 1.0f}, {-3.25f, 7.5f}, {1e6f, 1e6f + 0.1f}, {2.0f, 2.0f}, {-1e-30f, 1e-30f}}) {
        const QuantAxis q = MakeQuantAxis(lo, hi);
        EXPECT_EQ(q.Value(0), lo);
        EXPECT_GE(q.Value(kQuantMax), hi) << lo << " " << hi;
        EXPECT_GE(q.step, 0.0f);
    }
}

// The least and greatest q as the definition says, found by scanning every q.
TEST(FaceBlockQuant, LowAndHighAreTheNearestOutward) {
    Rng rng(5);
    for (auto [lo, hi] : std::vector<std::pair<float, float>>{
             {0.0f, 1.0f}, {-3.25f, 7.5f}, {1e6f, 1e6f + 0.1f}, {2.0f, 2.0f}}) {
        const QuantAxis q = MakeQuantAxis(lo, hi);
        std::vector<float> xs = {lo, hi, lo - 1.0f, hi + 1.0f, q.Value(17), q.Value(kQuantMax)};
        for (int i = 0; i < 40; ++i) xs.push_back(float(rng.Uniform(lo - 0.1 * (hi - lo), hi + 0.1 * (hi - lo))));
        for (float x : xs) {
            uint32_t low = 0, high = kQuantMax;
            for (uint32_t k = 0; k <= kQuantMax; ++k) {
                if (q.Value(k) <= x) low = k;
            }
            for (uint32_t k = kQuantMax + 1; k-- > 0;) {
                if (q.Value(k) >= x) high = k;
            }
            EXPECT_EQ(QuantizeLow(q, x), low) << x;
            EXPECT_EQ(QuantizeHigh(q, x), high) << x;
            // Outward, unless held at the frame's side.
            if (x >= q.Value(0)) {
                EXPECT_LE(q.Value(QuantizeLow(q, x)), x);
            }
            if (x <= q.Value(kQuantMax)) {
                EXPECT_GE(q.Value(QuantizeHigh(q, x)), x);
            }
        }
    }
}

// Every record of every list, as the walks test it, holds its face's rectangle within the
// frame of its coarse box, and exceeds it by at most a step or two: the quantization loses
// nothing a ray inside the box could see and adds next to nothing.
TEST(FaceBlockQuant, ListedRectanglesHoldTheirFaces) {
    for (double offset : {0.0, 300.0}) {
        RandomSceneOptions so;
        so.nPrims = 2000;
        so.seed = 41;
        so.layout = testutil::Layout::kClustered;
        so.center = DVec3(offset);
        const Scene scene = RandomScene(so);
        SetOptions options;
        options.marking = 0;  // pieces are the extents: a record's face is its object's extent's
        const SetTracer tracer(scene, options);
        const BrickIndex& b = tracer.Bricks();
        const std::vector<Aabb>& extents = tracer.Structure().Extents();
        size_t checked = 0;
        for (size_t slot = 0; slot + 1 < b.start.size(); ++slot) {
            const BrickIndex::Fine& fine = b.FineOf(slot / kFaceKinds);
            const int a = int(slot % kFaceKinds) / 2, u = AxisU(a), v = AxisV(a);
            const QuantAxis& qu = fine.quant[u];
            const QuantAxis& qv = fine.quant[v];
            for (const FaceRecord& r : b.List(slot)) {
                const Aabb& x = extents[r.primId];
                ++checked;
                // Held: the face's edge, or the frame's side where the face reaches past it.
                EXPECT_LE(r.u0, std::max(x.lo[u], qu.Value(0)));
                EXPECT_GE(r.u1, std::min(x.hi[u], qu.Value(kQuantMax)));
                EXPECT_LE(r.v0, std::max(x.lo[v], qv.Value(0)));
                EXPECT_GE(r.v1, std::min(x.hi[v], qv.Value(kQuantMax)));
                // Tight.
                if (x.lo[u] >= qu.Value(0)) {
                    EXPECT_GE(r.u0, x.lo[u] - 2.0f * qu.step);
                }
                if (x.hi[u] <= qu.Value(kQuantMax)) {
                    EXPECT_LE(r.u1, x.hi[u] + 2.0f * qu.step);
                }
                if (x.lo[v] >= qv.Value(0)) {
                    EXPECT_GE(r.v0, x.lo[v] - 2.0f * qv.step);
                }
                if (x.hi[v] <= qv.Value(kQuantMax)) {
                    EXPECT_LE(r.v1, x.hi[v] + 2.0f * qv.step);
                }
            }
        }
        EXPECT_GT(checked, 2000u);
    }
}

}  // namespace
}  // namespace setmpi
