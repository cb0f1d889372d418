// Each layer's settings as the command line fills them inside Options (app/options.h): the
// options a user gives reach the layer, and a command line of only a scene leaves the layers
// their own defaults (tools that build settings without a command line, as set_peers does,
// trace the same); RoleSettingsOf gives the roles theirs.
#include "app/settings.h"

#include <gtest/gtest.h>

#include <tuple>
#include <vector>

namespace setmpi {
namespace {

Options Parse(std::vector<const char*> args) {
    args.insert(args.begin(), "set_mpi");
    Options o;
    ParseOptions(int(args.size()), args.data(), o);
    return o;
}

// The fields of a layer's settings that the command line sets, to compare them whole.
auto Fields(const SetOptions& s) {
    return std::tie(s.walk, s.brickGrid, s.marking, s.sizing, s.cellsU, s.cellsV, s.blankBypass,
                    s.packets, s.emptySkip);
}
auto Fields(const OctreeOptions& t) {
    return std::tie(t.maxHeight, t.bucketSize, t.minVoxelFraction);
}
auto Fields(const RenderSettings& r) {
    return std::tie(r.mode, r.spp, r.adaptive, r.seed, r.maxDepth, r.cutoff, r.aovCost,
                    r.shadowNormal);
}
auto Fields(const SceneSettings& s) {
    return std::tie(s.scale, s.translate, s.twoSided, s.spd, s.width, s.height, s.from, s.at,
                    s.up, s.angle);
}

TEST(Settings, DefaultCommandLineGivesTheLayersTheirDefaults) {
    const Options o = Parse({"a.nff"});
    EXPECT_EQ(o.accel.kind, AccelSettings().kind);
    EXPECT_TRUE(Fields(o.accel.set) == Fields(SetOptions()));
    EXPECT_TRUE(Fields(o.accel.octree) == Fields(OctreeOptions()));
    EXPECT_TRUE(Fields(o.render) == Fields(RenderSettings()));
    EXPECT_TRUE(Fields(o.scene) == Fields(SceneSettings()));
    EXPECT_TRUE(o.scene.lights.empty());
}

TEST(Settings, OptionsReachTheirLayer) {
    const Options o = Parse({"a.nff", "--accel", "octree", "--cell-size", "count", "--cells",
                             "5x7", "--no-column-skip", "--octree-height", "6",
                             "--octree-min-voxel", "0.01", "--max-memory", "12345", "--mode",
                             "secondary", "--threads", "3", "--cutoff", "0.25", "--aov", "cost",
                             "--res", "64x48", "--angle", "30", "--light", "1,2,3", "--scheme", "requests", "--batch",
                             "9"});
    EXPECT_EQ(o.accel.kind, AccelKind::kOctree);
    EXPECT_EQ(o.accel.set.sizing, CellSizing::kCount);
    EXPECT_EQ(o.accel.set.cellsU, 5);
    EXPECT_EQ(o.accel.set.cellsV, 7);
    EXPECT_FALSE(o.accel.set.emptySkip);
    EXPECT_EQ(o.accel.octree.maxHeight, 6);
    EXPECT_EQ(o.accel.octree.minVoxelFraction, 0.01f);
    EXPECT_EQ(o.accel.maxMemoryBytes, 12345u);
    const RoleSettings r = RoleSettingsOf(o);
    EXPECT_EQ(r.render.mode, Mode::kSecondary);
    EXPECT_EQ(r.render.threads, 3);
    EXPECT_EQ(r.render.cutoff, 0.25f);
    EXPECT_TRUE(r.render.aovCost);
    EXPECT_EQ(r.dist.batch, 9);
    EXPECT_EQ(o.scene.scenePath, "a.nff");
    EXPECT_EQ(o.scene.width, 64);
    EXPECT_EQ(o.scene.height, 48);
    EXPECT_EQ(o.scene.angle, 30.0);
    EXPECT_EQ(o.scene.lights.size(), 1u);
}

}  // namespace
}  // namespace setmpi
