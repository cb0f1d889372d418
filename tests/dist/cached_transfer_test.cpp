// What the cached scheme moves at the set-up: the prepared scene (dist/scene_transfer.h) and
// SET's bricks (dist/brick_transfer.h). A tracer over bricks that travelled as bytes, its
// slices deferred, must give the hits of the tracer that built everything itself, ray for
// ray, including the rays from far away that take the slice walk (built on first need).
#include <gtest/gtest.h>

#include <cstring>

#include "common/accel/classical.h"
#include "common/set/marks.h"
#include "common/set/tracer.h"
#include "dist/brick_transfer.h"
#include "dist/scene_transfer.h"
#include "support/random_scenes.h"
#include "support/set_test_rays.h"

namespace setmpi {
namespace {

template <typename T>
bool SameBytes(const std::vector<T>& a, const std::vector<T>& b) {
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

TEST(SceneTransfer, RoundTripKeepsEveryField) {
    testutil::RandomSceneOptions so;
    so.nPrims = 300;
    so.seed = 5;
    so.degenerateFraction = 0.05;
    const Scene scene = testutil::RandomScene(so);
    const Scene back = UnpackScene(PackScene(scene));
    EXPECT_EQ(back.path, scene.path);
    EXPECT_EQ(std::memcmp(&back.origin, &scene.origin, sizeof scene.origin), 0);
    EXPECT_EQ(std::memcmp(&back.camera, &scene.camera, sizeof scene.camera), 0);
    EXPECT_TRUE(SameBytes(back.lights, scene.lights));
    EXPECT_TRUE(SameBytes(back.materials, scene.materials));
    EXPECT_TRUE(SameBytes(back.prims, scene.prims));
    EXPECT_TRUE(SameBytes(back.spheres, scene.spheres));
    EXPECT_TRUE(SameBytes(back.triangles, scene.triangles));
    EXPECT_TRUE(SameBytes(back.polygons, scene.polygons));
    EXPECT_TRUE(SameBytes(back.polygonVertices, scene.polygonVertices));
    EXPECT_TRUE(SameBytes(back.cones, scene.cones));
    EXPECT_TRUE(SameBytes(back.normalOffset, scene.normalOffset));
    EXPECT_TRUE(SameBytes(back.vertexNormals, scene.vertexNormals));
    EXPECT_TRUE(SameBytes(back.primBounds, scene.primBounds));
    EXPECT_EQ(std::memcmp(&back.bounds, &scene.bounds, sizeof scene.bounds), 0);
    EXPECT_EQ(back.nDegenerate, scene.nDegenerate);
    std::vector<char> cut = PackScene(scene);
    cut.pop_back();
    EXPECT_THROW(UnpackScene(cut), std::runtime_error);
}

TEST(BrickTransfer, TravelledBricksTraceAsTheTracerThatBuiltThem) {
    for (const uint32_t marking : {0u, uint32_t(kMarkNew), uint32_t(kMarkSphere | kMarkPlane)}) {
        for (const BrickGrid grid : {BrickGrid::kAuto, BrickGrid::kFine}) {
            testutil::RandomSceneOptions so;
            so.nPrims = 400;
            so.seed = 11 + marking;
            so.layout = testutil::Layout::kClustered;
            const Scene scene = testutil::RandomScene(so);
            SetOptions options;
            options.marking = uint8_t(marking);
            options.brickGrid = grid;
            const SetTracer full(scene, options);
            const SetTracer builder(scene, options, SetStructure::DeferSlices{});
            BrickGrid chosen = BrickGrid::kCoarse;
            BrickIndex bricks =
                UnpackBricks(PackBricks(builder.Bricks(), builder.ChosenBrickGrid()), chosen);
            EXPECT_EQ(chosen, full.ChosenBrickGrid());
            EXPECT_TRUE(SameBytes(bricks.blocks, full.Bricks().blocks));
            EXPECT_TRUE(SameBytes(bricks.start, full.Bricks().start));
            const SetTracer copy(scene, options, std::move(bricks), chosen);
            EXPECT_FALSE(copy.Structure().SlicesBuilt());
            const Classical brute(scene);
            TraceContext a(scene.NumPrims()), b(scene.NumPrims()), c(scene.NumPrims());
            size_t differ = 0;
            for (const Ray& ray : testutil::MixedRays(scene, 3000, 21 + marking)) {
                const Hit h = copy.Intersect(ray, a), f = full.Intersect(ray, b),
                          r = brute.Intersect(ray, c);
                if (h.primId != f.primId || h.t != f.t || h.primId != r.primId || h.t != r.t ||
                    copy.Occluded(ray, a) != full.Occluded(ray, b)) {
                    ++differ;
                }
            }
            EXPECT_EQ(differ, 0u) << "marking " << marking;
            // MixedRays holds rays from 1e3 scene sizes away: the slice walk built the slices.
            EXPECT_TRUE(copy.Structure().SlicesBuilt());
            EXPECT_EQ(copy.Structure().Stats().references, full.Structure().Stats().references);
        }
    }
}

TEST(BrickTransfer, LayoutWithArraysKeptElsewhereTracesTheSame) {
    testutil::RandomSceneOptions so;
    so.nPrims = 400;
    so.seed = 3;
    const Scene scene = testutil::RandomScene(so);
    const SetOptions options;
    const SetTracer builder(scene, options, SetStructure::DeferSlices{});
    // The arrays as a machine's shared memory would hold them: elsewhere, read in place.
    const std::vector<uint32_t> start(builder.Bricks().StartData(),
                                      builder.Bricks().StartData() + builder.Bricks().NumStart());
    const std::vector<FaceBlock> blocks(builder.Bricks().BlockData(),
                                        builder.Bricks().BlockData() + builder.Bricks().NumBlocks());
    BrickGrid grid;
    size_t nStart = 0, nBlocks = 0;
    BrickIndex index = UnpackBrickLayout(PackBrickLayout(builder.Bricks(), builder.ChosenBrickGrid()),
                                         grid, nStart, nBlocks);
    ASSERT_EQ(nStart, start.size());
    ASSERT_EQ(nBlocks, blocks.size());
    index.ShareExternal(start.data(), nStart, blocks.data(), nBlocks);
    EXPECT_EQ(index.Bytes(), builder.Bricks().Bytes());
    const SetTracer copy(scene, options, std::move(index), grid);
    EXPECT_TRUE(copy.TracesPackets());
    const Classical brute(scene);
    TraceContext a(scene.NumPrims()), c(scene.NumPrims());
    size_t differ = 0;
    for (const Ray& ray : testutil::MixedRays(scene, 2000, 9)) {
        const Hit h = copy.Intersect(ray, a), r = brute.Intersect(ray, c);
        differ += h.primId != r.primId || h.t != r.t;
    }
    EXPECT_EQ(differ, 0u);
}

TEST(BrickTransfer, RefusesCutOrInconsistentBytes) {
    testutil::RandomSceneOptions so;
    so.nPrims = 50;
    const Scene scene = testutil::RandomScene(so);
    const SetTracer t(scene, SetOptions{}, SetStructure::DeferSlices{});
    std::vector<char> bytes = PackBricks(t.Bricks(), t.ChosenBrickGrid());
    BrickGrid g;
    EXPECT_NO_THROW(UnpackBricks(bytes, g));
    bytes.push_back(0);
    EXPECT_THROW(UnpackBricks(bytes, g), std::runtime_error);
    bytes.resize(bytes.size() - 2);
    EXPECT_THROW(UnpackBricks(bytes, g), std::runtime_error);
}

}  // namespace
}  // namespace setmpi
