// Each layer's settings as app/settings.cpp builds them from the command line: the options a
// user gives reach the layer, and a default command line gives the layers their own defaults
// (tools that build settings without a command line, as set_peers does, trace the same).
#include "app/settings.h"

#include <gtest/gtest.h>

namespace setmpi {
namespace {

TEST(Settings, DefaultCommandLineGivesTheLayersTheirDefaults) {
    const Options o;
    const AccelSettings a = AccelSettingsOf(o), d;
    EXPECT_EQ(a.kind, d.kind);
    EXPECT_EQ(a.set.walk, d.set.walk);
    EXPECT_EQ(a.set.brickGrid, d.set.brickGrid);
    EXPECT_EQ(a.set.marking, d.set.marking);
    EXPECT_EQ(a.set.sizing, d.set.sizing);
    EXPECT_EQ(a.set.cellsU, d.set.cellsU);
    EXPECT_EQ(a.set.cellsV, d.set.cellsV);
    EXPECT_EQ(a.set.blankBypass, d.set.blankBypass);
    EXPECT_EQ(a.set.packets, d.set.packets);
    EXPECT_EQ(a.set.emptySkip, d.set.emptySkip);
    EXPECT_EQ(a.octree.maxHeight, d.octree.maxHeight);
    EXPECT_EQ(a.octree.bucketSize, d.octree.bucketSize);
    EXPECT_EQ(a.octree.minVoxelFraction, d.octree.minVoxelFraction);
    const RenderSettings r = RenderSettingsOf(o), rd;
    EXPECT_EQ(r.mode, rd.mode);
    EXPECT_EQ(r.spp, rd.spp);
    EXPECT_EQ(r.seed, rd.seed);
    EXPECT_EQ(r.maxDepth, rd.maxDepth);
    EXPECT_EQ(r.shadowNormal, rd.shadowNormal);
    const SceneSettings s = SceneSettingsOf(o), sd;
    EXPECT_EQ(s.scale, sd.scale);
    EXPECT_EQ(s.twoSided, sd.twoSided);
    EXPECT_FALSE(s.width || s.height || s.from || s.angle);
}

TEST(Settings, OptionsReachTheirLayer) {
    Options o;
    o.accel = AccelKind::kOctree;
    o.cellSizing = CellSizing::kCount;
    o.cellsX = 5;
    o.cellsY = 7;
    o.columnSkip = false;
    o.octreeHeight = 6;
    o.maxMemoryBytes = 12345;
    o.mode = Mode::kSecondary;
    o.threads = 3;
    o.cutoff = 0.25f;
    o.aovCost = true;
    o.scenePath = "a.nff";
    o.width = 64;
    o.angle = 30.0;
    o.lights.push_back(LightOverride{});
    o.dist.batch = 9;
    const AccelSettings a = AccelSettingsOf(o);
    EXPECT_EQ(a.kind, AccelKind::kOctree);
    EXPECT_EQ(a.set.sizing, CellSizing::kCount);
    EXPECT_EQ(a.set.cellsU, 5);
    EXPECT_EQ(a.set.cellsV, 7);
    EXPECT_FALSE(a.set.emptySkip);
    EXPECT_EQ(a.octree.maxHeight, 6);
    EXPECT_EQ(a.maxMemoryBytes, 12345u);
    const RoleSettings r = RoleSettingsOf(o);
    EXPECT_EQ(r.render.mode, Mode::kSecondary);
    EXPECT_EQ(r.render.threads, 3);
    EXPECT_EQ(r.render.cutoff, 0.25f);
    EXPECT_TRUE(r.render.aovCost);
    EXPECT_EQ(r.dist.batch, 9);
    const SceneSettings s = SceneSettingsOf(o);
    EXPECT_EQ(s.scenePath, "a.nff");
    EXPECT_EQ(s.width, 64);
    EXPECT_EQ(s.angle, 30.0);
    EXPECT_EQ(s.lights.size(), 1u);
}

}  // namespace
}  // namespace setmpi
