// The Initial_List's locator (set/extent_locator.h) against a scan of every piece: a lookup
// reports exactly the objects one of whose pieces, grown by the tolerance, contains the point,
// and a locator read over another copy of its arrays (as the cached scheme's PUs read one copy
// per machine) answers the same.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <set>
#include <vector>

#include "common/set/extent_locator.h"
#include "common/set/extent_pieces.h"
#include "common/set/structure.h"
#include "support/random_scenes.h"

namespace setmpi {
namespace {

using testutil::RandomScene;
using testutil::RandomSceneOptions;
using testutil::Rng;

std::set<uint32_t> Scan(const std::vector<ExtentPiece>& pieces, const Vec3& p, float tol) {
    std::set<uint32_t> ids;
    for (const ExtentPiece& piece : pieces) {
        const Aabb& b = piece.box;
        bool inside = true;
        for (int a = 0; a < 3; ++a) inside = inside && p[a] >= b.lo[a] - tol && p[a] <= b.hi[a] + tol;
        if (inside) ids.insert(piece.id);
    }
    return ids;
}

std::set<uint32_t> Lookup(const ExtentLocator& locator, const Vec3& p, float tol) {
    std::set<uint32_t> ids;
    locator.ForEachContaining(p, tol, [&](uint32_t id) { ids.insert(id); });
    return ids;
}

// Points in the structure's box and a little around it, and on the pieces' faces, where the
// comparisons are closest.
std::vector<Vec3> Points(const std::vector<ExtentPiece>& pieces, const Aabb& box, uint64_t seed) {
    Rng rng(seed);
    std::vector<Vec3> points;
    const Vec3 e = box.Extent();
    for (int i = 0; i < 3000; ++i) {
        Vec3 p;
        for (int a = 0; a < 3; ++a) {
            p[a] = box.lo[a] + float(rng.Uniform(-0.05, 1.05)) * e[a];
        }
        if (i % 3 == 0 && !pieces.empty()) {
            const Aabb& b = pieces[rng.Below(pieces.size())].box;
            const int a = i % 9 / 3;
            p[a] = i % 2 ? b.lo[a] : b.hi[a];
        }
        points.push_back(p);
    }
    return points;
}

void ExpectSameAsScan(const RandomSceneOptions& so, bool newMarking) {
    const Scene scene = RandomScene(so);
    SetOptions o;
    o.marking = newMarking ? kMarkNew : 0;
    const SetStructure set(scene, o, SetStructure::DeferSlices{});
    const std::vector<ExtentPiece> pieces = ExtentPieces(set, newMarking);
    const ExtentLocator own(pieces, set.Box());
    ASSERT_EQ(own.NumPieces(), pieces.size());

    // The same arrays copied elsewhere, read through the layout.
    const ExtentLocator::Layout layout = own.GetLayout();
    std::vector<ExtentPiece> copyPieces(own.PiecesData(), own.PiecesData() + layout.nPieces);
    std::vector<uint32_t> copyBins(own.BinStartData(), own.BinStartData() + layout.nBinStart);
    std::vector<uint32_t> copyIds(own.IdsData(), own.IdsData() + layout.nIds);
    const ExtentLocator shared(layout, copyPieces.data(), copyBins.data(), copyIds.data());
    EXPECT_EQ(shared.Bytes(), own.Bytes());

    size_t nonEmpty = 0;
    for (const float tolFraction : {0.0f, 1e-6f, 1e-3f, 0.05f}) {
        const float tol = tolFraction * set.Scale();
        for (const Vec3& p : Points(pieces, set.Box(), so.seed)) {
            const std::set<uint32_t> want = Scan(pieces, p, tol);
            nonEmpty += !want.empty();
            ASSERT_EQ(Lookup(own, p, tol), want) << "tolerance " << tol;
            ASSERT_EQ(Lookup(shared, p, tol), want) << "tolerance " << tol << ", shared arrays";
        }
    }
    EXPECT_GT(nonEmpty, 100u);  // the points do fall in extents
}

TEST(ExtentLocator, ReportsWhatAScanOfThePiecesFinds) {
    for (const auto layout : {testutil::Layout::kSpread, testutil::Layout::kClustered}) {
        RandomSceneOptions so;
        so.nPrims = 400;
        so.seed = 5;
        so.layout = layout;
        ExpectSameAsScan(so, false);
        ExpectSameAsScan(so, true);
    }
}

}  // namespace
}  // namespace setmpi
