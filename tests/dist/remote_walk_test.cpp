// The distributed SET walk (src/dist/remote_walk.cpp, au/au_store.cpp, dist/slice_storage.cpp)
// against brute force: the faces split over 1 to 5 units by every storage scheme, and each ray
// walked window by window with each unit answering for its own slices, must give the same
// primitive id and bit-identical t as the brute-force tracer (and the same any-hit answer),
// for the rays of the single-process SET tests (inside extents, on slice planes, far away,
// axis-parallel, finite intervals). Also the storage map itself against its definition.
#include "dist/remote_walk.h"

#include <gtest/gtest.h>

#include <map>
#include <numeric>
#include <set>
#include <string>
#include <vector>

#include "au/au_store.h"
#include "common/accel/classical.h"
#include "support/random_scenes.h"
#include "common/set/extent_pieces.h"
#include "common/set/marks.h"
#include "support/set_test_rays.h"
#include "common/set/tracer.h"

namespace setmpi {
namespace {

using testutil::CompareHits;
using testutil::DescribeRay;

struct Layout {
    StorageScheme scheme;
    int k, nAus;
};

const Layout kLayouts[] = {
    {StorageScheme::kConsecutive, 1, 1}, {StorageScheme::kConsecutive, 1, 3},
    {StorageScheme::kInterleaved, 1, 4}, {StorageScheme::kInterleaved, 3, 5},
    {StorageScheme::kInterleaved, 2, 4},  // units 1 and 3 empty
};

std::string Name(const Layout& l) {
    return (l.scheme == StorageScheme::kConsecutive ? "consecutive" : "interleaved k=" + std::to_string(l.k)) +
           " m=" + std::to_string(l.nAus);
}

// Traces every ray through the units of `layout` and compares with brute force (with
// `shares`, each window's tests shared out as --intersect-tree does).
void ExpectDistributedMatches(const Scene& scene, const std::vector<Ray>& rays, uint8_t marking,
                              const std::string& what, size_t shares = 0) {
    SCOPED_TRACE(what);
    const Classical reference(scene);
    TraceContext refCtx(scene.NumPrims());
    const std::vector<Hit> expected = testutil::TraceNearest(reference, rays, refCtx);
    const std::vector<char> occluded = testutil::TraceOccluded(reference, rays, refCtx);
    SetOptions options;
    options.marking = marking;
    const SetStructure set(scene, options);
    const std::vector<ExtentPiece> pieces = ExtentPieces(set, (marking & kMarkNew) != 0);
    size_t sizes[3] = {set.NumSlices(0), set.NumSlices(1), set.NumSlices(2)};
    for (const Layout& layout : kLayouts) {
        SCOPED_TRACE(Name(layout));
        const SliceStorage storage(layout.scheme, layout.k, layout.nAus, sizes);
        std::vector<AuStore> stores;
        size_t nFaces = 0;
        const std::vector<float> positions[3] = {set.Positions(0), set.Positions(1), set.Positions(2)};
        for (int unit = 0; unit < storage.NumAus(); ++unit) {
            std::vector<BrickFace> faces = FacesOfUnit(pieces, positions, storage, unit);
            nFaces += faces.size();
            stores.emplace_back(std::move(faces), set.Box(), set.Scale());
        }
        EXPECT_EQ(nFaces, 6 * pieces.size());  // every face on exactly one unit
        PuSetView view(scene, set.Box(), set.Scale(), positions, pieces, set.Extents(),
                       marking, storage);
        std::vector<const FaceSource*> sources;
        for (const AuStore& s : stores) {
            view.unitBoxes.push_back(s.FaceBox());
            sources.push_back(&s);
        }
        std::vector<Hit> hits;
        TraceCounters counters;
        for (size_t i = 0; i < rays.size(); ++i) {
            hits.push_back(TraceWithStores(view, sources, rays[i], false, counters, shares));
            const bool any = TraceWithStores(view, sources, rays[i], true, counters, shares).Valid();
            ASSERT_EQ(any, bool(occluded[i])) << DescribeRay(rays[i]);
        }
        EXPECT_EQ(CompareHits(rays, expected, hits), "");
        EXPECT_EQ(counters.rays, 2 * rays.size());
        if (::testing::Test::HasFailure()) return;
    }
}

TEST(SetRemoteWalk, RandomScenesEveryLayout) {
    uint64_t seed = 7100;
    for (testutil::Layout spread : {testutil::Layout::kSpread, testutil::Layout::kClustered}) {
        for (size_t n : {1, 5, 40, 400, 2000}) {
            testutil::RandomSceneOptions so;
            so.nPrims = n;
            so.seed = ++seed;
            so.layout = spread;
            so.degenerateFraction = 0.03;
            if (n <= 5) so.maxSize = 0.5;
            const Scene scene = testutil::RandomScene(so);
            ExpectDistributedMatches(scene, testutil::MixedRays(scene, n >= 2000 ? 600 : 3000, seed), 0,
                                     "n=" + std::to_string(n) + " seed=" + std::to_string(seed));
            if (::testing::Test::HasFailure()) return;
        }
    }
}

TEST(SetRemoteWalk, EveryMarking) {
    testutil::RandomSceneOptions so;
    so.nPrims = 300;
    so.seed = 7200;
    const Scene scene = testutil::RandomScene(so);
    ExpectDistributedMatches(scene, testutil::MixedRays(scene, 3000, so.seed), kMarkAll,
                             "marking all");
}

// --intersect-tree's tests (8.6): the window's candidates in 1, 2, 3 or 8 shares tested apart,
// every marking, the same hits.
TEST(SetRemoteWalk, SharedTestsGiveTheSameHits) {
    for (const uint8_t marking : {uint8_t(0), kMarkAll}) {
        testutil::RandomSceneOptions so;
        so.nPrims = 500;
        so.seed = 7250 + marking;
        so.layout = testutil::Layout::kClustered;
        const Scene scene = testutil::RandomScene(so);
        const std::vector<Ray> rays = testutil::MixedRays(scene, 1500, so.seed);
        for (size_t shares : {1, 2, 3, 8}) {
            ExpectDistributedMatches(scene, rays, marking, "marking " + MarkingName(marking) + ", " +
                                     std::to_string(shares) + " shares", shares);
            if (::testing::Test::HasFailure()) return;
        }
    }
}

// Far origins: the tolerance outgrows the bricks' margin, and the units walk face by face.
TEST(SetRemoteWalk, FarOriginsWalkFaceByFace) {
    testutil::RandomSceneOptions so;
    so.nPrims = 200;
    so.seed = 7300;
    const Scene scene = testutil::RandomScene(so);
    const SetStructure set(scene, SetOptions{});
    ExpectDistributedMatches(scene,
                             testutil::SpecialRays(scene, set, 2000, so.seed, testutil::kFarAway),
                             0, "far away");
}

// --hot-slices: a unit's candidates counted by slice add up to the candidates it reported,
// name only slices the unit holds, and, on the face-by-face walk (exact: the faces crossed in
// the window and nothing else), equal a count made here from the unit's faces directly.
TEST(SliceCounter, CountsEveryCandidateOnItsSlice) {
    testutil::RandomSceneOptions so;
    so.nPrims = 300;
    so.seed = 7400;
    so.layout = testutil::Layout::kClustered;
    const Scene scene = testutil::RandomScene(so);
    SetOptions options;
    options.marking = kMarkNew;  // pieces whose faces lie between slices count for the next
    const SetStructure set(scene, options);
    const std::vector<ExtentPiece> pieces = ExtentPieces(set, true);
    const size_t sizes[3] = {set.NumSlices(0), set.NumSlices(1), set.NumSlices(2)};
    const std::vector<float> positions[3] = {set.Positions(0), set.Positions(1), set.Positions(2)};
    const SliceStorage storage(StorageScheme::kInterleaved, 2, 3, sizes);
    const std::vector<Ray> rays = testutil::MixedRays(scene, 1500, so.seed);
    for (int unit = 0; unit < storage.NumAus(); ++unit) {
        SCOPED_TRACE("unit " + std::to_string(unit));
        const std::vector<BrickFace> mine = FacesOfUnit(pieces, positions, storage, unit);
        for (bool bricks : {true, false}) {
            AuStore store(mine, set.Box(), set.Scale());
            store.CountSlices(SliceCounter(mine, positions, storage));
            std::map<uint32_t, uint64_t> expected;  // face-by-face only
            AuCounters counters;
            std::vector<Candidate> out;
            for (const Ray& ray : rays) {
                SetRayFrame frame;
                if (!BeginSetRay(ray, set.Box(), set.Scale(), frame)) continue;
                if (bricks && !BricksUsable(frame, kBrickMarginRel * set.Scale())) continue;
                const float ta = frame.tStart, tb = 0.5f * (frame.tStart + frame.tEnd);
                out.clear();
                store.Collect(frame, ta, tb, bricks, out, counters);
                if (bricks) continue;
                // The faces this window crosses, each on the slice FacesOfUnit put it on.
                const float tFrom = ta - frame.Tolerance(ta);
                for (const BrickFace& f : mine) {
                    const int a = f.Axis(), u = AxisU(a), v = AxisV(a);
                    if (frame.d[a] == 0.0f || (f.kind % 2 == 1) != (frame.d[a] < 0.0f)) continue;
                    const float t = (f.record.pos - frame.o[a]) / frame.d[a];
                    if (t < tFrom || t > tb) continue;
                    const float pu = frame.o[u] + t * frame.d[u], pv = frame.o[v] + t * frame.d[v];
                    const float e = frame.Tolerance(t);
                    if (pu + e < f.record.u0 || pu - e > f.record.u1 || pv + e < f.record.v0 ||
                        pv - e > f.record.v1) {
                        continue;
                    }
                    ++expected[uint32_t(storage.Global(a, SliceOfFace(positions[a], f.record.pos)))];
                }
            }
            uint64_t sum = 0;
            std::map<uint32_t, uint64_t> got;
            for (const SliceCount& c : store.Slices().Counts()) {
                EXPECT_EQ(storage.AuOf(c.slice), unit) << "slice " << c.slice;
                EXPECT_EQ(c.position, positions[storage.AxisOf(c.slice)][storage.IndexOf(c.slice)]);
                sum += c.candidates;
                got[c.slice] = c.candidates;
            }
            EXPECT_EQ(sum, counters.candidates) << (bricks ? "bricks" : "face by face");
            EXPECT_GT(sum, 0u);
            if (!bricks) {
                EXPECT_EQ(got, expected);
            }
        }
    }
}

// The storage map against its definition, slice by slice.
TEST(SliceStorage, MapsAsDefined) {
    const size_t sizes[3] = {7, 0, 6};  // 13 slices, none on y
    const SliceStorage consecutive(StorageScheme::kConsecutive, 1, 4, sizes);
    // t = ceil(13 / 4) = 4: slices 0-3 on AU 0, 4-7 on 1, 8-11 on 2, 12 on 3.
    for (uint64_t g = 0; g < 13; ++g) EXPECT_EQ(consecutive.AuOf(g), int(g / 4)) << g;
    EXPECT_EQ(consecutive.Global(2, 0), 7u);
    EXPECT_EQ(consecutive.UnitsUsed(), 4);
    // Interleaved: the slice after one on AU a goes to (a + k) mod m, from AU 0.
    for (int m : {1, 2, 3, 4, 6}) {
        for (int k : {1, 2, 3, 4, 5}) {
            const SliceStorage s(StorageScheme::kInterleaved, k, m, sizes);
            int a = 0;
            std::set<int> used;
            for (uint64_t g = 0; g < 13; ++g) {
                EXPECT_EQ(s.AuOf(g), a) << "m=" << m << " k=" << k << " g=" << g;
                used.insert(a);
                a = (a + k) % m;
            }
            EXPECT_EQ(s.UnitsUsed(), int(used.size())) << "m=" << m << " k=" << k;
            const std::vector<size_t> per = s.SlicesPerAu();
            EXPECT_EQ(std::accumulate(per.begin(), per.end(), size_t(0)), 13u);
            // ForEachAu over every range names exactly the units of its slices.
            for (uint64_t g0 = 0; g0 < 13; ++g0) {
                for (uint64_t g1 = g0; g1 < 13; ++g1) {
                    std::set<int> expect, got;
                    for (uint64_t g = g0; g <= g1; ++g) expect.insert(s.AuOf(g));
                    s.ForEachAu(g0, g1, [&](int au) { EXPECT_TRUE(got.insert(au).second); });
                    EXPECT_EQ(got, expect) << "m=" << m << " k=" << k << " [" << g0 << ", " << g1 << "]";
                }
            }
        }
    }
    // m = 4, k = 2 leaves units 1 and 3 empty (the case the statistics report).
    EXPECT_EQ(SliceStorage(StorageScheme::kInterleaved, 2, 4, sizes).UnitsUsed(), 2);
}

}  // namespace
}  // namespace setmpi
